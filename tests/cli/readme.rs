//! The documentation stays true: the variable table of docs/fmu.md is the one the FMU's code
//! prints, and docs/command-line.md names every command the program has (docs_commands.rs runs
//! the documented commands themselves).

use std::process::Command;

/// A page of the user guide, docs/NAME.
fn guide(name: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs").join(name)).unwrap()
}

#[test]
fn the_variable_table_is_generated_from_the_code() {
    let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(["fmu", "--variables"]).output().unwrap();
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("| `theta1` |") && table.contains("| `fc1` |") && table.contains("| `counts0` |"));
    let text = guide("fmu.md");
    let begin = text.find("<!-- variables:begin -->\n").expect("begin marker") + "<!-- variables:begin -->\n".len();
    let end = text.find("<!-- variables:end -->").expect("end marker");
    assert_eq!(&text[begin..end], table, "docs/fmu.md's table differs: regenerate it with `furuta fmu --variables`");
}

#[test]
fn every_subcommand_the_command_line_page_names_has_help() {
    let text = guide("command-line.md");
    // The subcommands as the program lists them, so that a new one the page leaves out fails.
    let help = Command::new(env!("CARGO_BIN_EXE_furuta")).arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    let commands =
        help.split("Commands:").nth(1).and_then(|rest| rest.split("\n\n").next()).expect("a Commands: section");
    let subs: Vec<&str> =
        commands.lines().filter_map(|l| l.split_whitespace().next()).filter(|name| *name != "help").collect();
    assert!(subs.len() >= 10 && subs.contains(&"identify") && subs.contains(&"rig-params"), "{subs:?}");
    for sub in subs {
        assert!(
            text.contains(&format!("furuta {sub}")) || text.contains(&format!("-- {sub}")),
            "docs/command-line.md names {sub}"
        );
        let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args([sub, "--help"]).output().unwrap();
        assert!(out.status.success(), "{sub} --help");
        assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"), "{sub}");
    }
}
