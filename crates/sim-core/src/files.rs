//! Reading the project's text inputs: TOML and CSV files, with errors that name the file,
//! line and column.
//!
//! One reader for every CSV the project takes (aerodynamic tables, wind tables, the rows of a
//! `list` study): `#` starts a comment, cells are trimmed, the first non-comment line is the
//! header, and each record keeps its line number so a bad cell is reported where it is. A
//! header that names a column twice is refused (which one would count?), and so is a column
//! the table does not read ([`CsvFile::require`], [`unknown_column`]): a misspelt `C_m` must
//! not run as if the moment table were absent.

use crate::error::{InputError, Problem};
use std::path::{Path, PathBuf};

/// Reads a text file like `std::fs::read_to_string`, but a file that is not UTF-8 is
/// reported at its first bad byte's line and column (as TOML syntax errors are), not as a
/// bare "stream did not contain valid UTF-8".
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let column = String::from_utf8_lossy(&good[start..]).chars().count() + 1;
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("invalid UTF-8 at line {line}, column {column}; expected UTF-8 text"),
        )
    })
}

/// [`read_text`] for an input file: a file that cannot be read is an [`InputError`] of that
/// file ("cannot read: No such file or directory").
pub fn read_input(path: &Path) -> Result<String, InputError> {
    read_text(path).map_err(|e| InputError::whole(path, format!("cannot read: {e}")))
}

/// One data line of a CSV file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvRecord {
    /// Its line in the file (1-based; the header is line 1 unless comments precede it).
    pub line: u64,
    /// Its cells, trimmed.
    pub cells: Vec<String>,
}

/// A CSV file read whole: header and records.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Column names, trimmed.
    pub headers: Vec<String>,
    /// The header's line in the file (1-based).
    pub header_line: u64,
    /// Data lines in file order.
    pub records: Vec<CsvRecord>,
}

impl CsvFile {
    /// Reads `path`; an error names the file (and the line, for a malformed record).
    pub fn read(path: &Path) -> Result<CsvFile, InputError> {
        CsvFile::parse(path, &read_input(path)?)
    }

    /// Parses `text`, the content of the file at `path` (named in errors).
    pub fn parse(path: &Path, text: &str) -> Result<CsvFile, InputError> {
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        // The csv crate's own line count skips comment lines; count from the byte offset
        // instead, so a message names the line an editor shows.
        let newlines: Vec<usize> = text
            .bytes()
            .enumerate()
            .filter(|(_, b)| *b == b'\n')
            .map(|(i, _)| i)
            .collect();
        // A record's position is where the reader started on it, before any comment lines
        // it skipped: step over those.
        let lines: Vec<&str> = text.split('\n').collect();
        let line_of = |byte: u64| {
            let mut line = newlines.partition_point(|&i| (i as u64) < byte);
            while lines
                .get(line)
                .is_some_and(|l| l.trim_start().starts_with('#') || l.trim().is_empty())
            {
                line += 1;
            }
            line as u64 + 1
        };
        let header = reader
            .headers()
            .map_err(|e| csv_error(path, &e, line_of))?
            .clone();
        let header_line = line_of(header.position().map_or(0, |p| p.byte()));
        let headers: Vec<String> = header.iter().map(str::to_string).collect();
        for (j, name) in headers.iter().enumerate() {
            if let Some(first) = headers[..j].iter().position(|h| h == name) {
                return Err(InputError::in_file(
                    path,
                    Problem::at_line(
                        header_line,
                        None,
                        format!(
                            "column {name:?} appears twice in the header (columns {} and {}); name each column once",
                            first + 1,
                            j + 1
                        ),
                    ),
                ));
            }
        }
        let mut records = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let record = record.map_err(|e| csv_error(path, &e, line_of))?;
            let line = record
                .position()
                .map_or(i as u64 + 2, |p| line_of(p.byte()));
            records.push(CsvRecord {
                line,
                cells: record.iter().map(str::to_string).collect(),
            });
        }
        Ok(CsvFile {
            path: path.to_path_buf(),
            headers,
            header_line,
            records,
        })
    }

    /// The index of column `name`, if the header has it.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h == name)
    }

    /// The indices of the `required` columns, or an error listing what the header should
    /// hold (`optional` columns are named in it too) and what it holds. A column that is
    /// neither required nor optional is refused, naming the nearest valid name.
    pub fn require(&self, required: &[&str], optional: &[&str]) -> Result<Vec<usize>, InputError> {
        let mut expected = required.join(", ");
        if !optional.is_empty() {
            expected += &format!(" (and optionally {})", optional.join(", "));
        }
        let found: Option<Vec<usize>> = required.iter().map(|c| self.column(c)).collect();
        let Some(found) = found else {
            return Err(InputError::whole(
                &self.path,
                format!(
                    "expected a header with columns {expected}; found {:?}",
                    self.headers
                ),
            ));
        };
        let valid: Vec<&str> = required.iter().chain(optional).copied().collect();
        let problems: Vec<Problem> = self
            .headers
            .iter()
            .enumerate()
            .filter(|(_, h)| !valid.contains(&h.as_str()))
            .map(|(j, h)| {
                Problem::at_line(
                    self.header_line,
                    None,
                    format!(
                        "{}; expected columns {expected}",
                        unknown_column(h, j, &valid)
                    ),
                )
            })
            .collect();
        if problems.is_empty() {
            Ok(found)
        } else {
            Err(InputError::of(problems).in_file_of(&self.path))
        }
    }

    /// The number in column `index` (named `name` in messages) of `record`.
    pub fn number(&self, record: &CsvRecord, index: usize, name: &str) -> Result<f64, InputError> {
        let text = record.cells.get(index).map_or("", String::as_str);
        text.parse::<f64>().map_err(|_| {
            InputError::in_file(
                &self.path,
                Problem::at_line(
                    record.line,
                    None,
                    format!("column {name}: expected a number, found {text:?}"),
                ),
            )
        })
    }

    /// Every value of column `index` (named `name`) as numbers, in record order.
    pub fn numbers(&self, index: usize, name: &str) -> Result<Vec<f64>, InputError> {
        self.records
            .iter()
            .map(|r| self.number(r, index, name))
            .collect()
    }
}

/// What is wrong with header column `name` (the `index`-th, 0-based) that is not one of
/// `valid`: its name and position, and the valid name nearest to it.
pub fn unknown_column(name: &str, index: usize, valid: &[&str]) -> String {
    let shown = if name.is_empty() {
        format!("column {} has no name", index + 1)
    } else {
        format!(
            "column {name:?} (column {}) is not one this table reads",
            index + 1
        )
    };
    match nearest_name(name, valid).filter(|_| !name.is_empty()) {
        Some(near) => format!("{shown}; the nearest valid name is {near:?}"),
        None => shown,
    }
}

/// The name of `valid` nearest to `wanted`: compared without case, `_`, `-` or spaces
/// first (`C_m` and `CM` are `cm`), then by edit distance.
pub fn nearest_name<'a>(wanted: &str, valid: &[&'a str]) -> Option<&'a str> {
    let plain = |s: &str| -> String {
        s.chars()
            .filter(|c| !matches!(c, '_' | '-' | ' ' | '.'))
            .flat_map(char::to_lowercase)
            .collect()
    };
    let wanted_plain = plain(wanted);
    valid.iter().copied().min_by_key(|v| {
        (
            strsim::levenshtein(&wanted_plain, &plain(v)),
            strsim::levenshtein(wanted, v),
        )
    })
}

/// A malformed record or header, at the line an editor shows (`line_of` a byte offset)
/// when the csv crate knows where it is.
fn csv_error(path: &Path, e: &csv::Error, line_of: impl Fn(u64) -> u64) -> InputError {
    let problem = match e.position() {
        Some(p) => Problem::at_line(line_of(p.byte()), None, csv_message(e)),
        None => Problem::whole(e.to_string()),
    };
    InputError::in_file(path, problem)
}

/// The csv crate's message without its own "line N" prefix (the location says it).
fn csv_message(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!(
            "found record with {len} fields, but the previous record has {expected_len} fields"
        ),
        _ => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_records_keep_their_lines_and_bad_cells_are_located() {
        let dir = std::env::temp_dir().join(format!("chutesweep-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        std::fs::write(&path, "# a comment\na, b\n1, 2\n# another\n3, x\n").unwrap();
        let csv = CsvFile::read(&path).unwrap();
        assert_eq!(csv.headers, ["a", "b"]);
        assert_eq!(csv.records.len(), 2);
        assert_eq!(csv.numbers(0, "a").unwrap(), [1.0, 3.0]);
        let e = csv.numbers(1, "b").unwrap_err();
        assert_eq!(e.file.as_deref(), Some(path.as_path()));
        assert_eq!(
            e.problems,
            [Problem::at_line(
                5,
                None,
                "column b: expected a number, found \"x\""
            )]
        );
        let e = csv.require(&["a", "c"], &["d"]).unwrap_err().to_string();
        assert!(
            e.contains("t.csv: expected a header with columns a, c (and optionally d)"),
            "{e}"
        );
        // A record with a field too many, after a comment: located at the line it is on.
        std::fs::write(&path, "a, b\n# note\n1, 2\n# another\n3, 4, 5\n").unwrap();
        let e = CsvFile::read(&path).unwrap_err();
        assert_eq!(
            e.problems,
            [Problem::at_line(
                5,
                None,
                "found record with 3 fields, but the previous record has 2 fields"
            )]
        );
        let e = CsvFile::read(&dir.join("absent.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("absent.csv: cannot read: "), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn non_utf8_text_is_reported_at_its_line_and_column() {
        let dir = std::env::temp_dir().join(format!("chutesweep-utf8-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.toml");
        std::fs::write(&path, b"a = 1\nb = \"\xff\"\n").unwrap();
        let e = read_text(&path).unwrap_err().to_string();
        assert!(e.contains("line 2, column 6"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
