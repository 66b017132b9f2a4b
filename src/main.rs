//! The `robbie` command line: parses arguments, runs one command, maps errors to exit codes.

mod cli;

fn main() {
    // Die quietly on a closed pipe (`robbie simulate ... | head`) instead of panicking.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::process::exit(cli::run());
}
