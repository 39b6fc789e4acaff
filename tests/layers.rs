#![cfg(not(target_arch = "wasm32"))]
//! The modules of `src/` depend one way, down the layers of ARCHITECTURE.md:
//! every `crate::m` a module names is in a lower layer, so there is no import
//! cycle. `libm` is called only from `src/math.rs` (the gateway that keeps
//! targets bit-identical), and only `src/wasm.rs` knows about wasm-bindgen and
//! js-sys (tsify derives sit behind the `typescript` feature).

use std::collections::BTreeMap;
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
    ("wasm", 6),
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

fn crate_refs(code: &str) -> impl Iterator<Item = &str> {
    code.match_indices("crate::").filter_map(|(i, _)| {
        let rest = &code[i + 7..];
        let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_'))?;
        let m = &rest[..end];
        m.chars().next()?.is_lowercase().then_some(m)
    })
}

#[test]
fn modules_depend_down_the_layers() {
    let layer: BTreeMap<&str, u8> = LAYERS.iter().copied().collect();
    let mut bad = Vec::new();
    for (file, top, code) in sources() {
        let Some(&mine) = layer.get(top.as_str()) else {
            bad.push(format!(
                "{file}: module {top} has no layer in tests/layers.rs"
            ));
            continue;
        };
        for dep in crate_refs(&code) {
            if dep == top {
                continue;
            }
            match layer.get(dep) {
                Some(&l) if l < mine => {}
                Some(&l) => bad.push(format!(
                    "{file}: {top} (layer {mine}) uses crate::{dep} (layer {l})"
                )),
                None => bad.push(format!("{file}: uses crate::{dep}, which has no layer")),
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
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
        for (n, line) in code.lines().enumerate() {
            if line.contains("tsify") && !line.contains("feature = \"typescript\"") {
                bad.push(format!(
                    "{file}:{}: tsify outside the typescript feature",
                    n + 1
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The check itself notices a wrong-way dependency.
#[test]
fn crate_refs_reads_paths() {
    let refs: Vec<&str> =
        crate_refs("use crate::sim::config::X; crate::VERSION; crate::math::sin(x)").collect();
    assert_eq!(refs, ["sim", "math"]);
}
