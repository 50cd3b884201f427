//! The modules of `src/` import each other in one direction only: a leaf (math, components,
//! resources, schedule) never reaches up to a loading, a loading never to the scene or the
//! simulation that contain it. A cycle would let a change anywhere in it ripple through all of
//! its modules, so this test reads every `crate::`, `super::` path in `src/` and fails on any
//! cycle between top-level modules, or between the submodules of one of them.
//!
//! It checks itself on `tests/fixtures/cyclic_src`, a tiny crate with one cycle of each kind.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source folder") {
        let path = entry.expect("readable entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The text of a file without comments and string literals (a path in a doc comment or a
/// message is no import), and without its unit-test module, which sits at the end of a file
/// and may use anything.
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            i = end;
        } else if b[i] == b'"' && (i == 0 || b[i - 1] != b'\'') {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else {
            let c = text[i..].chars().next().expect("in bounds");
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

fn ident_at(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// The first segments of the paths after every occurrence of `prefix` (`crate::`, `super::`):
/// `crate::a::b` gives `a`, `crate::{a, b::c}` gives `a` and `b`.
fn first_segments(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (at, _) in code.match_indices(prefix) {
        if at > 0 {
            let before = code[..at].chars().next_back().expect("not at start");
            if before.is_alphanumeric() || before == '_' {
                continue;
            }
        }
        let rest = code[at + prefix.len()..].trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 0;
            let mut item_start = true;
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if item_start && (c.is_alphanumeric() || c == '_') => {
                        out.insert(ident_at(&group[k..]).to_string());
                        item_start = false;
                    }
                    c if !c.is_whitespace() => item_start = false,
                    _ => {}
                }
            }
        } else {
            let name = ident_at(rest);
            if !name.is_empty() {
                out.insert(name.to_string());
            }
        }
    }
    out.retain(|n| n != "self" && n != "super");
    out
}

/// The graphs of a crate's `src`: between its top-level modules, and within each top-level
/// module between its direct submodules.
fn graphs(src: &Path) -> (Graph, BTreeMap<String, Graph>) {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut top_graph = Graph::new();
    let mut sub_graphs: BTreeMap<String, Graph> = BTreeMap::new();
    for file in files {
        let rel = file.strip_prefix(src).expect("under src");
        let parts: Vec<String> = rel
            .iter()
            .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
            .collect();
        let top = parts[0].clone();
        if top == "lib" || top == "main" {
            continue;
        }
        let code = code_of(&std::fs::read_to_string(&file).expect("readable file"));
        let crate_paths = first_segments(&code, "crate::");
        for m in &crate_paths {
            if *m != top {
                top_graph.entry(top.clone()).or_default().insert(m.clone());
            }
        }
        // Submodule edges: `super::x` from a direct submodule file (`top/sub.rs`, or
        // `top/sub/mod.rs`), and `crate::top::x` from anywhere in `top/sub`.
        let Some(sub) = parts.get(1).filter(|s| *s != "mod").cloned() else {
            continue;
        };
        let mut targets = BTreeSet::new();
        if parts.len() == 2 || (parts.len() == 3 && parts[2] == "mod") {
            targets.extend(first_segments(&code, "super::"));
        }
        targets.extend(first_segments(&code, &format!("crate::{top}::")));
        targets.remove(&sub);
        let graph = sub_graphs.entry(top).or_default();
        for t in targets {
            graph.entry(sub.clone()).or_default().insert(t);
        }
    }
    (top_graph, sub_graphs)
}

/// The strongly connected components of more than one node (Tarjan's algorithm).
fn cycles(graph: &Graph) -> Vec<Vec<String>> {
    struct State<'g> {
        graph: &'g Graph,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        on_stack: BTreeSet<&'g str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'g>(s: &mut State<'g>, v: &'g str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if s.on_stack.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            loop {
                let w = s.stack.pop().expect("v is on the stack");
                s.on_stack.remove(w);
                component.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

fn all_cycles(src: &Path) -> Vec<String> {
    let (top, subs) = graphs(src);
    let mut found: Vec<String> = cycles(&top).iter().map(|c| c.join(" <-> ")).collect();
    for (module, graph) in &subs {
        for c in cycles(graph) {
            let names: Vec<String> = c.iter().map(|s| format!("{module}::{s}")).collect();
            found.push(names.join(" <-> "));
        }
    }
    found
}

#[test]
fn the_fixture_s_cycles_are_found() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cyclic_src");
    assert_eq!(
        all_cycles(&src),
        vec![
            "alpha <-> beta <-> gamma".to_string(),
            "delta::one <-> delta::two".to_string()
        ]
    );
}

#[test]
fn paths_are_read_through_groups_and_past_comments() {
    let code = code_of("use crate::{a, b::{c, d}, e as f};\n// crate::g\nlet s = \"crate::h\";");
    let got: Vec<String> = first_segments(&code, "crate::").into_iter().collect();
    assert_eq!(got, ["a", "b", "e"]);
}

#[test]
fn src_has_no_module_cycles() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let found = all_cycles(&src);
    assert!(found.is_empty(), "module cycles in src/: {found:#?}");
}
