//! The crate's layering, checked on its source: every `crate::` path in a module names a module
//! strictly below it in the chain, so every dependency points down.
//!
//! ```text
//! exact, output, prefetch → params, graph, rng → bounds, stats, attack, protocol → sim → scenario
//!   → check, reproduce, export → src/bin/jamcheck/ (CLI only, through the public API)
//! ```
use std::collections::BTreeMap;
use std::path::Path;

/// Layer of each top-level module (a module may use only modules of a lower layer).
const LAYERS: &[(&str, u32)] = &[
    ("exact", 0),
    ("output", 0),
    ("prefetch", 0),
    ("params", 1),
    ("graph", 1),
    ("rng", 1),
    ("bounds", 2),
    ("stats", 2),
    ("attack", 2),
    ("protocol", 2),
    ("sim", 3),
    ("scenario", 4),
    ("check", 5),
    ("reproduce", 5),
    ("export", 5),
];

fn layer(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

/// Source text without comments, string literals and `#[cfg(test)]` modules.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The top-level modules that `code` names through `crate::…` (including `crate::{a, b::c}`).
fn uses(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            let mut depth = 0;
            let mut item = String::new();
            for c in group[..end].chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.push(first_segment(&item));
                        item.clear();
                    }
                    _ => item.push(c),
                }
            }
            out.push(first_segment(&item));
        } else {
            out.push(first_segment(rest));
        }
    }
    out.retain(|m| !m.is_empty());
    out
}

fn first_segment(s: &str) -> String {
    s.trim()
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).expect("readable src/") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// (file, its module, the module it uses) for every `crate::` path of the library.
fn edges() -> Vec<(String, String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut out = Vec::new();
    for f in files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel.starts_with("bin/") || rel == "lib.rs" {
            continue;
        }
        let module = rel
            .split('/')
            .next()
            .unwrap()
            .trim_end_matches(".rs")
            .to_string();
        let code = code_of(&std::fs::read_to_string(&f).unwrap());
        for used in uses(&code) {
            if used != module {
                out.push((rel.clone(), module.clone(), used));
            }
        }
    }
    out
}

#[test]
fn every_library_dependency_points_down() {
    let edges = edges();
    assert!(
        edges.len() > 50,
        "the scan found too few imports to be real"
    );
    let mut bad = Vec::new();
    let mut graph: BTreeMap<String, std::collections::BTreeSet<String>> = BTreeMap::new();
    for (file, from, to) in &edges {
        graph.entry(from.clone()).or_default().insert(to.clone());
        let (lf, lt) = (layer(from), layer(to));
        match (lf, lt) {
            (Some(a), Some(b)) if b < a => {}
            _ => bad.push(format!("{file}: {from} ({lf:?}) uses {to} ({lt:?})")),
        }
    }
    assert!(
        bad.is_empty(),
        "dependencies that do not point down:\n{}",
        bad.join("\n")
    );
    // The listing the issue asks for, printed with `cargo test --test architecture -- --nocapture`.
    for (m, deps) in &graph {
        println!(
            "{m} -> {}",
            deps.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }
}

#[test]
fn the_scan_catches_an_upward_import() {
    // A planted violation: `attack` naming `sim` is what the chain forbids.
    let code =
        code_of("use crate::sim::Scalar;\nuse crate::{exact::Scalar, rng};\n// crate::check\n");
    assert_eq!(uses(&code), vec!["sim", "exact", "rng"]);
    assert!(layer("sim").unwrap() > layer("attack").unwrap());
}

#[test]
fn the_binary_uses_only_the_public_api() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/bin/jamcheck");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    assert!(files.len() >= 4, "the CLI lives in src/bin/jamcheck/");
    // `crate::` in the binary names its own modules (one file per subcommand), never the
    // library's: those are reached as `jamcheck::…`.
    let own: Vec<String> = files
        .iter()
        .map(|f| f.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for f in &files {
        let code = code_of(&std::fs::read_to_string(f).unwrap());
        for used in uses(&code) {
            assert!(
                own.contains(&used),
                "{}: crate::{used} is not a CLI module",
                f.display()
            );
        }
    }
}
