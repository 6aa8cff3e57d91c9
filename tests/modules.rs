//! The module graph of `src/` has no circle: no module uses one that uses it.
//!
//! Every `.rs` file under `src/` is read, its comments and literals blanked, and every path
//! it names (`use` trees expanded, and paths in code such as `crate::fair::fair_patch(..)`)
//! resolved to the module that defines it: `crate::…`, `super::…`, `self::…` and the
//! names of its own child modules. A name the crate root re-exports (`crate::Mesh`) counts
//! as a use of the module it comes from; the crate root itself (`lib.rs`, the façade) is
//! no node. Then, for every module with children (the crate root included), the uses
//! between its children — each child standing for all the files below it — must form no
//! circle. A child using its parent's own items (`super::Item` where the parent's
//! `mod.rs` defines it) is the parent's business and no edge at this level.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One token of a blanked source: an identifier, `::`, or another punctuation character.
#[derive(Debug, Clone, PartialEq)]
enum Token {
    Ident(String),
    Path,
    Punct(char),
}

/// `text` with comments, string literals and character literals removed, as tokens.
fn tokens(text: &str) -> Vec<Token> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let ident_char = |ch: char| ch.is_alphanumeric() || ch == '_';
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == Some('*') {
            let mut depth = 1;
            i += 2;
            while i < c.len() && depth > 0 {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                } else {
                    i += 1;
                }
            }
        } else if ch == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else if ch == 'r' && (next == Some('"') || next == Some('#')) && !out_ends_ident(&c, i) {
            // a raw string r"…" or r#"…"#
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(Token::Ident("r".into()));
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (1..=hashes).all(|k| c.get(j + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            i = j;
        } else if ch == '\'' {
            // a character literal ('x', '\n', '\u{..}') or a lifetime ('a)
            if next == Some('\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
                while i < c.len() && ident_char(c[i]) {
                    i += 1;
                }
            }
        } else if ident_char(ch) {
            let start = i;
            while i < c.len() && ident_char(c[i]) {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            let word = word.strip_prefix("r#").map(str::to_string).unwrap_or(word);
            if !word.chars().next().is_some_and(|f| f.is_ascii_digit()) {
                out.push(Token::Ident(word));
            }
        } else if ch == ':' && next == Some(':') {
            out.push(Token::Path);
            i += 2;
        } else {
            if !ch.is_whitespace() {
                out.push(Token::Punct(ch));
            }
            i += 1;
        }
    }
    out
}

/// Whether the character before `i` continues an identifier (so `r` at `i` is no raw-string prefix).
fn out_ends_ident(c: &[char], i: usize) -> bool {
    i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_')
}

/// The paths of a `use` tree (the tokens between `use` and `;`), expanded.
fn use_paths(toks: &[Token]) -> Vec<Vec<String>> {
    fn tree(toks: &[Token], at: &mut usize, prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
        let mut path = prefix;
        loop {
            match toks.get(*at) {
                Some(Token::Ident(w)) if w == "as" => {
                    *at += 2;
                    out.push(path);
                    return;
                }
                Some(Token::Ident(w)) => {
                    if w != "self" || path.is_empty() {
                        path.push(w.clone());
                    }
                    *at += 1;
                }
                Some(Token::Path) => *at += 1,
                Some(Token::Punct('*')) => {
                    *at += 1;
                    out.push(path);
                    return;
                }
                Some(Token::Punct('{')) => {
                    *at += 1;
                    loop {
                        match toks.get(*at) {
                            Some(Token::Punct('}')) | None => {
                                *at += 1;
                                return;
                            }
                            Some(Token::Punct(',')) => *at += 1,
                            _ => tree(toks, at, path.clone(), out),
                        }
                    }
                }
                _ => {
                    out.push(path);
                    return;
                }
            }
        }
    }
    let mut out = Vec::new();
    let mut at = 0;
    while at < toks.len() {
        tree(toks, &mut at, Vec::new(), &mut out);
        while matches!(toks.get(at), Some(Token::Punct(','))) {
            at += 1;
        }
    }
    out
}

/// A source file as the check sees it: its module path and the paths it names, each with
/// the module (path) it is named in (an inline `mod tests { … }` adds to the file's).
struct Source {
    module: Vec<String>,
    /// `(module the path is written in, path, whether it is a `pub use` re-export)`
    paths: Vec<(Vec<String>, Vec<String>, bool)>,
}

fn parse(module: Vec<String>, text: &str) -> Source {
    let toks = tokens(text);
    let mut paths = Vec::new();
    // inline modules open at a brace depth
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    let here = |inline: &[(String, usize)]| {
        let mut m = module.clone();
        m.extend(inline.iter().map(|(n, _)| n.clone()));
        m
    };
    while i < toks.len() {
        match &toks[i] {
            Token::Punct('{') => {
                depth += 1;
                i += 1;
            }
            Token::Punct('}') => {
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
                depth = depth.saturating_sub(1);
                i += 1;
            }
            Token::Ident(w) if w == "mod" => {
                if let (Some(Token::Ident(name)), Some(Token::Punct('{'))) = (toks.get(i + 1), toks.get(i + 2)) {
                    depth += 1;
                    inline.push((name.clone(), depth));
                    i += 3;
                } else {
                    i += 2;
                }
            }
            Token::Ident(w) if w == "use" => {
                let public = i > 0 && matches!(&toks[i - 1], Token::Ident(p) if p == "pub")
                    || i > 3 && toks[i - 1] == Token::Punct(')') && matches!(&toks[i - 4], Token::Ident(p) if p == "pub");
                let end = (i..toks.len()).find(|&k| toks[k] == Token::Punct(';')).unwrap_or(toks.len());
                let at = here(&inline);
                for p in use_paths(&toks[i + 1..end]) {
                    paths.push((at.clone(), p, public));
                }
                i = end + 1;
            }
            Token::Ident(first) if !(i > 0 && toks[i - 1] == Token::Path) => {
                let mut p = vec![first.clone()];
                let mut k = i + 1;
                while toks.get(k) == Some(&Token::Path) {
                    match toks.get(k + 1) {
                        Some(Token::Ident(w)) => {
                            p.push(w.clone());
                            k += 2;
                        }
                        _ => break,
                    }
                }
                if p.len() > 1 {
                    paths.push((here(&inline), p, false));
                }
                i = k.max(i + 1);
            }
            _ => i += 1,
        }
    }
    Source { module, paths }
}

/// The module path of a file under `src/` (`lib.rs` → `[]`, `a/mod.rs` and `a.rs` → `[a]`).
fn module_of(relative: &Path) -> Vec<String> {
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().expect("a file name");
    let stem = last.trim_end_matches(".rs").to_string();
    if stem != "mod" && !(parts.is_empty() && stem == "lib") {
        parts.push(stem);
    }
    parts
}

/// The modules of the crate, each with the modules it uses (absolute paths), from
/// `(path under src/, text)` of every file.
fn module_uses(files: &[(PathBuf, String)]) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let sources: Vec<Source> = files.iter().map(|(p, t)| parse(module_of(p), t)).collect();
    let modules: BTreeSet<Vec<String>> = sources.iter().map(|s| s.module.clone()).collect();
    // an absolute path of a path named in module `at`, if it names something of this crate
    let absolute = |at: &[String], p: &[String]| -> Option<Vec<String>> {
        let mut base: Vec<String> = at.to_vec();
        let mut rest = p;
        match p.first().map(String::as_str) {
            Some("crate") => {
                base.clear();
                rest = &p[1..];
            }
            Some("self") => rest = &p[1..],
            Some("super") => {
                while rest.first().map(String::as_str) == Some("super") {
                    base.pop()?;
                    rest = &rest[1..];
                }
            }
            Some(first) => {
                let mut child = at.to_vec();
                child.push(first.to_string());
                if !modules.contains(&child) {
                    return None;
                }
            }
            None => return None,
        }
        base.extend(rest.iter().cloned());
        Some(base)
    };
    // the longest prefix of an absolute path that is a module
    let owner = |abs: &[String]| -> Vec<String> {
        (0..=abs.len())
            .rev()
            .map(|k| abs[..k].to_vec())
            .find(|m| modules.contains(m))
            .unwrap_or_default()
    };
    // what the crate root re-exports: name → the absolute path it comes from
    let mut reexports: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for s in sources.iter().filter(|s| s.module.is_empty()) {
        for (at, p, public) in &s.paths {
            if *public && at.is_empty() {
                if let (Some(abs), Some(name)) = (absolute(at, p), p.last()) {
                    reexports.insert(name.clone(), abs);
                }
            }
        }
    }
    let mut uses: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for s in &sources {
        let entry = uses.entry(s.module.clone()).or_default();
        for (at, p, _) in &s.paths {
            let Some(abs) = absolute(at, p) else { continue };
            let mut target = owner(&abs);
            if target.is_empty() {
                match abs.first().and_then(|name| reexports.get(name)) {
                    Some(from) => target = owner(from),
                    None => continue,
                }
            }
            if target != s.module && !target.is_empty() {
                entry.insert(target);
            }
        }
    }
    uses
}

/// Every circle among the children of a module: `(parent, the children on the circle)`.
fn circles(uses: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<(Vec<String>, Vec<String>)> {
    let parents: BTreeSet<Vec<String>> = uses
        .keys()
        .filter(|m| !m.is_empty())
        .map(|m| m[..m.len() - 1].to_vec())
        .collect();
    let mut found = Vec::new();
    for parent in parents {
        let n = parent.len();
        // the child of `parent` that a module belongs to, if it is below `parent`
        let child = |m: &Vec<String>| (m.len() > n && m[..n] == parent[..]).then(|| m[n].clone());
        let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (from, targets) in uses {
            let Some(a) = child(from) else { continue };
            for t in targets {
                if let Some(b) = child(t) {
                    if a != b {
                        edges.entry(a.clone()).or_default().insert(b);
                    }
                }
            }
        }
        // depth-first search; a grey node met again closes a circle
        fn visit(
            node: &String,
            edges: &BTreeMap<String, BTreeSet<String>>,
            state: &mut BTreeMap<String, u8>,
            stack: &mut Vec<String>,
            out: &mut Vec<Vec<String>>,
        ) {
            state.insert(node.clone(), 1);
            stack.push(node.clone());
            for next in edges.get(node).into_iter().flatten() {
                match state.get(next).copied().unwrap_or(0) {
                    0 => visit(next, edges, state, stack, out),
                    1 => {
                        let k = stack.iter().position(|s| s == next).expect("on the stack");
                        let mut circle = stack[k..].to_vec();
                        circle.push(next.clone());
                        out.push(circle);
                    }
                    _ => {}
                }
            }
            stack.pop();
            state.insert(node.clone(), 2);
        }
        let mut state = BTreeMap::new();
        let mut out = Vec::new();
        for node in edges.keys() {
            if state.get(node).copied().unwrap_or(0) == 0 {
                visit(node, &edges, &mut state, &mut Vec::new(), &mut out);
            }
        }
        found.extend(out.into_iter().map(|c| (parent.clone(), c)));
    }
    found
}

fn read_sources(dir: &Path, root: &Path, out: &mut Vec<(PathBuf, String)>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            read_sources(&path, root, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).expect("a source file is readable");
            out.push((path.strip_prefix(root).expect("below src/").to_path_buf(), text));
        }
    }
}

fn describe(found: &[(Vec<String>, Vec<String>)]) -> String {
    found
        .iter()
        .map(|(parent, circle)| {
            let within = if parent.is_empty() { "the crate root".to_string() } else { format!("crate::{}", parent.join("::")) };
            format!("below {within}: {}", circle.join(" -> "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn no_module_uses_one_that_uses_it() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    read_sources(&src, &src, &mut files);
    assert!(files.len() > 10, "the sources were found");
    let uses = module_uses(&files);
    // the check sees the uses it must see
    let by_fill: BTreeSet<&Vec<String>> = uses
        .iter()
        .filter(|(m, _)| m.first().is_some_and(|f| f == "fill"))
        .flat_map(|(_, targets)| targets)
        .collect();
    for below in ["holes", "patch", "fair"] {
        assert!(by_fill.contains(&vec![below.to_string()]), "fill uses {below}: {by_fill:?}");
    }
    let found = circles(&uses);
    assert!(found.is_empty(), "module circles:\n{}", describe(&found));
}

#[test]
fn the_check_finds_circles() {
    let file = |p: &str, t: &str| (PathBuf::from(p), t.to_string());
    // a circle through a use tree, a path in code and a root re-export
    let files = vec![
        file("lib.rs", "pub mod a; pub mod b; pub mod c; pub use c::Thing;"),
        file("a.rs", "use crate::{b::{self, X}, std_like};\n// crate::c::ignored in a comment\n"),
        file("b.rs", "fn f() { let s = \"crate::a::not_code\"; crate::Thing::new(); }"),
        file("c.rs", "pub struct Thing; fn g() { super::a::h(); }"),
    ];
    let found = circles(&module_uses(&files));
    assert_eq!(found.len(), 1, "{}", describe(&found));
    assert_eq!(found[0].1, ["a", "b", "c", "a"]);
    // among the files of a directory module; a child using its parent's items is no circle
    let files = vec![
        file("lib.rs", "pub mod d;"),
        file("d/mod.rs", "mod x; mod y; pub use x::X; pub struct Shared;"),
        file("d/x.rs", "use super::Shared; use super::y::Y; pub struct X;"),
        file("d/y.rs", "use super::Shared; pub struct Y; fn f() { super::x::X; }"),
    ];
    let found = circles(&module_uses(&files));
    assert_eq!(found.len(), 1, "{}", describe(&found));
    assert_eq!(found[0].0, ["d"]);
    // no circle: the same without y's use of x
    let files = vec![
        file("lib.rs", "pub mod d;"),
        file("d/mod.rs", "mod x; mod y; pub use x::X; pub struct Shared;"),
        file("d/x.rs", "use super::Shared; use super::y::Y; pub struct X;"),
        file("d/y.rs", "use super::Shared; pub struct Y; #[cfg(test)] mod tests { use super::*; }"),
    ];
    assert!(circles(&module_uses(&files)).is_empty());
}
