//! The `graspx` binary: a thin shell over the library's command line.

fn main() {
    let cli = graspx::cli::Cli::parse_with_versions();
    if let Err(failure) = graspx::cli::run(cli) {
        eprintln!("{:#}", failure.error);
        std::process::exit(failure.code);
    }
}
