//! The `graspx` binary: a thin shell over the library's command line.

use clap::Parser;

fn main() {
    let cli = graspx::cli::Cli::parse();
    if let Err(failure) = graspx::cli::run(cli) {
        eprintln!("{:#}", failure.error);
        std::process::exit(failure.code);
    }
}
