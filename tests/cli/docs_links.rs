//! The documentation's relative links resolve: every `[text](path)` and `[text](path#anchor)`
//! of README.md, CHANGELOG.md, resources/rigs/README.md and docs/*.md names a file of the
//! source tree and, with an anchor into a Markdown file, one of its headings (GitHub's anchors:
//! lower case, spaces as `-`, punctuation other than `-` and `_` dropped).

use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// GitHub's anchor of a heading.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown file's headings (outside fenced blocks).
fn anchors(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for l in text.lines() {
        if l.starts_with("```") {
            fenced = !fenced;
        } else if !fenced && l.starts_with('#') {
            out.push(anchor(l.trim_start_matches('#')));
        }
    }
    out
}

/// The link targets of a Markdown text, outside code.
fn links(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for l in text.lines() {
        if l.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let mut rest = l;
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let Some(end) = after.find(')') else { break };
            out.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    out
}

#[test]
fn docs_links_resolve_to_files_and_headings() {
    let mut files =
        vec![PathBuf::from("README.md"), PathBuf::from("CHANGELOG.md"), PathBuf::from("resources/rigs/README.md")];
    for e in std::fs::read_dir(Path::new(ROOT).join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            files.push(p.strip_prefix(ROOT).unwrap().to_path_buf());
        }
    }
    let mut checked = 0;
    for f in &files {
        let text = std::fs::read_to_string(Path::new(ROOT).join(f)).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        for link in links(&text) {
            if link.contains("://") || link.starts_with("mailto:") {
                continue;
            }
            let (path, frag) = link.split_once('#').unwrap_or((&link, ""));
            let base = Path::new(ROOT).join(f).parent().unwrap().to_path_buf();
            let target = if path.is_empty() { Path::new(ROOT).join(f) } else { base.join(path) };
            assert!(target.exists(), "{}: the link `{link}` names no file", f.display());
            if !frag.is_empty() {
                let t = std::fs::read_to_string(&target).unwrap();
                assert!(
                    anchors(&t).contains(&frag.to_string()),
                    "{}: `{link}`: no such heading in {}",
                    f.display(),
                    target.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 10, "{checked} links");
}
