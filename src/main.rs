//! The `kedsweep` binary: parse the command line, run, exit with its code.

use clap::Parser;

fn main() {
    // A closed pipe (`kedsweep plan … | head`) ends the process quietly, as it does any
    // Unix tool, instead of a panic on the next write.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    let cli = kedsweep::cli::Cli::parse();
    std::process::exit(kedsweep::cli::run(cli));
}
