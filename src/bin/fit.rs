//! `fit`: calibrate parachute coefficients with argmin (see `fit --help`).
fn main() -> std::process::ExitCode {
    cli::fit_command::main_with_args(std::env::args().collect())
}
