//! The shape of the source tree, checked: every crate's files use each other one way (the
//! graph of which file uses which has no circle, so each crate reads top-down in layers), and no
//! source file is longer than [`MAX_LINES`].
//!
//! A file *uses* another when it names an item of that file's module through a path that starts
//! with `crate::`, `super::` or `self::`, in a `use` or inline. Not counted: `mod` declarations
//! (the module tree), `pub use` re-exports (a facade: a path through one is followed to where the
//! item is defined), comments, and the file's own `#[cfg(test)] mod tests { … }`. A path into
//! a child module without `self::` (`child::f()`, `use child::X`) counts like one with it. Run with
//! `cargo test --test structure -- --nocapture` to print each crate's layers.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Longest source file allowed [lines].
const MAX_LINES: usize = 700;

/// The crates' source roots, each with its root file (the crate module).
const CRATES: [(&str, &str); 6] = [
    ("model/src", "lib.rs"),
    ("fmu/src", "lib.rs"),
    ("fmu/pack/src", "lib.rs"),
    ("ident/src", "lib.rs"),
    ("src", "main.rs"),
    ("python/src", "lib.rs"),
];

/// Folders whose Rust files count for the length limit besides the crates' sources.
const OTHER_SOURCES: [&str; 9] = [
    "tests",
    "examples",
    "model/tests",
    "model/benches",
    "fmu/benches",
    "ident/examples",
    "ident/benches",
    "fuzz",
    "fuzz-fmu",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n != "target") {
                rust_files(&p, out);
            }
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a source file below its crate's root folder (`a/b.rs` and `a/b/mod.rs`
/// are `["a", "b"]`, the root file is `[]`).
fn module_of(rel: &Path, root_file: &str) -> Vec<String> {
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap_or_default();
    if last != "mod.rs" && last != root_file {
        parts.push(last.trim_end_matches(".rs").to_owned());
    }
    parts
}

/// The code of a file without comments and without its inline test module.
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        if line.trim() == "#[cfg(test)]" && lines.peek().is_some_and(|l| l.trim_start().starts_with("mod tests {")) {
            break;
        }
        let line = line.find("//").map_or(line, |i| &line[..i]);
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// Whether the byte before `at` ends a word (so that `reuse` is not `use`, nor `a::crate::`
/// a path from the crate root).
fn starts_word(code: &str, at: usize) -> bool {
    at == 0 || !matches!(code.as_bytes()[at - 1], b'a'..=b'z' | b'A'..=b'Z' | b'0'..=b'9' | b'_' | b':')
}

/// Each `use` statement of `code`: the span from its line's start (a `pub` prefix included) to
/// its `;`, whether it is a re-export (`pub use`, `pub(crate) use`, …) and the text after `use`.
fn use_spans(code: &str) -> Vec<(std::ops::Range<usize>, bool, &str)> {
    let mut found = Vec::new();
    let mut i = 0;
    while let Some(at) = code[i..].find("use ") {
        let start = i + at;
        i = start + 4;
        let line_start = code[..start].rfind('\n').map_or(0, |n| n + 1);
        let prefix = code[line_start..start].trim();
        if !starts_word(code, start) || !(prefix.is_empty() || prefix.starts_with("pub")) {
            continue;
        }
        let Some(len) = code[i..].find(';') else { break };
        found.push((line_start..i + len + 1, prefix.starts_with("pub"), &code[i..i + len]));
        i += len;
    }
    found
}

/// Every `use` statement of `code`, braces expanded into one path each, with whether it is a
/// re-export.
fn use_statements(code: &str) -> Vec<(bool, Vec<String>)> {
    use_spans(code)
        .into_iter()
        .map(|(_, public, body)| {
            let body = body.split_whitespace().collect::<Vec<_>>().join(" ");
            let body = ["::", "{", "}", ","]
                .iter()
                .fold(body, |b, t| b.replace(&format!(" {t}"), t).replace(&format!("{t} "), t));
            (public, expand(&body))
        })
        .collect()
}

/// `code` with its `use` statements cut out (what is left names items inline).
fn without_uses(code: &str) -> String {
    let mut out = String::with_capacity(code.len());
    let mut from = 0;
    for (span, _, _) in use_spans(code) {
        out.push_str(&code[from..span.start]);
        from = span.end;
    }
    out.push_str(&code[from..]);
    out
}

/// `a::{b, c::{d, e}}` → `a::b`, `a::c::d`, `a::c::e` (an `as` rename dropped).
fn expand(tree: &str) -> Vec<String> {
    let Some(open) = tree.find('{') else {
        return vec![tree.split(" as ").next().unwrap_or(tree).to_owned()];
    };
    let (head, rest) = (&tree[..open], &tree[open + 1..]);
    let inner = rest.strip_suffix('}').unwrap_or(rest);
    let mut parts = Vec::new();
    let (mut depth, mut from) = (0, 0);
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[from..k]);
                from = k + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[from..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(|p| expand(p).into_iter().map(move |e| format!("{head}{e}")))
        .map(|p| p.trim_end_matches("::self").to_owned())
        .collect()
}

/// Every path in `code` that starts with `word` at the start of a word (`crate::a::b` for
/// `crate::`), as written.
fn paths_from<'a>(code: &'a str, word: &'a str) -> impl Iterator<Item = &'a str> + 'a {
    code.match_indices(word).filter(|&(at, _)| starts_word(code, at)).map(move |(at, _)| {
        let end =
            code[at..].find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')).map_or(code.len(), |e| at + e);
        code[at..end].trim_end_matches(':')
    })
}

/// Paths that start with `crate::`, `super::` or `self::` anywhere in `code` (inline uses).
fn inline_paths(code: &str) -> Vec<String> {
    ["crate::", "super::", "self::"].iter().flat_map(|w| paths_from(code, w)).map(str::to_owned).collect()
}

/// Paths into the file's child modules written without `self::` (`child::f()`), as `self::` paths.
fn child_paths(code: &str, children: &[&String]) -> Vec<String> {
    let words: Vec<String> = children.iter().map(|c| format!("{c}::")).collect();
    words.iter().flat_map(|w| paths_from(code, w)).map(|p| format!("self::{p}")).collect()
}

/// A `use` path that starts with a child module's name (`use child::X`) as a `self::` path.
fn relative_to_self(path: String, children: &[&String]) -> String {
    match path.split("::").next() {
        Some(first) if children.iter().any(|c| c.as_str() == first) => format!("self::{path}"),
        _ => path,
    }
}

/// One crate's files: module path → (file, code).
struct Crate {
    files: BTreeMap<Vec<String>, (PathBuf, String)>,
}

impl Crate {
    fn read(dir: &str, root_file: &str) -> Crate {
        let base = root().join(dir);
        let mut paths = Vec::new();
        rust_files(&base, &mut paths);
        let mut files = BTreeMap::new();
        for p in paths {
            let rel = p.strip_prefix(&base).unwrap_or(&p).to_path_buf();
            if rel.components().count() > 1 && rel.iter().next().is_some_and(|c| c == "bin") {
                continue;
            }
            let text = std::fs::read_to_string(&p).unwrap_or_default();
            files.insert(module_of(&rel, root_file), (rel, code(&text)));
        }
        Crate { files }
    }

    /// The absolute segments of `path` as written in the file of module `module`.
    fn absolute(module: &[String], path: &str) -> Option<Vec<String>> {
        let mut segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
        let mut base: Vec<String> = match *segs.first()? {
            "crate" => Vec::new(),
            "self" | "super" => module.to_vec(),
            _ => return None,
        };
        if segs[0] == "crate" || segs[0] == "self" {
            segs.remove(0);
        }
        while segs.first() == Some(&"super") {
            base.pop()?;
            segs.remove(0);
        }
        base.extend(segs.into_iter().map(str::to_owned));
        Some(base)
    }

    /// The module whose file defines what `path` (absolute) names, following re-exports.
    fn resolve(&self, path: &[String], depth: usize) -> Option<Vec<String>> {
        let n = (0..=path.len()).rev().find(|&n| self.files.contains_key(&path[..n]))?;
        let module = path[..n].to_vec();
        let Some(name) = path.get(n) else { return Some(module) };
        if depth < 8 {
            for (public, uses) in use_statements(&self.files[&module].1) {
                for u in uses.iter().filter(|_| public) {
                    let last = u.rsplit("::").next().unwrap_or("");
                    if last == name || last == "*" {
                        let Some(mut target) = Crate::absolute(&module, u) else { continue };
                        if last == "*" {
                            target.pop();
                            target.push(name.clone());
                        }
                        target.extend(path[n + 1..].iter().cloned());
                        if let Some(m) = self.resolve(&target, depth + 1) {
                            if last != "*" || m != module {
                                return Some(m);
                            }
                        }
                    }
                }
            }
        }
        Some(module)
    }

    /// Which file uses which: module → the other modules it uses.
    fn graph(&self) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
        let mut graph = BTreeMap::new();
        for (module, (_, code)) in &self.files {
            let children: Vec<&String> = self
                .files
                .keys()
                .filter(|k| k.len() == module.len() + 1 && k.starts_with(module))
                .map(|k| &k[module.len()])
                .collect();
            let mut uses = BTreeSet::new();
            let private = use_statements(code).into_iter().filter(|(p, _)| !*p).flat_map(|(_, u)| u);
            let body = without_uses(code);
            let inline = inline_paths(&body).into_iter().chain(child_paths(&body, &children));
            for path in private.map(|p| relative_to_self(p, &children)).chain(inline) {
                if let Some(target) = Crate::absolute(module, &path).and_then(|a| self.resolve(&a, 0)) {
                    if &target != module {
                        uses.insert(target);
                    }
                }
            }
            graph.insert(module.clone(), uses);
        }
        graph
    }
}

fn name(dir: &str, module: &[String]) -> String {
    if module.is_empty() { format!("{dir} (root)") } else { format!("{dir}::{}", module.join("::")) }
}

/// A circle of the graph, if it has one.
fn circle(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Option<Vec<Vec<String>>> {
    fn visit<'a>(
        g: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        m: &'a Vec<String>,
        state: &mut BTreeMap<&'a Vec<String>, u8>,
        stack: &mut Vec<&'a Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(m, 1);
        stack.push(m);
        for n in g.get(m).into_iter().flatten() {
            match state.get(n) {
                Some(1) => {
                    let from = stack.iter().position(|s| *s == n).unwrap_or(0);
                    return Some(stack[from..].iter().map(|s| (*s).clone()).chain([n.clone()]).collect());
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(g, n, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(m, 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in graph.keys() {
        if !state.contains_key(m) {
            if let Some(c) = visit(graph, m, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// Layer of each module: 0 uses nothing of its crate, n uses layers below n only.
fn layers(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> BTreeMap<usize, Vec<Vec<String>>> {
    let mut level: BTreeMap<&Vec<String>, usize> = BTreeMap::new();
    while level.len() < graph.len() {
        let before = level.len();
        for (m, uses) in graph {
            if !level.contains_key(m) && uses.iter().all(|u| level.contains_key(u) || !graph.contains_key(u)) {
                let l = uses.iter().filter_map(|u| level.get(u)).map(|l| l + 1).max().unwrap_or(0);
                level.insert(m, l);
            }
        }
        if level.len() == before {
            break;
        }
    }
    let mut out: BTreeMap<usize, Vec<Vec<String>>> = BTreeMap::new();
    for (m, l) in level {
        out.entry(l).or_default().push(m.clone());
    }
    out
}

#[test]
fn each_crates_files_use_each_other_one_way() {
    let mut circles = Vec::new();
    for (dir, root_file) in CRATES {
        let krate = Crate::read(dir, root_file);
        assert!(krate.files.len() > 1, "{dir}: no source files found");
        let graph = krate.graph();
        match circle(&graph) {
            Some(c) => circles.push(c.iter().map(|m| name(dir, m)).collect::<Vec<_>>().join(" → ")),
            None => {
                println!("{dir}: layers, lowest first");
                for (l, ms) in layers(&graph) {
                    let names: Vec<String> =
                        ms.iter().map(|m| if m.is_empty() { "(root)".into() } else { m.join("::") }).collect();
                    println!("  {l}: {}", names.join(", "));
                }
            }
        }
    }
    assert!(circles.is_empty(), "files that use each other in a circle:\n  {}", circles.join("\n  "));
}

/// Floors that must stay low: (crate folder, module, the only modules outside it that it may
/// use). The log reader is ident's ground floor; the motor's algebra is a leaf of the model; the
/// FMU's instance knows nothing of the C front ends above it.
const FLOORS: [(&str, &str, &[&str]); 3] = [
    ("ident/src", "log", &["", "error", "io", "inputs", "csv_out", "quantisation"]),
    ("model/src", "drive", &["", "error", "scalar"]),
    ("fmu/src", "instance", &["", "error", "guid", "mode", "status", "resources", "variables"]),
];

#[test]
fn the_low_floors_use_nothing_above_them() {
    let mut wrong = Vec::new();
    for (dir, floor, allowed) in FLOORS {
        let root_file = CRATES.iter().find(|(d, _)| *d == dir).map_or("lib.rs", |(_, r)| *r);
        let graph = Crate::read(dir, root_file).graph();
        let inside = |m: &[String]| m.first().is_some_and(|f| f == floor);
        assert!(graph.keys().any(|m| inside(m)), "{dir}: no module `{floor}`");
        // A floor's own tests (a `tests` module) may use what they check it against (dual numbers).
        let is_tests = |m: &[String]| m.last().is_some_and(|l| l == "tests");
        for (m, uses) in graph.iter().filter(|(m, _)| inside(m) && !is_tests(m)) {
            for u in uses.iter().filter(|u| !inside(u)) {
                if !allowed.contains(&u.first().map_or("", String::as_str)) {
                    wrong.push(format!("{} uses {}", name(dir, m), name(dir, u)));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "a low floor uses a module above it:\n  {}", wrong.join("\n  "));
}

#[test]
fn the_reader_finds_uses_and_circles() {
    let uses = use_statements("use crate::a::{b, c::{d, e as f}};\npub use super::g::H;\n");
    assert_eq!(
        uses[0],
        (false, vec!["crate::a::b".to_owned(), "crate::a::c::d".to_owned(), "crate::a::c::e".to_owned()])
    );
    assert_eq!(uses[1], (true, vec!["super::g::H".to_owned()]));
    assert_eq!(inline_paths("let x = crate::b::f(super::C);"), ["crate::b::f", "super::C"]);
    assert_eq!(without_uses("use a::b;\npub use c::{d, e};\nfn f() { reuse::x(); }"), "\n\nfn f() { reuse::x(); }");
    assert_eq!(child_paths("x = child::f(); y = notchild::g();", &[&"child".to_owned()]), ["self::child::f"]);
    let m = |s: &str| s.split('/').filter(|p| !p.is_empty()).map(str::to_owned).collect::<Vec<_>>();
    let g: BTreeMap<_, BTreeSet<_>> =
        [(m("a"), [m("b")].into()), (m("b"), [m("c")].into()), (m("c"), [m("a")].into())].into_iter().collect();
    assert_eq!(circle(&g).map(|c| c.len()), Some(4));
    let g: BTreeMap<_, BTreeSet<_>> = [(m("a"), [m("b")].into()), (m("b"), BTreeSet::new())].into_iter().collect();
    assert!(circle(&g).is_none());
    assert_eq!(layers(&g)[&1], [m("a")]);
}

#[test]
fn no_source_file_is_longer_than_the_limit() {
    let mut paths = Vec::new();
    for dir in CRATES.iter().map(|(d, _)| *d).chain(OTHER_SOURCES) {
        rust_files(&root().join(dir), &mut paths);
    }
    paths.sort();
    paths.dedup();
    assert!(paths.len() > 100, "only {} source files found", paths.len());
    let long: Vec<String> = paths
        .iter()
        .filter_map(|p| {
            let n = std::fs::read_to_string(p).ok()?.lines().count();
            (n > MAX_LINES).then(|| format!("{} ({n} lines)", p.strip_prefix(root()).unwrap_or(p).display()))
        })
        .collect();
    assert!(long.is_empty(), "source files over {MAX_LINES} lines:\n  {}", long.join("\n  "));
}
