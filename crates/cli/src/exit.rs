//! Exit codes and the last words of both commands: a usage error, an error with its causes,
//! and the check that what was printed reached its reader.

use std::process::ExitCode;
use sweep::error::Error;

/// The exit code, after checking that what was printed got out: a write error other than a
/// closed pipe (e.g. a full disk behind `> file`) turns success into exit code 3.
pub fn finish_output(code: ExitCode) -> ExitCode {
    match sweep::console::write_failure() {
        Some(failure) if code == ExitCode::SUCCESS || code == ExitCode::from(1) => {
            sweep::errln!("error: {failure}");
            ExitCode::from(3)
        }
        _ => code,
    }
}

/// Prints a command-line parse error (or --help) and gives its exit code: 2, or 0 for help.
pub fn usage_error(e: clap::Error) -> ExitCode {
    let code = if e.use_stderr() { 2 } else { 0 };
    // clap's own printing returns its write error (a closed pipe after `--help | head`).
    let _ = e.print();
    ExitCode::from(code)
}

/// Prints an error with its causes and gives its exit code: 2 for what the user must fix
/// (bad input, a folder in use), 3 for anything else.
pub fn error_exit(e: Error) -> ExitCode {
    sweep::errln!("error: {}", e.chain());
    ExitCode::from(if e.is_users() { 2 } else { 3 })
}
