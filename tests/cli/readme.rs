//! The README stays true: its variable table is the one the FMU's code prints,
//! and the commands it gives exist.

use std::process::Command;

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap()
}

#[test]
fn the_variable_table_is_generated_from_the_code() {
    let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args(["fmu", "--variables"]).output().unwrap();
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("| `theta1` |") && table.contains("| `fc1` |") && table.contains("| `counts0` |"));
    let text = readme();
    let begin = text.find("<!-- variables:begin -->\n").expect("begin marker") + "<!-- variables:begin -->\n".len();
    let end = text.find("<!-- variables:end -->").expect("end marker");
    assert_eq!(&text[begin..end], table, "README table differs: regenerate it with `furuta fmu --variables`");
}

#[test]
fn every_subcommand_the_readme_names_has_help() {
    let text = readme();
    // The subcommands as the program lists them, so that a new one the README leaves out fails.
    let help = Command::new(env!("CARGO_BIN_EXE_furuta")).arg("--help").output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    let commands =
        help.split("Commands:").nth(1).and_then(|rest| rest.split("\n\n").next()).expect("a Commands: section");
    let subs: Vec<&str> =
        commands.lines().filter_map(|l| l.split_whitespace().next()).filter(|name| *name != "help").collect();
    assert!(subs.len() >= 10 && subs.contains(&"identify") && subs.contains(&"rig-params"), "{subs:?}");
    for sub in subs {
        assert!(text.contains(&format!("furuta {sub}")) || text.contains(&format!("-- {sub}")), "README names {sub}");
        let out = Command::new(env!("CARGO_BIN_EXE_furuta")).args([sub, "--help"]).output().unwrap();
        assert!(out.status.success(), "{sub} --help");
        assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"), "{sub}");
    }
}
