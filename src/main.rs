//! The `robbie` command line: parses arguments, runs one command, maps errors to exit codes.

mod cli;

fn main() {
    std::process::exit(cli::run());
}
