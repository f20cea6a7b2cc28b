//! Issue 13's rule "no circle of imports inside a crate": in every crate of the workspace,
//! the top-level modules (`src/<name>.rs` or `src/<name>/`) that one names through a
//! `crate::<name>` path form no cycle. Comments and doc comments do not count (a doc link
//! is no import), nor does test code (a `#[cfg(test)]` module, or a `tests` folder inside
//! `src`): [`dualv_tests::source_scan`] reads the code.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use dualv_tests::source_scan::{code_only, rust_files, CRATES};

/// Where one module names another: the file and the line.
type Edges = BTreeMap<String, BTreeMap<String, (PathBuf, usize)>>;

/// The module names at the head of the paths after one `crate::`: `a` for
/// `crate::a::X`, `a` and `b` for `crate::{a::X, b}`, none for an item of the crate's root
/// (`crate::Error`, which starts with a capital).
fn heads(rest: &str) -> Vec<String> {
    let name = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let names = match rest.strip_prefix('{') {
        None => vec![name(rest)],
        Some(group) => {
            let (mut depth, mut names, mut start) = (0usize, Vec::new(), 0);
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        names.push(name(&group[start..i]));
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            names.push(name(&group[start..]));
            names
        }
    };
    names
        .into_iter()
        .filter(|n| n.chars().next().is_some_and(|c| c.is_ascii_lowercase()) && n != "self")
        .collect()
}

/// The `crate::<name>` paths of `text`'s code (no comment, no literal, no test module),
/// with their line.
fn crate_paths(text: &str) -> Vec<(String, usize)> {
    let mut found = Vec::new();
    for (n, code) in code_only(text).lines().enumerate() {
        for (at, _) in code.match_indices("crate::") {
            let rest = &code[at + "crate::".len()..];
            found.extend(heads(rest).into_iter().map(|name| (name, n + 1)));
        }
    }
    found
}

/// The module graph of the crate whose sources are in `src`.
fn module_edges(src: &Path) -> Edges {
    let mut edges = Edges::new();
    for file in rust_files(src) {
        let relative = file.strip_prefix(src).unwrap();
        let first = relative.components().next().unwrap().as_os_str();
        let module = Path::new(first)
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let text = std::fs::read_to_string(&file).unwrap();
        for (target, line) in crate_paths(&text) {
            if target != module {
                let from = edges.entry(module.clone()).or_default();
                from.entry(target).or_insert((file.clone(), line));
            }
        }
    }
    edges
}

/// A cycle of `edges`, as the modules in order (the first repeated at the end).
fn find_cycle(edges: &Edges) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &Edges,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = path.iter().position(|m| m == node) {
            let mut cycle = path[at..].to_vec();
            cycle.push(node.to_string());
            return Some(cycle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in edges.get(node).into_iter().flat_map(|e| e.keys()) {
            if let Some(cycle) = visit(next, edges, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|node| visit(node, edges, &mut Vec::new(), &mut done))
}

#[test]
fn issue_13_no_crate_has_a_circle_of_imports() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut circles = Vec::new();
    for krate in CRATES {
        let src = root.join(krate);
        assert!(src.is_dir(), "{} is not a folder", src.display());
        let edges = module_edges(&src);
        if let Some(cycle) = find_cycle(&edges) {
            let steps: Vec<String> = cycle
                .windows(2)
                .map(|w| {
                    let (file, line) = &edges[&w[0]][&w[1]];
                    format!("{} -> {} ({}:{line})", w[0], w[1], file.display())
                })
                .collect();
            circles.push(format!("{krate}: {}", steps.join(", ")));
        }
    }
    assert!(
        circles.is_empty(),
        "circles of imports:\n{}",
        circles.join("\n")
    );
}

/// The scan itself: a `crate::` path in code counts, in a comment or in test code not.
#[test]
fn the_scan_counts_code_only() {
    let text = "use crate::a::X;\n/// [`crate::b::Y`]\nlet z = crate::c::f(); // crate::d\n#[cfg(test)]\nmod tests;\nuse crate::e;\n";
    let names: Vec<String> = crate_paths(text).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["a", "c"]);
    let grouped = "use crate::{f::{X, Y}, g, Error, self};\n#[cfg(test)]\nfn only_in_tests() {}\nuse crate::h::Z;\n";
    let names: Vec<String> = crate_paths(grouped).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["f", "g", "h"]);
    let mut edges = Edges::new();
    let at = (PathBuf::from("x.rs"), 1);
    edges
        .entry("a".into())
        .or_default()
        .insert("b".into(), at.clone());
    assert_eq!(find_cycle(&edges), None);
    edges.entry("b".into()).or_default().insert("a".into(), at);
    assert_eq!(
        find_cycle(&edges),
        Some(vec!["a".into(), "b".into(), "a".into()])
    );
}
