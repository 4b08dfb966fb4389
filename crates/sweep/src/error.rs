//! The one error type of the `sweep` and `fit` libraries. Its variant decides the exit code
//! (`cli::error_exit`): bad input and a folder in use are the user's to fix (exit 2, nothing
//! was run or written); a file that cannot be read or written, a table that does not hold
//! what it should, and a fault beneath us (a thread pool, a child process) are not (exit 3).
//!
//! The message of a variant says what was being done to which path; the underlying cause
//! (the operating system's or Parquet's) is its `source()`, and the command line prints the
//! chain ("cannot write results/x/runs.parquet: No space left on device").

use sim_core::error::InputError;
use std::path::{Path, PathBuf};

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a study, case, table, calibration file or command-line value.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The output folder is being written (or read) by another process; the message names
    /// the folder and the process.
    #[error("{0}")]
    Busy(String),
    /// A file or folder could not be opened, read, written, created, renamed or removed.
    #[error("cannot {action} {}", path.display())]
    Io {
        /// What was being done ("write", "create", "remove", ...).
        action: &'static str,
        /// To which path.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// A Parquet table (or a JSON record beside it) that cannot be read or written, or does
    /// not hold what this program wrote into it.
    #[error("{}: {message}", path.display())]
    Table {
        /// The file or dataset folder.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An operation on rows in memory failed: a column missing, or of another type than this
    /// program writes (a table read from disk that another tool changed).
    #[error("table: {0}")]
    Frame(#[from] polars::error::PolarsError),
    /// A sampling design refused its numbers (the study was checked before, so this is a
    /// fault of the program, not of the study).
    #[error("design: {0}")]
    Design(#[from] design::DesignError),
    /// A fault of the program or of what it runs on (a thread pool, `sbatch`), with what was
    /// being attempted.
    #[error("{0}")]
    Internal(String),
}

/// A `Result` of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O failure: `action` ("write", "remove", ...) on `path`.
    pub fn io(action: &'static str, path: &Path, source: std::io::Error) -> Error {
        Error::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    }

    /// A table at `path` that cannot be used, and why.
    pub fn table(path: &Path, message: impl std::fmt::Display) -> Error {
        Error::Table {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }

    /// A Polars failure to `action` ("read", "write") the table at `path`: an I/O failure
    /// beneath it (a full disk) stays an I/O error with its kind, anything else is a table
    /// that cannot be used.
    pub fn polars(action: &'static str, path: &Path, e: polars::error::PolarsError) -> Error {
        match e {
            polars::error::PolarsError::IO { error, .. } => Error::Io {
                action,
                path: path.to_path_buf(),
                source: std::io::Error::new(error.kind(), error.to_string()),
            },
            other => Error::Table {
                path: path.to_path_buf(),
                message: format!("cannot {action} this table: {other}"),
            },
        }
    }

    /// Bad input described by `message` alone (a command-line value, a folder given).
    pub fn input(message: impl Into<String>) -> Error {
        Error::Input(InputError::new(message))
    }

    /// Whether the user can fix it by changing what they asked for (exit code 2).
    pub fn is_users(&self) -> bool {
        matches!(self, Error::Input(_) | Error::Busy(_))
    }

    /// The input error inside, if this is one.
    pub fn as_input(&self) -> Option<&InputError> {
        match self {
            Error::Input(e) => Some(e),
            _ => None,
        }
    }

    /// The message and every cause under it, joined by ": " (what the command line prints).
    pub fn chain(&self) -> String {
        let mut text = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(c) = cause {
            let shown = c.to_string();
            // An io::Error wrapping a custom error repeats it as its own source: say it once.
            if !text.ends_with(&shown) {
                text += ": ";
                text += &shown;
            }
            cause = c.source();
        }
        text
    }
}

/// Adds the path an I/O result concerns (`std::fs::write(p, b).on(p, "write")?`).
pub trait IoContext<T> {
    /// The error, if any, as [`Error::Io`] for `action` on `path`.
    fn on(self, path: &Path, action: &'static str) -> Result<T>;
}

impl<T> IoContext<T> for std::io::Result<T> {
    fn on(self, path: &Path, action: &'static str) -> Result<T> {
        self.map_err(|e| Error::io(action, path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_io_error_names_the_action_the_path_and_the_cause() {
        let e = Error::io(
            "write",
            Path::new("out/runs.parquet"),
            std::io::Error::other("No space left on device"),
        );
        assert_eq!(
            e.chain(),
            "cannot write out/runs.parquet: No space left on device"
        );
        assert!(!e.is_users());
    }

    #[test]
    fn input_and_busy_are_the_users_to_fix_and_keep_their_message() {
        let e = Error::from(InputError::at_key(
            Path::new("s.toml"),
            "study.samples",
            "expected at least 1",
        ));
        assert!(e.is_users() && e.as_input().is_some());
        assert_eq!(e.chain(), "s.toml: study.samples: expected at least 1");
        let busy = Error::Busy("out: in use by pid 7".into());
        assert!(busy.is_users() && busy.as_input().is_none());
        assert!(!Error::Internal("thread pool".into()).is_users());
    }

    #[test]
    fn a_table_error_names_its_file() {
        let e = Error::table(Path::new("out/runs.parquet"), "no column status");
        assert_eq!(e.to_string(), "out/runs.parquet: no column status");
    }
}
