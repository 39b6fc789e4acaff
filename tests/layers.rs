#![cfg(not(target_arch = "wasm32"))]
//! The modules of `src/` depend one way, down the layers of ARCHITECTURE.md:
//! every `crate::m` a module names (`use crate::m::…`, `crate::{m::…, …}`, or
//! a path in the code) is in a lower layer, so there is no import cycle
//! between modules; and within one module, the files name each other
//! (`super::f`, `crate::m::f`) without a cycle (the module's `mod.rs`, which
//! declares and re-exports its files, is left out of that graph). `libm` is
//! called only from `src/math.rs` (the gateway that keeps targets
//! bit-identical), and only `src/wasm.rs` knows about wasm-bindgen and js-sys
//! (tsify derives sit behind the `typescript` feature). The checks are tested
//! on crafted sources that break each rule.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Layer of each top-level module, lowest first.
const LAYERS: &[(&str, u8)] = &[
    ("math", 0),
    ("error", 1),
    ("axes", 0),
    ("model", 1),
    ("reference", 1),
    ("disturbance", 2),
    ("metrics", 1),
    ("random", 1),
    ("control", 2),
    ("sim", 3),
    ("scenarios", 4),
    ("reproduce", 5),
    ("study", 5),
    ("tune", 6),
    ("wasm", 7),
];

/// Every `.rs` file under `src/` (but the binary and lib.rs) with its
/// top-level module and its text, test modules cut off.
fn sources() -> Vec<(String, String, String)> {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).expect("src/ is readable") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&root, &mut files);
    files
        .into_iter()
        .filter_map(|p| {
            let rel = p
                .strip_prefix(&root)
                .ok()?
                .to_string_lossy()
                .replace('\\', "/");
            if rel == "lib.rs" || rel.starts_with("bin/") {
                return None;
            }
            let top = rel.split(['/', '.']).next()?.to_string();
            let text = std::fs::read_to_string(&p).ok()?;
            let code = text.split("#[cfg(test)]").next().unwrap_or("").to_string();
            Some((rel, top, code))
        })
        .collect()
}

/// Every path that starts with `crate::` or `super::` in `code`, as
/// (`"crate"` or `"super"`, its segments), with `{…}` groups expanded:
/// `crate::{sim::config::X, math}` gives `crate sim config X` and `crate math`.
fn paths(code: &str) -> Vec<(&'static str, Vec<String>)> {
    let b = code.as_bytes();
    let mut out = Vec::new();
    for root in ["crate", "super"] {
        let pat = format!("{root}::");
        for (i, _) in code.match_indices(&pat) {
            let before = i.checked_sub(1).map(|k| b[k]);
            if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b':') {
                continue;
            }
            let mut pos = i + pat.len();
            for segs in tree(b, &mut pos) {
                out.push((if root == "crate" { "crate" } else { "super" }, segs));
            }
        }
    }
    out
}

/// The paths of one use-tree at `pos`: `a::b`, `a::{b, c::d}`, `{a, b}`, `*`.
fn tree(b: &[u8], pos: &mut usize) -> Vec<Vec<String>> {
    let skip = |pos: &mut usize| {
        while *pos < b.len() && b[*pos].is_ascii_whitespace() {
            *pos += 1;
        }
    };
    skip(pos);
    if *pos < b.len() && b[*pos] == b'{' {
        *pos += 1;
        let mut all = Vec::new();
        loop {
            skip(pos);
            if *pos >= b.len() {
                return all;
            }
            match b[*pos] {
                b'}' => {
                    *pos += 1;
                    return all;
                }
                b',' => *pos += 1,
                _ => {
                    let start = *pos;
                    all.extend(tree(b, pos));
                    if *pos == start {
                        *pos += 1; // not a path (`*`, `as x`): step over it
                    }
                }
            }
        }
    }
    let start = *pos;
    while *pos < b.len() && (b[*pos].is_ascii_alphanumeric() || b[*pos] == b'_') {
        *pos += 1;
    }
    if *pos == start {
        return Vec::new();
    }
    let ident = String::from_utf8_lossy(&b[start..*pos]).into_owned();
    if b[*pos..].starts_with(b"::") {
        *pos += 2;
        let rest = tree(b, pos);
        if rest.is_empty() {
            return vec![vec![ident]];
        }
        return rest
            .into_iter()
            .map(|mut r| {
                r.insert(0, ident.clone());
                r
            })
            .collect();
    }
    vec![vec![ident]]
}

/// A source file split into its module and its file within that module:
/// `sim/config.rs` is (`sim`, `config`), `sim/mod.rs` is (`sim`, `mod`) and
/// `math.rs` is (`math`, `mod`).
fn split(rel: &str) -> (String, String) {
    let stem = rel.trim_end_matches(".rs");
    match stem.split_once('/') {
        Some((top, file)) => (top.to_string(), file.to_string()),
        None => (stem.to_string(), "mod".to_string()),
    }
}

/// The top-level modules a file names: `crate::m`, and `super::m` from a
/// module's `mod.rs` (where `super` is the crate). Lower-case only: items
/// such as `crate::VERSION` are not modules.
fn module_refs(rel: &str, code: &str) -> BTreeSet<String> {
    let (_, file) = split(rel);
    paths(code)
        .into_iter()
        .filter(|(root, _)| *root == "crate" || (file == "mod" && rel.contains('/')))
        .filter_map(|(_, segs)| segs.into_iter().next())
        .filter(|m| m.chars().next().is_some_and(|c| c.is_lowercase()))
        .collect()
}

/// Edges between the files of each module: `super::f` from a file of the
/// module and `crate::m::f` from anywhere in `m`, where `f` is one of m's
/// files (not `mod.rs`, whose declarations and re-exports are its job).
fn file_edges(sources: &[(String, String)]) -> BTreeMap<(String, String), BTreeSet<String>> {
    let files: BTreeSet<(String, String)> = sources.iter().map(|(rel, _)| split(rel)).collect();
    let mut edges = BTreeMap::new();
    for (rel, code) in sources {
        let (top, file) = split(rel);
        if file == "mod" {
            continue;
        }
        let mut to = BTreeSet::new();
        for (root, segs) in paths(code) {
            let target = match (root, segs.as_slice()) {
                ("super", [f, ..]) => f.clone(),
                ("crate", [m, f, ..]) if *m == top => f.clone(),
                _ => continue,
            };
            if target != file && files.contains(&(top.clone(), target.clone())) {
                to.insert(target);
            }
        }
        edges.insert((top, file), to);
    }
    edges
}

/// A cycle among the files of one module, as `m: a → b → a`, if there is one.
fn file_cycle(sources: &[(String, String)]) -> Option<String> {
    let edges = file_edges(sources);
    fn visit(
        node: &(String, String),
        edges: &BTreeMap<(String, String), BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<(String, String)>,
    ) -> Option<String> {
        if let Some(at) = path.iter().position(|f| *f == node.1) {
            let mut cycle = path[at..].to_vec();
            cycle.push(node.1.clone());
            return Some(format!("{}: {}", node.0, cycle.join(" → ")));
        }
        if !done.insert(node.clone()) {
            return None;
        }
        path.push(node.1.clone());
        for next in edges.get(node).into_iter().flatten() {
            let n = (node.0.clone(), next.clone());
            if let Some(c) = visit(&n, edges, path, done) {
                return Some(c);
            }
        }
        path.pop();
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|n| visit(n, &edges, &mut Vec::new(), &mut done))
}

/// What breaks the layer rule in `sources` (file, its code), one line each.
fn layer_violations(sources: &[(String, String)]) -> Vec<String> {
    let layer: BTreeMap<&str, u8> = LAYERS.iter().copied().collect();
    let mut bad = Vec::new();
    for (file, code) in sources {
        let (top, _) = split(file);
        let Some(&mine) = layer.get(top.as_str()) else {
            bad.push(format!(
                "{file}: module {top} has no layer in tests/layers.rs"
            ));
            continue;
        };
        for dep in module_refs(file, code) {
            if dep == top {
                continue;
            }
            match layer.get(dep.as_str()) {
                Some(&l) if l < mine => {}
                Some(&l) => bad.push(format!(
                    "{file}: {top} (layer {mine}) uses crate::{dep} (layer {l})"
                )),
                None => bad.push(format!("{file}: uses crate::{dep}, which has no layer")),
            }
        }
    }
    bad
}

#[test]
fn modules_depend_down_the_layers() {
    let sources: Vec<(String, String)> = sources().into_iter().map(|(f, _, c)| (f, c)).collect();
    let bad = layer_violations(&sources);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn files_of_a_module_have_no_cycle() {
    let sources: Vec<(String, String)> = sources().into_iter().map(|(f, _, c)| (f, c)).collect();
    assert_eq!(file_cycle(&sources), None);
}

#[test]
fn libm_and_javascript_stay_in_their_gateways() {
    let mut bad = Vec::new();
    for (file, _, code) in sources() {
        if code.contains("libm::") && file != "math.rs" {
            bad.push(format!(
                "{file} calls libm directly; go through crate::math"
            ));
        }
        for js in ["wasm_bindgen", "js_sys", "web_sys", "serde_wasm_bindgen"] {
            if code.contains(js) && file != "wasm.rs" {
                bad.push(format!("{file} mentions {js}"));
            }
        }
        bad.extend(
            tsify_outside_feature(&code)
                .into_iter()
                .map(|n| format!("{file}:{n}: tsify outside the typescript feature")),
        );
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Lines (1-based) where `tsify` appears other than inside a
/// `#[cfg_attr(feature = "typescript", …)]` attribute, which may span lines.
fn tsify_outside_feature(code: &str) -> Vec<usize> {
    code.match_indices("tsify")
        .filter(|(i, _)| {
            let inside = code[..*i].rfind("#[").is_some_and(|at| {
                let attr: String = code[at..*i].split_whitespace().collect();
                attr.starts_with("#[cfg_attr(feature=\"typescript\"") && !attr.contains(']')
            });
            !inside
        })
        .map(|(i, _)| code[..i].matches('\n').count() + 1)
        .collect()
}

/// The tsify check accepts a feature-gated attribute over several lines and
/// fails on a derive outside it.
#[test]
fn tsify_check_reads_attributes_over_lines() {
    let gated =
        "#[cfg_attr(\n    feature = \"typescript\",\n    tsify(type = \"X\")\n)]\nstruct A;";
    assert!(tsify_outside_feature(gated).is_empty());
    let bare = "#[derive(Debug)]\n#[derive(tsify::Tsify)]\nstruct B;";
    assert_eq!(tsify_outside_feature(bare), [2]);
    let after = "#[cfg_attr(feature = \"typescript\", derive(X))]\nuse tsify::Tsify;";
    assert_eq!(tsify_outside_feature(after), [2]);
}

fn crafted(files: &[(&str, &str)]) -> Vec<(String, String)> {
    files
        .iter()
        .map(|(f, c)| (f.to_string(), c.to_string()))
        .collect()
}

/// The path reader sees plain paths, grouped `crate::{…}` imports, nested
/// groups and `super::`, and skips items and look-alikes.
#[test]
fn paths_are_read_with_groups_and_super() {
    let code = "use crate::{sim::config::X, math};\nuse super::{trace::{A, B}, runner};\n\
                crate::VERSION; crate::model::f(x); my_crate::z; self::super::w;";
    let got: Vec<String> = paths(code)
        .into_iter()
        .map(|(r, s)| format!("{r} {}", s.join(" ")))
        .collect();
    assert_eq!(
        got,
        [
            "crate sim config X",
            "crate math",
            "crate VERSION",
            "crate model f",
            "super trace A",
            "super trace B",
            "super runner",
        ]
    );
    let refs = module_refs("study.rs", "use crate::{sim::X, math}; crate::VERSION;");
    assert_eq!(refs.into_iter().collect::<Vec<_>>(), ["math", "sim"]);
}

/// The layer check fails on a crafted wrong-way import, grouped or not.
#[test]
fn layer_check_fails_on_a_crafted_upward_import() {
    let same_layer = crafted(&[("math.rs", "use crate::axes::Axis;")]);
    assert!(layer_violations(&same_layer)
        .iter()
        .any(|b| b.contains("math (layer 0) uses crate::axes")));
    let grouped = crafted(&[("model/dynamics.rs", "use crate::{math, sim::SimConfig};")]);
    let bad = layer_violations(&grouped);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].contains("uses crate::sim (layer 3)"), "{bad:?}");
    let fine = crafted(&[("sim/runner.rs", "use crate::{math, control::AxisLaw};")]);
    assert!(layer_violations(&fine).is_empty());
}

/// The cycle check fails on a crafted cycle between files of one module,
/// through `super::` or `crate::m::` paths, and ignores `mod.rs`.
#[test]
fn cycle_check_fails_on_a_crafted_cycle() {
    let cycle = crafted(&[
        ("sim/config.rs", "use super::theory::TheoryConfig;"),
        (
            "sim/theory.rs",
            "use super::{runner::RunResult, config::SimConfig};",
        ),
        ("sim/runner.rs", "use crate::sim::theory::Observer;"),
        (
            "sim/mod.rs",
            "pub use config::SimConfig; pub use runner::simulate;",
        ),
    ]);
    let found = file_cycle(&cycle).unwrap_or_default();
    assert!(
        found == "sim: config → theory → config" || found == "sim: runner → theory → runner",
        "{found}"
    );
    let acyclic = crafted(&[
        ("sim/config.rs", "use super::world::World;"),
        (
            "sim/runner.rs",
            "use super::{config::SimConfig, world::Lag};",
        ),
        ("sim/world.rs", "use super::SimConfig;"),
        ("sim/mod.rs", "pub use runner::simulate; use super::x;"),
    ]);
    assert_eq!(file_cycle(&acyclic), None);
}
