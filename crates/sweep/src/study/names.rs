//! Names and folders: where a file's relative paths resolve, and which names may name an
//! output folder.

use sim_core::InputError;
use std::path::{Path, PathBuf};

/// The folder of `file`, against which its relative paths resolve ("." for a bare name).
pub fn folder_of(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Longest name of a study or calibration: it names its output folder, and file systems
/// cap a name at 255 bytes (a 300-character name failed only when the folder was created,
/// exit 3); the rest is room for the names the tools derive from it (job names, `-merge`).
pub const MAX_NAME_CHARS: usize = 128;

/// Checks that `name` (at `key` of `file`) can name an output folder under `results/`:
/// letters, digits, '-', '_' or '.', not starting with '.', at most [`MAX_NAME_CHARS`].
pub fn check_folder_name(file: &Path, key: &str, name: &str) -> Result<(), InputError> {
    if name.chars().count() > MAX_NAME_CHARS {
        return Err(InputError::at_key(
            file,
            key,
            format!(
                "a name of {} characters; expected at most {MAX_NAME_CHARS} (it names the output folder, and file systems cap a name at 255 bytes)",
                name.chars().count()
            ),
        ));
    }
    let valid = !name.trim().is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    if valid {
        Ok(())
    } else {
        Err(InputError::at_key(
            file,
            key,
            format!("expected a folder name of letters, digits, '-', '_' or '.', got {name:?}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folder_names_are_plain() {
        let f = Path::new("s.toml");
        for good in ["coning", "report-dgb", "a_b.2"] {
            assert!(check_folder_name(f, "study.name", good).is_ok(), "{good}");
        }
        for bad in ["", " ", ".hidden", "a/b", "../up", "sp ace"] {
            let e = check_folder_name(f, "study.name", bad)
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("s.toml: study.name: expected a folder name"),
                "{e}"
            );
        }
        let long = "a".repeat(MAX_NAME_CHARS + 1);
        let e = check_folder_name(f, "study.name", &long)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a name of 129 characters; expected at most 128"),
            "{e}"
        );
        assert!(check_folder_name(f, "study.name", &long[1..]).is_ok());
        assert_eq!(folder_of(Path::new("x.toml")), PathBuf::from("."));
        assert_eq!(folder_of(Path::new("a/x.toml")), PathBuf::from("a"));
    }
}
