//! The documentation as tested documentation: every command of README.md, the user guide
//! (docs/*.md), resources/rigs/README.md and the examples' headers runs as written, with the
//! exit code and the output the text states. The conventions are docs/testing.md's:
//!
//! - a fenced ```sh block holds commands, one a line (a trailing `\` continues it), run in
//!   order by bash in one fresh folder per file (the clone's top-level entries and `target`
//!   linked into it, as in a clone after the two commands); `furuta` is the program of this
//!   build, `cargo run --release -- …` / `--example NAME` run the program and the examples this
//!   build made, `cargo bench` builds and runs on the build's `target`, and `pip` / `maturin`
//!   reuse the Python package's build in `target/python` ([`preamble`]);
//! - a trailing `# exit N` comment states a command's exit code (0 otherwise), a trailing
//!   `# run by .ci/run itself` marks the test suite's own commands (checked to be in .ci/run or
//!   tests/run.sh); no other command is left out: a study is documented at the size the tests
//!   run, and a `# not run by the tests` comment is refused;
//! - a fenced ```python block runs with the Python of FURUTA_PYTHON (FMPy, NumPy) in that folder;
//! - a fenced ```output block right after either holds lines that must appear in its output;
//! - in the examples' headers, lines indented by 4 that start with `cargo `, `python3 `,
//!   `furuta ` or `FURUTA_CLI=` are commands, run in a folder of their own;
//! - indented code blocks are refused in the Markdown files, so that no command escapes.
//!
//! Running the commands needs the Python environment, ready only after `tests/run.sh`
//! installed it: the test that runs them is ignored by a plain `cargo test`, and run.sh runs it
//! (`FURUTA_PYTHON=.venv/bin/python cargo test --release --workspace --test cli docs_ -- --include-ignored`).
//! Extraction, markers and links are checked on every `cargo test`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The source tree.
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// What a block holds.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Shell,
    Python,
}

/// One command (a line of a shell block) with its stated exit code; `None` when it is what CI
/// itself runs (`# run by .ci/run itself`, then `by_ci`).
#[derive(Debug)]
struct Cmd {
    line: usize,
    text: String,
    exit: Option<i32>,
    by_ci: bool,
}

/// The marker of a command that .ci/run itself runs (the test suite, this test among it).
const BY_CI: &str = "run by .ci/run itself";

/// A block of commands or a Python snippet, with the lines its output must hold.
#[derive(Debug)]
struct Block {
    kind: Kind,
    line: usize,
    commands: Vec<Cmd>,
    code: String,
    expect: Vec<String>,
}

/// The Markdown files whose commands run.
fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![PathBuf::from("README.md"), PathBuf::from("resources/rigs/README.md")];
    let mut guide: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .expect("docs/")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .map(|p| p.strip_prefix(ROOT).unwrap().to_path_buf())
        .collect();
    guide.sort();
    files.extend(guide);
    files
}

/// The examples whose headers hold commands.
fn example_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "py" || e == "rs"))
        .map(|p| p.strip_prefix(ROOT).unwrap().to_path_buf())
        .collect();
    files.sort();
    files
}

/// The commands of `lines` of `file` (continuations joined), each with its line number.
fn commands(file: &Path, lines: &[(usize, &str)]) -> Vec<Cmd> {
    let mut out: Vec<Cmd> = Vec::new();
    let mut pending: Option<Cmd> = None;
    for &(n, raw) in lines {
        let l = raw.trim_end();
        let cmd = pending.get_or_insert_with(|| Cmd { line: n, text: String::new(), exit: Some(0), by_ci: false });
        if cmd.text.is_empty() && (l.trim().is_empty() || l.trim_start().starts_with('#')) {
            pending = None;
            continue;
        }
        if let Some(body) = l.strip_suffix('\\') {
            cmd.text.push_str(body.trim());
            cmd.text.push(' ');
            continue;
        }
        cmd.text.push_str(l.trim_start());
        let mut done = pending.take().unwrap();
        if let Some(comment) = comment_of(&done.text) {
            assert!(
                !comment.contains("not run by the tests"),
                "{}:{}: `{}`: every documented command runs in the tests; give a study at a size they run",
                file.display(),
                done.line,
                done.text
            );
            if comment.contains(BY_CI) {
                (done.exit, done.by_ci) = (None, true);
            } else if let Some(code) = stated_exit(comment) {
                done.exit = Some(code);
            }
        }
        out.push(done);
    }
    assert!(pending.is_none(), "a command ends in `\\` at the end of its block: {pending:?}");
    out
}

/// The trailing comment of a shell line: from the first ` #` outside quotes.
fn comment_of(line: &str) -> Option<&str> {
    let (mut single, mut double) = (false, false);
    let bytes = line.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'\'' if !double => single = !single,
            b'"' if !single => double = !double,
            b'#' if !single && !double && (i == 0 || bytes[i - 1] == b' ') => return Some(&line[i + 1..]),
            _ => {}
        }
    }
    None
}

/// `exit N` in a comment.
fn stated_exit(comment: &str) -> Option<i32> {
    let rest = comment.trim_start().strip_prefix("exit ")?;
    rest.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()
}

/// The blocks of a Markdown text. Refuses indented code blocks and unclosed fences.
fn markdown_blocks(file: &Path, text: &str) -> Vec<Block> {
    let lines: Vec<&str> = text.lines().collect();
    let mut blocks: Vec<Block> = Vec::new();
    let mut i = 0;
    let mut last_blank = true;
    while i < lines.len() {
        let l = lines[i];
        if let Some(lang) = l.strip_prefix("```") {
            let start = i + 1;
            let end = (start..lines.len())
                .find(|&j| lines[j].trim_end() == "```")
                .unwrap_or_else(|| panic!("{}:{}: unclosed ``` block", file.display(), i + 1));
            let body: Vec<(usize, &str)> = (start..end).map(|j| (j + 1, lines[j])).collect();
            let code = body.iter().map(|(_, l)| *l).collect::<Vec<_>>().join("\n");
            match lang.trim() {
                "sh" => blocks.push(Block {
                    kind: Kind::Shell,
                    line: i + 1,
                    commands: commands(file, &body),
                    code,
                    expect: vec![],
                }),
                "python" => {
                    blocks.push(Block { kind: Kind::Python, line: i + 1, commands: vec![], code, expect: vec![] })
                }
                "output" => {
                    let prev = blocks
                        .last_mut()
                        .filter(|b| b.expect.is_empty())
                        .unwrap_or_else(|| panic!("{}:{}: an output block follows no command", file.display(), i + 1));
                    prev.expect = body.iter().map(|(_, l)| l.trim().to_string()).filter(|l| !l.is_empty()).collect();
                }
                "" => panic!(
                    "{}:{}: a ``` block needs a language (sh, python, output, text, toml…)",
                    file.display(),
                    i + 1
                ),
                _ => {}
            }
            i = end + 1;
            last_blank = false;
            continue;
        }
        assert!(
            !(last_blank && l.starts_with("    ") && !l.trim().is_empty()),
            "{}:{}: an indented code block; fence it (```sh for commands, ```text otherwise)",
            file.display(),
            i + 1
        );
        last_blank = l.trim().is_empty();
        i += 1;
    }
    blocks
}

/// The commands of an example's header: its docstring (Python) or `//!` lines (Rust), the lines
/// indented by 4 that start like a command.
fn example_block(file: &Path, text: &str) -> Option<Block> {
    let header: Vec<(usize, String)> = if file.extension().is_some_and(|e| e == "rs") {
        text.lines()
            .enumerate()
            .take_while(|(_, l)| l.starts_with("//!"))
            .map(|(n, l)| (n + 1, l.trim_start_matches("//!").strip_prefix(' ').unwrap_or("").to_string()))
            .collect()
    } else {
        let start = text.find("\"\"\"")?;
        let end = start + 3 + text[start + 3..].find("\"\"\"")?;
        let first = text[..start].lines().count().max(1);
        text[start + 3..end].lines().enumerate().map(|(n, l)| (first + n, l.to_string())).collect()
    };
    let starts = ["cargo ", "python3 ", "furuta ", "FURUTA_CLI="];
    let lines: Vec<(usize, &str)> = header
        .iter()
        .filter(|(_, l)| l.starts_with("    ") && starts.iter().any(|s| l.trim_start().starts_with(s)))
        .map(|(n, l)| (*n, l.as_str()))
        .collect();
    assert!(
        !header.iter().any(|(_, l)| l.starts_with("    ") && l.trim_end().ends_with('\\')),
        "{}: a header command continues over lines; keep each on one",
        file.display()
    );
    (!lines.is_empty()).then(|| Block {
        kind: Kind::Shell,
        line: lines[0].0,
        commands: commands(file, &lines),
        code: String::new(),
        expect: vec![],
    })
}

/// Every file's blocks.
fn all_blocks() -> Vec<(PathBuf, Vec<Block>)> {
    let mut out = Vec::new();
    for f in markdown_files() {
        let text = std::fs::read_to_string(Path::new(ROOT).join(&f)).unwrap();
        out.push((f.clone(), markdown_blocks(&f, &text)));
    }
    for f in example_files() {
        let text = std::fs::read_to_string(Path::new(ROOT).join(&f)).unwrap();
        out.push((f.clone(), example_block(&f, &text).into_iter().collect()));
    }
    out
}

/// The commands and Python snippets of a file's blocks: (run by the tests, run by .ci/run itself).
fn count(blocks: &[Block]) -> (usize, usize) {
    let run = blocks
        .iter()
        .map(|b| if b.kind == Kind::Python { 1 } else { b.commands.iter().filter(|c| c.exit.is_some()).count() });
    (run.sum(), blocks.iter().flat_map(|b| &b.commands).filter(|c| c.by_ci).count())
}

/// The line of .ci/run or tests/run.sh that runs `command` (a documented command marked
/// [`BY_CI`]): it holds the command less its comment and its leading `NAME=value` assignments,
/// and assigns the same names (to the values of CI's folders).
fn ci_line_of(command: &str) -> Option<String> {
    let bare = command[..command.len() - comment_of(command).map_or(0, |c| c.len() + 1)].trim();
    let mut words = bare.split_whitespace().peekable();
    let mut names = Vec::new();
    while let Some(name) = words.peek().and_then(|w| w.split_once('=')).map(|(n, _)| n.to_string()) {
        if !name.chars().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_') {
            break;
        }
        names.push(name);
        words.next();
    }
    let rest = words.collect::<Vec<_>>().join(" ");
    ["./.ci/run", "tests/run.sh"].iter().find_map(|f| {
        let text = std::fs::read_to_string(Path::new(ROOT).join(f)).unwrap();
        text.lines()
            .map(|l| l.trim())
            .filter(|l| !l.starts_with('#'))
            .find(|l| {
                let words = l.split_whitespace().collect::<Vec<_>>().join(" ");
                words.contains(&rest)
                    && names.iter().all(|n| l.starts_with(&format!("{n}=")) || l.contains(&format!(" {n}=")))
            })
            .map(|l| format!("{f}: {l}"))
    })
}

/// Bash's preamble: `cargo run` as the program and examples of this build; `cargo bench` and
/// `cargo install` as cargo runs them, on the build's `target` (the install into the folder's
/// own CARGO_INSTALL_ROOT, not the machine's `~/.cargo`); `pip` and `maturin` with the Python package's build in
/// `target/python` (where tests/run.sh built it), `pip` being that of a virtual environment of
/// the folder's own, made on first use (the other files' snippets import the package from
/// FURUTA_PYTHON's environment meanwhile); errors on any other cargo command.
fn preamble(examples: &Path, dir: &Path) -> String {
    let python_target = Path::new(ROOT).join("target/python");
    format!(
        r#"cargo() {{
  if [ "$1 $2 $3" = "run --release --" ]; then shift 3; furuta "$@"; return; fi
  if [ "$1 $2" = "run --release" ]; then
    shift 2; [ "$1" = -q ] && shift; [ "$1" = -p ] && shift 2
    if [ "$1" = --example ]; then local name=$2; shift 2; [ "$1" = -- ] && shift; '{examples}'/"$name" "$@"; return; fi
  fi
  if [ "$1" = bench ] || [ "$1" = install ]; then command cargo "$@"; return; fi
  echo "docs test: cargo $* is not a command the documentation may give" >&2; return 97
}}
pip() {{
  [ -x '{dir}/.venv-pip/bin/pip' ] || python3 -m venv '{dir}/.venv-pip' || return
  CARGO_TARGET_DIR='{python_target}' '{dir}/.venv-pip/bin/pip' "$@"
}}
maturin() {{ CARGO_TARGET_DIR='{python_target}' command maturin "$@"; }}
"#,
        examples = examples.display(),
        dir = dir.display(),
        python_target = python_target.display(),
    )
}

/// The top-level entries of a clone (what git tracks) and `target`, the build: what the folder
/// each file's commands run in links to, as a clone after the two commands of README.md.
fn clone_entries() -> Vec<String> {
    let out = Command::new("git").args(["ls-files", "-z"]).current_dir(ROOT).output().expect("git ls-files");
    assert!(out.status.success(), "git ls-files in {ROOT}: {}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .split('\0')
        .filter_map(|f| f.split('/').next())
        .filter(|n| !n.is_empty() && !n.starts_with('.'))
        .map(str::to_string)
        .collect();
    names.push("target".into());
    names.sort();
    names.dedup();
    names
}

/// Runs one file's blocks in a fresh folder; returns the failures.
fn run_file(file: &Path, blocks: &[Block], python: &Path) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    for name in clone_entries() {
        std::os::unix::fs::symlink(Path::new(ROOT).join(&name), dir.path().join(&name)).unwrap();
    }
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_furuta"));
    let bindir = bin.parent().unwrap();
    let path = format!(
        "{}:{}:{}",
        bindir.display(),
        python.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut failures = Vec::new();
    for (k, b) in blocks.iter().enumerate() {
        let rc_file = dir.path().join(format!(".rc{k}"));
        let out = match b.kind {
            Kind::Python => {
                let script = dir.path().join(format!(".block{k}.py"));
                std::fs::write(&script, &b.code).unwrap();
                Command::new(python).arg(&script).current_dir(dir.path()).env("PATH", &path).output().unwrap()
            }
            Kind::Shell => {
                let mut script = preamble(&bindir.join("examples"), dir.path());
                script.push_str("exec 2>&1\n");
                for (i, c) in b.commands.iter().enumerate().filter(|(_, c)| c.exit.is_some()) {
                    script.push_str(&format!("{}\necho \"{i} $?\" >> '{}'\n", c.text, rc_file.display()));
                }
                Command::new("bash")
                    .arg("-c")
                    .arg(&script)
                    .current_dir(dir.path())
                    .env("PATH", &path)
                    .env("FURUTA_CLI", &bin)
                    .env("CARGO_INSTALL_ROOT", dir.path().join(".cargo-install"))
                    .output()
                    .unwrap()
            }
        };
        let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        let at = |line: usize| format!("{}:{line}", file.display());
        match b.kind {
            Kind::Python if !out.status.success() => failures.push(format!("{}: python failed:\n{text}", at(b.line))),
            Kind::Shell => {
                let rcs = std::fs::read_to_string(&rc_file).unwrap_or_default();
                for (i, c) in b.commands.iter().enumerate() {
                    let Some(want) = c.exit else { continue };
                    let got = rcs.lines().find_map(|l| l.strip_prefix(&format!("{i} ")).map(str::to_string));
                    if got.as_deref() != Some(&want.to_string()) {
                        failures.push(format!(
                            "{}: `{}` exited {got:?}, the text says {want}:\n{text}",
                            at(c.line),
                            c.text
                        ));
                    }
                }
            }
            _ => {}
        }
        for e in &b.expect {
            if !text.contains(e.as_str()) {
                failures.push(format!("{}: the output lacks `{e}`:\n{text}", at(b.line)));
            }
        }
    }
    failures
}

#[test]
fn docs_commands_are_extracted_with_their_markers() {
    let all = all_blocks();
    let mut total = 0;
    for (file, blocks) in &all {
        let (run, ci) = count(blocks);
        eprintln!("{}: {run} commands and snippets run, {ci} run by .ci/run itself", file.display());
        total += run;
        for c in blocks.iter().flat_map(|b| &b.commands) {
            assert!(
                !c.text.contains("[--") && !c.text.contains('…'),
                "{}:{}: a synopsis in a sh block: {}",
                file.display(),
                c.line,
                c.text
            );
        }
    }
    let count_of = |name: &str| all.iter().find(|(f, _)| f == Path::new(name)).map(|(_, b)| count(b).0).unwrap();
    assert!(count_of("README.md") >= 5 && count_of("resources/rigs/README.md") >= 2, "README's commands");
    assert!(total >= 40, "{total} documented commands");
}

#[test]
fn docs_commands_marked_as_run_by_ci_are_what_ci_runs() {
    let marked: Vec<(PathBuf, usize, String)> = all_blocks()
        .into_iter()
        .flat_map(|(f, blocks)| {
            blocks.into_iter().flat_map(|b| b.commands).filter(|c| c.by_ci).map(move |c| (f.clone(), c.line, c.text))
        })
        .collect();
    assert!(marked.len() >= 2, "README's `bash tests/run.sh` and docs/testing.md's runner: {marked:?}");
    for (file, line, text) in &marked {
        let found = ci_line_of(text);
        assert!(
            found.is_some(),
            "{}:{line}: `{text}` is marked `# {BY_CI}`, yet neither .ci/run nor tests/run.sh runs it",
            file.display()
        );
        eprintln!("{}:{line}: {}", file.display(), found.unwrap());
    }
    assert!(ci_line_of("bash tests/other.sh  # run by .ci/run itself").is_none());
    assert!(ci_line_of("OTHER=1 bash tests/run.sh  # run by .ci/run itself").is_none());
}

#[test]
#[ignore = "needs the Python environment: FURUTA_PYTHON=.venv/bin/python cargo test --release --workspace --test cli docs_ -- --include-ignored (tests/run.sh runs it)"]
fn docs_commands_run_as_written() {
    let python =
        PathBuf::from(std::env::var_os("FURUTA_PYTHON").expect("FURUTA_PYTHON: the Python with FMPy and NumPy"));
    let all = all_blocks();
    let failures: Vec<String> = std::thread::scope(|s| {
        let jobs: Vec<_> = all
            .iter()
            .map(|(file, blocks)| {
                s.spawn(|| {
                    let start = std::time::Instant::now();
                    let failures = run_file(file, blocks, &python);
                    eprintln!("{}: {:.0} s", file.display(), start.elapsed().as_secs_f64());
                    failures
                })
            })
            .collect();
        jobs.into_iter().flat_map(|j| j.join().unwrap()).collect()
    });
    let total: usize = all.iter().map(|(_, b)| count(b).0).sum();
    let ci: usize = all.iter().map(|(_, b)| count(b).1).sum();
    assert!(failures.is_empty(), "{} of the documented commands failed:\n\n{}", failures.len(), failures.join("\n\n"));
    eprintln!("all {total} documented commands and snippets ran as written; {ci} more are what .ci/run runs");
}

#[test]
fn docs_markers_are_read_as_docs_testing_md_says() {
    let text = "Text\n\n```sh\nfuruta a \\\n  --b 'x # y'   # exit 3: refused\nfuruta c  # exit 2\n# a comment\nfuruta d\n```\n\n```output\n  line one\n```\n\n```text\nfuruta [--synopsis]\n```\n";
    let blocks = markdown_blocks(Path::new("t.md"), text);
    assert_eq!(blocks.len(), 1);
    let c = &blocks[0].commands;
    assert_eq!(c.len(), 3, "{c:?}");
    assert_eq!((c[0].text.as_str(), c[0].exit), ("furuta a --b 'x # y'   # exit 3: refused", Some(3)));
    assert_eq!((c[1].exit, c[2].exit), (Some(2), Some(0)));
    assert_eq!(blocks[0].expect, ["line one"]);
    assert_eq!(count(&blocks), (3, 0));
    let ci = markdown_blocks(Path::new("t.md"), "```sh\nbash tests/run.sh   # run by .ci/run itself\n```\n");
    assert_eq!((ci[0].commands[0].exit, ci[0].commands[0].by_ci, count(&ci)), (None, true, (0, 1)));
    let skipped = std::panic::catch_unwind(|| {
        markdown_blocks(Path::new("t.md"), "```sh\nfuruta study  # not run by the tests: an hour\n```\n")
    });
    assert!(skipped.is_err(), "a command left out of the tests is refused");
    let indented = std::panic::catch_unwind(|| markdown_blocks(Path::new("t.md"), "Text\n\n    furuta x\n"));
    assert!(indented.is_err(), "an indented code block is refused");
}
