//! The rows of a `list` study: `[[row]]` tables and the CSV of `study.rows_file`, each row
//! giving a value for every parameter path.

use super::err;
use super::parameter::{read_file_value, ParamValue, Parameter};
use super::schema::StudySection;
use sim_core::files::CsvFile;
use sim_core::inputs::InputFiles;
use sim_core::InputError;
use std::path::Path;
use toml::Value;

pub(super) fn list_rows(
    file: &Path,
    dir: &Path,
    section: &StudySection,
    rows: &[toml::Table],
    parameters: &[Parameter],
    files: &InputFiles,
) -> Result<Vec<Vec<ParamValue>>, InputError> {
    let mut tables: Vec<(String, toml::Table)> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| (format!("row[{i}]"), r.clone()))
        .collect();
    if let Some(csv_file) = &section.rows_file {
        let path = dir.join(csv_file);
        // Name the study and its key too: "./rows: Is a directory" alone said neither.
        let csv = CsvFile::read(&path).map_err(|e| err(file, format!("study.rows_file: {e}")))?;
        let paths: Vec<&str> = parameters.iter().map(|p| p.path.as_str()).collect();
        if let Some((j, h)) = csv
            .headers
            .iter()
            .enumerate()
            .find(|(_, h)| !paths.contains(&h.as_str()))
        {
            return Err(err(
                file,
                format!(
                    "study.rows_file: {} line {}: {}; expected one column per [[parameter]] path ({})",
                    path.display(),
                    csv.header_line,
                    sim_core::files::unknown_column(h, j, &paths),
                    paths.join(", ")
                ),
            ));
        }
        for record in &csv.records {
            let mut t = toml::Table::new();
            for (h, cell) in csv.headers.iter().zip(&record.cells) {
                let v = cell
                    .parse::<f64>()
                    .map(Value::Float)
                    .unwrap_or_else(|_| Value::String(cell.to_string()));
                t.insert(h.to_string(), v);
            }
            tables.push((format!("{} line {}", path.display(), record.line), t));
        }
    }
    if tables.is_empty() {
        return Err(err(
            file,
            "study.sampler: \"list\" needs [[row]] tables or study.rows_file",
        ));
    }
    let mut out = Vec::new();
    for (label, t) in tables {
        if let Some(extra) = t.keys().find(|k| !parameters.iter().any(|p| &p.path == *k)) {
            let paths: Vec<&str> = parameters.iter().map(|p| p.path.as_str()).collect();
            let nearest = sim_core::files::nearest_name(extra, &paths)
                .map(|n| format!(" (nearest: {n:?})"))
                .unwrap_or_default();
            return Err(err(
                file,
                format!("{label}: {extra:?} is not one of the [[parameter]] paths{nearest}"),
            ));
        }
        let mut row = Vec::new();
        for p in parameters {
            let v = t
                .get(&p.path)
                .and_then(ParamValue::from_toml)
                .ok_or_else(|| err(file, format!("{label}: missing a value for {:?}", p.path)))?;
            if matches!(v, ParamValue::Text(_)) != p.is_text {
                return Err(err(
                    file,
                    format!(
                        "{label}: {:?} expects {}",
                        p.path,
                        if p.is_text { "a string" } else { "a number" }
                    ),
                ));
            }
            // A row's files are read and checked as a grid's values are.
            read_file_value(file, dir, &label, &p.path, &v, files)?;
            row.push(v);
        }
        out.push(row);
    }
    Ok(out)
}
