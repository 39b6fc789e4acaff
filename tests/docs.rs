//! The repository's documentation stays inside the repository: every relative
//! Markdown link (and `#anchor`) in its `.md` files resolves to a file (and a
//! heading) of this checkout, and no tracked file points readers to places a
//! clone does not have (a `shared/` folder beside it, the old spec paths, the
//! project's issue numbers).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Every file of this checkout that git tracks or would track (new files not
/// yet added count; ignored ones such as target/ do not), relative to the root.
fn tracked_files() -> Vec<PathBuf> {
    let out = Command::new("git")
        .args([
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ])
        .current_dir(ROOT)
        .output()
        .unwrap_or_else(|e| panic!("git ls-files in {ROOT}: {e}"));
    assert!(out.status.success(), "git ls-files failed in {ROOT}");
    let files: Vec<PathBuf> = out
        .stdout
        .split(|b| *b == 0)
        .filter(|p| !p.is_empty())
        .map(|p| PathBuf::from(String::from_utf8_lossy(p).into_owned()))
        // A file deleted in the work tree but not yet from the index.
        .filter(|p| Path::new(ROOT).join(p).is_file())
        .collect();
    assert!(
        files.iter().any(|f| f == Path::new("README.md")),
        "git ls-files lists no README.md: not the repository root?"
    );
    files
}

/// The text with fenced code blocks blanked out and inline code spans
/// removed, line by line (links in code are examples, not links).
fn prose_lines(text: &str) -> Vec<String> {
    let mut fenced = false;
    text.lines()
        .map(|line| {
            if line.trim_start().starts_with("```") {
                fenced = !fenced;
                return String::new();
            }
            if fenced {
                return String::new();
            }
            // Drop `code spans`: every other backtick-delimited piece.
            line.split('`')
                .enumerate()
                .filter(|(i, _)| i % 2 == 0)
                .map(|(_, s)| s)
                .collect::<Vec<_>>()
                .join("")
        })
        .collect()
}

/// The link targets of a Markdown text: inline `[text](target "title")`,
/// images `![alt](target)` and reference definitions `[id]: target`.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in prose_lines(text) {
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            if let Some(close) = trimmed.find("]:") {
                let rest = trimmed[close + 2..].trim();
                if let Some(t) = rest.split_whitespace().next() {
                    out.push(t.trim_matches(|c| c == '<' || c == '>').to_string());
                }
                continue;
            }
        }
        let mut rest = line.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            let inner = after[..end].trim();
            let target = inner.split_whitespace().next().unwrap_or("");
            out.push(target.trim_matches(|c| c == '<' || c == '>').to_string());
            rest = &after[end..];
        }
    }
    out
}

/// GitHub's anchor for a heading: lower case, letters, digits, `-` and `_`
/// kept, spaces to `-`, everything else dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown text's headings (`#` lines outside code).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut fenced = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let hashes = line.chars().take_while(|c| *c == '#').count();
        if (1..=6).contains(&hashes) && line[hashes..].starts_with(' ') {
            out.insert(slug(&line[hashes..].replace('`', "")));
        }
    }
    out
}

/// The broken links of the Markdown file `file` (relative to `root`) whose
/// text is `text`: each as "target: why". External links (a scheme such as
/// `https:` or `mailto:`) are not followed.
fn broken_links(root: &Path, file: &Path, text: &str) -> Vec<String> {
    let dir = file.parent().unwrap_or(Path::new(""));
    let mut broken = Vec::new();
    for target in link_targets(text) {
        if target.is_empty() {
            broken.push("(empty link)".to_string());
            continue;
        }
        let scheme = target
            .split_once(':')
            .is_some_and(|(s, _)| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphabetic()));
        if scheme {
            continue;
        }
        let (path, fragment) = match target.split_once('#') {
            Some((p, f)) => (p, Some(f)),
            None => (target.as_str(), None),
        };
        if path.is_empty() {
            // An anchor in the page itself.
            if let Some(f) = fragment {
                if !anchors(text).contains(f) {
                    broken.push(format!("{target}: no heading with anchor #{f}"));
                }
            }
            continue;
        }
        let resolved = if let Some(abs) = path.strip_prefix('/') {
            root.join(abs)
        } else {
            root.join(dir).join(path)
        };
        // Inside the checkout: no `..` past the root.
        let inside = resolved
            .canonicalize()
            .ok()
            .zip(root.canonicalize().ok())
            .is_some_and(|(r, top)| r.starts_with(top));
        if !resolved.exists() {
            broken.push(format!("{target}: no file {}", resolved.display()));
            continue;
        }
        if !inside {
            broken.push(format!("{target}: outside the repository"));
            continue;
        }
        if let Some(f) = fragment {
            let is_md = resolved.extension().is_some_and(|e| e == "md");
            if is_md {
                let there = std::fs::read_to_string(&resolved).unwrap_or_default();
                if !anchors(&there).contains(f) {
                    broken.push(format!("{target}: no heading with anchor #{f}"));
                }
            }
        }
    }
    broken
}

/// Every relative link in the repository's Markdown files (README.md,
/// ARCHITECTURE.md, docs/*.md and the rest) names a file of this checkout,
/// and every `#anchor` into a Markdown file names one of its headings.
#[test]
fn relative_links_resolve() {
    let root = Path::new(ROOT);
    let mut checked = 0;
    let mut broken = Vec::new();
    for file in tracked_files() {
        if file.extension().is_none_or(|e| e != "md") {
            continue;
        }
        let text = std::fs::read_to_string(root.join(&file))
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        checked += link_targets(&text).len();
        for b in broken_links(root, &file, &text) {
            broken.push(format!("{}: {b}", file.display()));
        }
    }
    assert!(
        broken.is_empty(),
        "links that do not resolve:\n{}",
        broken.join("\n")
    );
    // The README alone links every page of docs/; a parser that found
    // nothing would pass the check above vacuously.
    assert!(checked >= 20, "only {checked} links found");
}

/// The link checker itself: on a crafted page it reports a missing file, a
/// missing anchor and a path out of the checkout, and ignores links in code
/// and external ones.
#[test]
fn link_checker_finds_crafted_breakage() {
    let root = Path::new(ROOT);
    let page = "# Title\n\n## The Study panel\n\n\
        [ok](README.md) [ok](#the-study-panel) [gone](#no-panel) ![img](docs/model.md#1-plant-eq-5-table-1)\n\
        [gone](docs/nothing-here.md) [bad anchor](README.md#no-such-heading)\n\
        [out](../../../etc/hostname) `[code](not-a-link.md)` [web](https://example.org/x)\n\
        ```\n[fenced](also-not-a-link.md)\n```\n\
        [ref]: docs/missing-ref.md\n";
    let broken = broken_links(root, Path::new("CRAFTED.md"), page);
    let targets: Vec<&str> = broken
        .iter()
        .map(|b| b.split(": ").next().unwrap_or(""))
        .collect();
    assert_eq!(
        targets,
        [
            "#no-panel",
            "docs/nothing-here.md",
            "README.md#no-such-heading",
            "../../../etc/hostname",
            "docs/missing-ref.md"
        ],
        "{broken:#?}"
    );
    assert_eq!(slug("`<rotorlab-figure>`"), "rotorlab-figure");
    assert_eq!(slug("1. Plant (Eq. 5, Table 1)"), "1-plant-eq-5-table-1");
}

/// The places a clone does not have, as written in a file: the folder beside
/// the repository that held the project's working notes, the spec files that
/// the docs/ pages replace, and the project's issue numbers.
fn outside_references(text: &str) -> Vec<String> {
    let lower = text.to_lowercase();
    let mut found = Vec::new();
    for needle in [
        "shared/",
        "spec/model.md",
        "spec/theory.md",
        "spec/studies.md",
        "spec §",
        "spec section",
        "spec's section",
    ] {
        if lower.contains(needle) {
            found.push(needle.to_string());
        }
    }
    // The word "issue" then a number, with or without '#' (a word of its own:
    // not "tissue" and a number).
    let mut from = 0;
    while let Some(i) = lower[from..].find("issue").map(|i| i + from) {
        from = i + 5;
        let word_start = lower[..i]
            .chars()
            .next_back()
            .is_none_or(|c| !c.is_alphanumeric());
        let after = &lower[from..];
        let number = after.trim_start_matches([' ', '#']);
        let separated = number.len() < after.len();
        if word_start && separated && number.starts_with(|c: char| c.is_ascii_digit()) {
            let n: String = number.chars().take_while(|c| c.is_ascii_digit()).collect();
            found.push(format!("issue {n}"));
        }
    }
    found
}

/// No tracked file names a place outside the repository (a `shared/` folder,
/// `spec/model.md` and its siblings, "spec §N") or an issue number: a clone
/// has none of them, and the docs/ pages hold what they held.
#[test]
fn nothing_points_outside_the_repo() {
    let root = Path::new(ROOT);
    let me = Path::new("tests").join("docs.rs");
    let mut offenders = Vec::new();
    let mut scanned = 0;
    for file in tracked_files() {
        if file == me {
            continue; // it spells the patterns out
        }
        let Ok(text) = std::fs::read_to_string(root.join(&file)) else {
            continue; // not text (images, archives)
        };
        scanned += 1;
        for (n, line) in text.lines().enumerate() {
            for what in outside_references(line) {
                offenders.push(format!("{}:{}: {what}", file.display(), n + 1));
            }
        }
    }
    assert!(scanned > 50, "only {scanned} text files scanned");
    assert!(
        offenders.is_empty(),
        "{} references to places a clone does not have:\n{}",
        offenders.len(),
        offenders.join("\n")
    );
}

/// The scanner itself finds each kind of reference and nothing in plain text.
#[test]
fn outside_reference_scanner_finds_crafted_ones() {
    assert_eq!(
        // Assembled, so that this file does not itself name such places.
        outside_references(concat!(
            "see ../sha",
            "red/spec/model.md §4 (Iss",
            "ue #12), iss",
            "ue 7"
        )),
        [
            "shared/",
            "spec/model.md",
            concat!("iss", "ue 12"),
            concat!("iss", "ue 7")
        ]
    );
    assert_eq!(outside_references("the spec §8 table"), ["spec §"]);
    assert!(outside_references(concat!(
        "docs/model.md §4; a study spec; an issue; tiss",
        "ue 5"
    ))
    .is_empty());
    assert!(outside_references("docs/studies.md §6, no issues here, issues/").is_empty());
}
