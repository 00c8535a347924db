//! The `kedsweep` binary: parse the command line, run, exit with its code.

use clap::Parser;

fn main() {
    let cli = kedsweep::cli::Cli::parse();
    std::process::exit(kedsweep::cli::run(cli));
}
