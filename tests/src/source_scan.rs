//! Reading the workspace's own Rust sources for the rules of the tree (issue 13: no circle
//! of imports inside a crate, no function over 100 lines): which files, their code with
//! comments and literals blanked out (and test modules, where they do not count), and the
//! functions in it.

use std::path::{Path, PathBuf};

/// The source folders of the workspace's crates, from the repository's root.
pub const CRATES: [&str; 15] = [
    "core/codec/src",
    "core/model/src",
    "core/trajectory/src",
    "core/control/src",
    "formats/src",
    "fmu/abi/src",
    "fmu/description/src",
    "fmu/glue/src",
    "fmu/plant/src",
    "fmu/controller/src",
    "fmu/pack/src",
    "harness/src",
    "tests/src",
    "verification/src",
    "runtime/src",
];

/// The `.rs` files under `dir`, leaving out `tests` folders (test code inside `src`).
pub fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    collect(dir, &|name| name != "tests", &mut out);
    out.sort();
    out
}

/// Every `.rs` file under `dir`, tests, benches and examples included (not `target` or a
/// hidden folder).
pub fn all_rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    collect(
        dir,
        &|name| name != "target" && !name.starts_with('.'),
        &mut out,
    );
    out.sort();
    out
}

fn collect(dir: &Path, enter: &dyn Fn(&str) -> bool, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if path
                .file_name()
                .is_some_and(|n| enter(&n.to_string_lossy()))
            {
                collect(&path, enter, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// What the lexer is inside of.
#[derive(Clone, Copy, PartialEq)]
enum Inside {
    Code,
    LineComment,
    /// A block comment, nested this deep.
    BlockComment(usize),
    Str,
    /// A raw string closed by `"` and this many `#`.
    RawStr(usize),
}

fn is_ident(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || *c == '_')
}

/// Where a raw string starts at `i` (`r"`, `r#"`, `br"`...): the number of `#`.
fn raw_string_at(chars: &[char], i: usize) -> Option<usize> {
    if chars[i] != 'r' {
        return None;
    }
    let before = i.checked_sub(1).map(|b| &chars[b]);
    let prefix_ok = match before {
        Some('b') => !is_ident(i.checked_sub(2).map(|b| &chars[b])),
        other => !is_ident(other),
    };
    let hashes = chars[i + 1..].iter().take_while(|c| **c == '#').count();
    (prefix_ok && chars.get(i + 1 + hashes) == Some(&'"')).then_some(hashes)
}

/// The length of the char literal at `i` (`'x'`, `'\n'`, `'\u{7f}'`), or none for a
/// lifetime (`'a`).
fn char_literal_at(chars: &[char], i: usize) -> Option<usize> {
    if chars.get(i + 1) == Some(&'\\') {
        let close = chars[i + 2..].iter().position(|c| *c == '\'')?;
        return Some(close + 3);
    }
    (chars.get(i + 2) == Some(&'\'')).then_some(3)
}

/// One step of the lexer at `i`: how many chars it takes, whether they are code (kept)
/// or not (blanked), and what it is inside of after them.
fn lex(chars: &[char], i: usize, inside: Inside) -> (usize, bool, Inside) {
    let (c, next) = (chars[i], chars.get(i + 1).copied());
    match inside {
        Inside::Code => match (c, next) {
            ('/', Some('/')) => (2, false, Inside::LineComment),
            ('/', Some('*')) => (2, false, Inside::BlockComment(1)),
            ('"', _) => (1, false, Inside::Str),
            ('\'', _) => match char_literal_at(chars, i) {
                Some(n) => (n, false, Inside::Code),
                None => (1, true, Inside::Code),
            },
            _ => match raw_string_at(chars, i) {
                Some(hashes) => (hashes + 2, false, Inside::RawStr(hashes)),
                None => (1, true, Inside::Code),
            },
        },
        Inside::LineComment if c == '\n' => (1, true, Inside::Code),
        Inside::LineComment => (1, false, inside),
        Inside::BlockComment(depth) => match (c, next) {
            ('*', Some('/')) if depth == 1 => (2, false, Inside::Code),
            ('*', Some('/')) => (2, false, Inside::BlockComment(depth - 1)),
            ('/', Some('*')) => (2, false, Inside::BlockComment(depth + 1)),
            _ => (1, false, inside),
        },
        Inside::Str => match c {
            '\\' => (2, false, inside),
            '"' => (1, false, Inside::Code),
            _ => (1, false, inside),
        },
        Inside::RawStr(hashes) => {
            let closing = chars[i + 1..]
                .iter()
                .take(hashes)
                .filter(|c| **c == '#')
                .count();
            if c == '"' && closing == hashes {
                (hashes + 1, false, Inside::Code)
            } else {
                (1, false, inside)
            }
        }
    }
}

/// [`code`] without test modules: nothing from a `#[cfg(test)]` before a `mod` on (a
/// `#[cfg(test)]` on a single item leaves the rest).
pub fn code_only(text: &str) -> String {
    cut_at_test_module(&code(text))
}

/// `text` with every comment, string and char literal replaced by spaces (line breaks
/// kept, so lines keep their numbers).
pub fn code(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let (mut i, mut inside) = (0, Inside::Code);
    while i < chars.len() {
        let (taken, keep, after) = lex(&chars, i, inside);
        for &c in &chars[i..(i + taken).min(chars.len())] {
            out.push(if keep || c == '\n' { c } else { ' ' });
        }
        (i, inside) = (i + taken, after);
    }
    out
}

fn cut_at_test_module(code: &str) -> String {
    let lines: Vec<&str> = code.lines().collect();
    let opens_module = |l: &str| {
        let l = l.trim_start();
        ["mod ", "pub mod ", "pub(crate) mod "]
            .iter()
            .any(|p| l.starts_with(p))
    };
    let cut = (0..lines.len()).find(|&n| {
        lines[n].trim_start().starts_with("#[cfg(test)]")
            && lines.get(n + 1).is_some_and(|l| opens_module(l))
    });
    match cut {
        Some(n) => lines[..n].join("\n"),
        None => code.to_string(),
    }
}

/// One function of a file's code.
#[derive(Clone, Debug, PartialEq)]
pub struct Function {
    /// Its name.
    pub name: String,
    /// The line of its `fn` [1-based].
    pub line: usize,
    /// From the `fn` line to the line of the closing brace, both counted.
    pub lines: usize,
}

/// The functions with a body in `code` (the output of [`code`] or [`code_only`]), nested
/// ones too.
pub fn functions(code: &str) -> Vec<Function> {
    let chars: Vec<char> = code.chars().collect();
    let mut line_at = Vec::with_capacity(chars.len());
    let mut line = 1;
    for c in &chars {
        line_at.push(line);
        line += usize::from(*c == '\n');
    }
    let mut found = Vec::new();
    for at in 0..chars.len() {
        let is_fn = chars[at] == 'f'
            && chars.get(at + 1) == Some(&'n')
            && chars.get(at + 2).is_some_and(|c| c.is_whitespace())
            && !is_ident(at.checked_sub(1).map(|b| &chars[b]));
        if !is_fn {
            continue;
        }
        let name: String = chars[at + 2..]
            .iter()
            .skip_while(|c| c.is_whitespace())
            .take_while(|c| is_ident(Some(c)))
            .collect();
        if let Some(end) = body_end(&chars, at) {
            found.push(Function {
                name,
                line: line_at[at],
                lines: line_at[end] - line_at[at] + 1,
            });
        }
    }
    found
}

/// The index of the brace closing the body of the `fn` at `at`, or none for a declaration
/// without a body (in a trait or an `extern` block). The signature's `;` inside brackets
/// (`-> [f64; 4]`) does not end it.
fn body_end(chars: &[char], at: usize) -> Option<usize> {
    let mut brackets = 0usize;
    let mut open = None;
    for (k, c) in chars.iter().enumerate().skip(at) {
        match c {
            '(' | '[' => brackets += 1,
            ')' | ']' => brackets = brackets.saturating_sub(1),
            ';' if brackets == 0 => return None,
            '{' if brackets == 0 => {
                open = Some(k);
                break;
            }
            _ => {}
        }
    }
    let mut depth = 0usize;
    for (k, c) in chars.iter().enumerate().skip(open?) {
        match c {
            '{' => depth += 1,
            '}' if depth == 1 => return Some(k),
            '}' => depth -= 1,
            _ => {}
        }
    }
    None
}
