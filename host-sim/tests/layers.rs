//! The layering of `host-sim/src`: every `crate::<module>` reference (in a
//! `use` or in a path) of a file names the top-level module it depends on;
//! among the top-level modules these dependencies must form no cycle, so
//! that every arrow points down. No source file may be over 600 lines.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Most lines a source file may have.
const MAX_LINES: usize = 600;

/// The top-level modules from the top layer down: a module may use only
/// those after it.
const LAYERS: [&str; 7] = [
    "commands", "board", "sweep", "studies", "render", "analysis", "engine",
];

/// Every `.rs` file under `dir`.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file under `src` belongs to: its first folder,
/// or its stem for a file directly in `src`; `None` for the crate roots.
fn top_module(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let mut parts = rel.components();
    let first = parts.next()?.as_os_str().to_str()?.to_string();
    if parts.next().is_some() {
        return Some(first);
    }
    let stem = first.strip_suffix(".rs")?.to_string();
    (stem != "lib" && stem != "main").then_some(stem)
}

/// The code of a file without its comments (doc comments name modules in
/// prose and links, which are not dependencies) and string literals.
fn code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for d in chars.by_ref() {
                    if d == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '/' if chars.peek() == Some(&'*') => {
                let mut prev = ' ';
                for d in chars.by_ref() {
                    if prev == '*' && d == '/' {
                        break;
                    }
                    prev = d;
                }
            }
            '"' => {
                let mut escaped = false;
                for d in chars.by_ref() {
                    if escaped {
                        escaped = false;
                    } else if d == '\\' {
                        escaped = true;
                    } else if d == '"' {
                        break;
                    }
                }
                out.push_str("\"\"");
            }
            _ => out.push(c),
        }
    }
    out
}

fn ident_start(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// The top-level modules `text` refers to as `crate::<module>`, also in
/// grouped imports (`use crate::{a::X, b}`).
fn references(text: &str) -> BTreeSet<String> {
    let code = code(text);
    let mut out = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue; // `host_crate::`, not this crate
        }
        let after = rest.trim_start();
        if let Some(group) = after.strip_prefix('{') {
            // The first segment of each item at the group's top level.
            let mut depth = 0usize;
            let mut item_start = true;
            let mut pos = 0;
            let bytes = group.as_bytes();
            while pos < bytes.len() {
                let c = bytes[pos] as char;
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if item_start && depth == 0 && !c.is_whitespace() => {
                        let name = ident_start(&group[pos..]);
                        if !name.is_empty() && name != "self" {
                            pos += name.len();
                            out.insert(name);
                            item_start = false;
                            continue;
                        }
                        item_start = false;
                    }
                    _ => {}
                }
                pos += 1;
            }
        } else {
            let name = ident_start(after);
            if !name.is_empty() {
                out.insert(name);
            }
        }
    }
    out
}

/// A cycle in `graph` (each node's successors), as the path that closes
/// it (`a -> b -> a`), if there is one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        marks: &mut BTreeMap<String, Mark>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        marks.insert(node.to_string(), Mark::Open);
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            match marks.get(next).copied().unwrap_or(Mark::New) {
                Mark::Open => {
                    let start = path.iter().position(|n| n == next).unwrap_or(0);
                    let mut cycle = path[start..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                Mark::New => {
                    if let Some(c) = visit(next, graph, marks, path) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        path.pop();
        marks.insert(node.to_string(), Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for node in graph.keys() {
        if marks.get(node).copied().unwrap_or(Mark::New) == Mark::New
            && let Some(c) = visit(node, graph, &mut marks, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The dependency graph among the top-level modules of `src`.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    sources(src, &mut files);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let Some(top) = top_module(src, f) else {
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let deps = graph.entry(top.clone()).or_default();
        deps.extend(references(&text).into_iter().filter(|m| *m != top));
    }
    graph
}

#[test]
fn no_cycle_among_top_level_modules() {
    let graph = module_graph(&src_dir());
    assert!(graph.contains_key("engine") && graph.contains_key("commands"));
    for (m, deps) in &graph {
        assert!(
            graph.contains_key(m),
            "{m} is not a top-level module of src"
        );
        for d in deps {
            assert!(
                graph.contains_key(d),
                "{m} refers to crate::{d}, not a top-level module"
            );
        }
    }
    if let Some(cycle) = find_cycle(&graph) {
        let edges: Vec<String> = graph
            .iter()
            .map(|(m, deps)| format!("{m} -> {}", Vec::from_iter(deps.iter().cloned()).join(", ")))
            .collect();
        panic!(
            "import cycle among host-sim's top-level modules: {}\n(every module's uses: {})",
            cycle.join(" -> "),
            edges.join("; ")
        );
    }
}

#[test]
fn every_arrow_points_down_the_layers() {
    let graph = module_graph(&src_dir());
    let layer = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut up = Vec::new();
    for (m, deps) in &graph {
        let Some(lm) = layer(m) else {
            panic!("top-level module {m} is in no layer: add it to LAYERS and to the README");
        };
        up.extend(
            deps.iter()
                .filter(|d| layer(d).is_none_or(|ld| ld <= lm))
                .map(|d| format!("{m} -> {d}")),
        );
    }
    assert!(
        up.is_empty(),
        "uses against the layer order {}: {}",
        LAYERS.join(" > "),
        up.join(", ")
    );
}

#[test]
fn no_source_file_over_600_lines() {
    let src = src_dir();
    let mut files = Vec::new();
    sources(&src, &mut files);
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let n = std::fs::read_to_string(f).ok()?.lines().count();
            let name = f.strip_prefix(&src).unwrap_or(f).display();
            (n > MAX_LINES).then(|| format!("src/{name} ({n} lines)"))
        })
        .collect();
    assert!(
        long.is_empty(),
        "source files over {MAX_LINES} lines: {}",
        long.join(", ")
    );
}

fn graph_of(edges: &[(&str, &str)]) -> BTreeMap<String, BTreeSet<String>> {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (a, b) in edges {
        g.entry((*a).to_string())
            .or_default()
            .insert((*b).to_string());
        g.entry((*b).to_string()).or_default();
    }
    g
}

#[test]
fn the_cycle_finder_finds_a_cycle_and_only_a_cycle() {
    let layered = graph_of(&[("a", "b"), ("a", "c"), ("b", "c"), ("c", "d")]);
    assert_eq!(find_cycle(&layered), None);
    let circle = graph_of(&[("a", "b"), ("b", "c"), ("c", "d"), ("d", "b")]);
    assert_eq!(
        find_cycle(&circle).map(|c| c.join(" -> ")),
        Some("b -> c -> d -> b".to_string())
    );
    let self_loop = graph_of(&[("a", "a")]);
    assert_eq!(find_cycle(&self_loop).map(|c| c.len()), Some(2));
}

#[test]
fn references_are_read_from_uses_and_paths_not_comments() {
    let text = "use crate::engine::Study;\n\
                use crate::{analysis::stats, render::{figure, report}, self};\n\
                /// See [`crate::board`].\n\
                // crate::sweep is not used\n\
                fn f() { let _ = crate::studies::point::PointStudy::default(); }\n\
                const S: &str = \"crate::commands\";\n\
                use host_crate::x;\n";
    let found: Vec<String> = references(text).into_iter().collect();
    assert_eq!(found, ["analysis", "engine", "render", "studies"]);
}
