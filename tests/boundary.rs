//! Where the library ends: read from the sources, so that a module that starts importing the
//! CLI's crates, or a module that starts needing one that needs it, fails here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The binary's own files: everything else is library.
const BINARY: [&str; 3] = ["commands", "main.rs", "cli.rs"];

/// Crates only the binary may use.
const BINARY_CRATES: [&str; 4] = ["clap", "anyhow", "indicatif", "ctrlc"];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Each source file below src with its path relative to src and its code (comments dropped:
/// a doc comment may name a crate or a module without using it).
fn library_sources() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(&src)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            let text = std::fs::read_to_string(&p).unwrap();
            let code: Vec<&str> = text
                .lines()
                .map(|l| l.split("//").next().unwrap_or(""))
                .collect();
            (rel, code.join("\n"))
        })
        .collect()
}

/// The top-level module a file belongs to (`deposition/pile.rs` → `deposition`); `None` for the
/// crate root.
fn top_module(rel: &str) -> Option<&str> {
    let first = rel.split('/').next().unwrap();
    let name = first.strip_suffix(".rs").unwrap_or(first);
    (name != "lib").then_some(name)
}

/// The identifiers that follow `prefix` in `code` (`crate::` → the modules named).
fn after<'a>(code: &'a str, prefix: &str) -> Vec<&'a str> {
    let mut names = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        names.push(&rest[..end]);
        // `use crate::{a, b::c}`: every name at the brace's top level.
        if end == 0 && rest.starts_with('{') {
            let close = rest.find('}').unwrap_or(rest.len());
            for part in rest[1..close].split(',') {
                let name = part.trim().split("::").next().unwrap_or("").trim();
                if !name.is_empty() {
                    names.push(name);
                }
            }
        }
    }
    names
}

#[test]
fn no_module_below_the_commands_imports_clap_anyhow_indicatif_or_ctrlc() {
    let mut offenders = Vec::new();
    for (rel, code) in library_sources() {
        if BINARY
            .iter()
            .any(|b| rel == *b || rel.starts_with(&format!("{b}/")))
        {
            continue;
        }
        for krate in BINARY_CRATES {
            let used = code.lines().any(|l| {
                let l = l.trim_start();
                l.starts_with(&format!("use {krate}"))
                    || l.contains(&format!("{krate}::"))
                    || l.contains(&format!("extern crate {krate}"))
            });
            if used {
                offenders.push(format!("src/{rel} uses {krate}"));
            }
        }
    }
    assert!(offenders.is_empty(), "{offenders:#?}");
}

#[test]
fn the_library_modules_depend_on_each_other_without_a_circle() {
    let files = library_sources();
    let modules: BTreeSet<&str> = files
        .iter()
        .filter_map(|(rel, _)| top_module(rel))
        .filter(|m| !BINARY.iter().any(|b| b.trim_end_matches(".rs") == *m))
        .collect();
    // Which module uses which, and one line that shows it.
    let mut uses: BTreeMap<&str, BTreeMap<&str, String>> = BTreeMap::new();
    for (rel, code) in &files {
        let Some(from) = top_module(rel).filter(|m| modules.contains(m)) else {
            continue;
        };
        for name in after(code, "crate::") {
            if name != from && modules.contains(name) {
                uses.entry(from)
                    .or_default()
                    .entry(name)
                    .or_insert_with(|| rel.clone());
            }
        }
    }
    assert!(
        uses.get("deposition")
            .is_some_and(|d| d.contains_key("packing")),
        "the scan finds the edges it should: {uses:?}"
    );
    // Depth-first search; a module met again on the current path closes a circle.
    fn visit<'a>(
        m: &'a str,
        uses: &BTreeMap<&'a str, BTreeMap<&'a str, String>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
        circles: &mut Vec<String>,
    ) {
        if let Some(i) = path.iter().position(|p| *p == m) {
            let mut circle = path[i..].to_vec();
            circle.push(m);
            let shown: Vec<String> = circle
                .windows(2)
                .map(|w| format!("{} -> {} (src/{})", w[0], w[1], uses[w[0]][w[1]]))
                .collect();
            circles.push(shown.join(", "));
            return;
        }
        if !done.insert(m) {
            return;
        }
        path.push(m);
        for next in uses.get(m).into_iter().flat_map(|n| n.keys()) {
            visit(next, uses, path, done, circles);
        }
        path.pop();
    }
    let (mut done, mut circles) = (BTreeSet::new(), Vec::new());
    for m in &modules {
        visit(m, &uses, &mut Vec::new(), &mut done, &mut circles);
    }
    assert!(circles.is_empty(), "{circles:#?}");
}
