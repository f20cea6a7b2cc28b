//! Issue 13's rule "no function over 100 lines" (the developers' guide: about 100), in
//! every crate of the workspace, its tests, benches and examples included: a function that
//! long does several things, and the reader of a plan-then-execute tree should see them
//! named.

use std::path::Path;

use dualv_tests::source_scan::{all_rust_files, code, code_only, functions, Function, CRATES};

/// The longest a function may be, from its `fn` line to its closing brace.
const MAX_LINES: usize = 100;

#[test]
fn issue_13_no_function_is_over_100_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut long = Vec::new();
    let mut seen = 0;
    for krate in CRATES {
        let src = root.join(krate);
        assert!(src.is_dir(), "{} is not a folder", src.display());
        let crate_root = src.parent().unwrap();
        for file in all_rust_files(crate_root) {
            let text = std::fs::read_to_string(&file).unwrap();
            for f in functions(&code(&text)) {
                seen += 1;
                if f.lines > MAX_LINES {
                    let at = file.strip_prefix(&root).unwrap_or(&file).display();
                    long.push(format!("{at}:{} fn {}: {} lines", f.line, f.name, f.lines));
                }
            }
        }
    }
    // The scan must have read the tree, or an empty result proves nothing.
    assert!(seen > 1000, "only {seen} functions found");
    assert!(
        long.is_empty(),
        "functions over {MAX_LINES} lines:\n{}",
        long.join("\n")
    );
}

fn scanned(text: &str) -> Vec<(String, usize, usize)> {
    functions(&code_only(text))
        .into_iter()
        .map(|Function { name, line, lines }| (name, line, lines))
        .collect()
}

/// What hides braces or a `fn` from a naive count: literals, comments, lifetimes, an
/// array type in a signature, a declaration without a body, a test module.
#[test]
fn the_scan_counts_lines_of_code_bodies() {
    let text = r####"
fn a<'x>(s: &'x str) -> [f64; 4] {
    let open = '{';
    let text = "}}} fn fake() {";
    let raw = r#"} "# ;
    /* } /* nested } */ } */
    // }
    let escaped = '\'';
    [0.0; 4]
}
trait T {
    fn declared(&self) -> u8;
}
pub(crate) unsafe extern "C" fn b(f: fn(u8) -> u8) {
    fn inner() {}
}
#[cfg(test)]
fn only_in_tests() {}
#[cfg(test)]
mod tests {
    fn hidden() {}
}
"####;
    assert_eq!(
        scanned(text),
        [
            ("a".to_string(), 2, 9),
            ("b".to_string(), 14, 3),
            ("inner".to_string(), 15, 1),
            ("only_in_tests".to_string(), 18, 1),
        ]
    );
}
