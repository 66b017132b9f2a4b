//! The examples at the end of every `--help` and in the man page, read from
//! docs/cli-examples.txt (one `[name]` section per subcommand, `[robbie]` for the top level).

use clap::Command;

const EXAMPLES: &str = include_str!("../../docs/cli-examples.txt");

/// The text of section `name`, if the file has one.
fn section(name: &str) -> Option<String> {
    let head = format!("[{name}]");
    let mut lines = EXAMPLES.lines().skip_while(|l| l.trim() != head);
    lines.next()?;
    let text: Vec<&str> = lines.take_while(|l| !(l.starts_with('[') && l.ends_with(']'))).collect();
    Some(text.join("\n").trim_end().to_string())
}

/// `cmd` with each (sub)command's examples as its after-help.
pub fn with_examples(cmd: Command) -> Command {
    let cmd = match section("robbie") {
        Some(t) => cmd.after_help(t),
        None => cmd,
    };
    cmd.mut_subcommands(|sub| match section(sub.get_name()) {
        Some(t) => sub.after_help(t),
        None => sub,
    })
}

/// The command line with its examples.
pub fn command() -> Command {
    with_examples(<super::Cli as clap::CommandFactory>::command())
}
