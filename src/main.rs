//! The `wvbi` command line. Thin: parse, validate, call the library, print.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
