//! `sweep`: run, list, validate and merge chutesweep studies (see `sweep --help`).
fn main() -> std::process::ExitCode {
    cli::sweep_command::main_with_args(std::env::args().collect())
}
