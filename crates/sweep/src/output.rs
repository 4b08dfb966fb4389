//! Parquet tables, written so that nothing is ever half-written under a final name.
//!
//! Runs finish in chunks; each chunk becomes a small "part" file (written to a temporary
//! name, then renamed), so a crash loses at most the chunk in flight and `--resume` knows
//! what is done. At the end the parts are streamed, in run_id order, into the final table
//! with fixed-size row groups (`dataset`, one file or a partitioned dataset): the bytes of
//! the tables depend only on their rows, never on how the runs were chunked, threaded,
//! sharded or resumed.

use crate::error::{Error, IoContext, Result};
use crate::evaluate::RunRecord;
use crate::study::{ParamValue, Study};
use polars::io::parquet::write::get_encodings;
use polars::prelude::*;
use polars_parquet::write::{
    row_group_iter, schema_to_metadata_key, FileWriter, KeyValue, ParquetType, Version,
    WriteOptions,
};
use sim_core::trajectory::TRAJECTORY_COLUMNS;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Rows per row group of `runs.parquet` (and of part files).
pub const RUNS_ROW_GROUP: usize = 4096;
/// Rows per row group of `trajectories.parquet`.
pub const TRAJECTORY_ROW_GROUP: usize = 65_536;

/// The tool version written into every file.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Key-value metadata of our Parquet files: [`metadata_of`] and the design that drew the
/// runs (`chutesweep.sampler`, `chutesweep.design_version`).
pub fn file_metadata(study: &Study, table: &str) -> Vec<(String, String)> {
    let mut metadata = metadata_of(study.name(), &study.sha256, table);
    metadata.extend(design_metadata(
        study.sampler.name(),
        crate::plan::design_version(study.sampler),
    ));
    metadata
}

/// The key-value metadata that names the design of a table's runs.
pub fn design_metadata(sampler: &str, design_version: u32) -> Vec<(String, String)> {
    vec![
        ("chutesweep.sampler".into(), sampler.into()),
        (
            "chutesweep.design_version".into(),
            design_version.to_string(),
        ),
    ]
}

/// Key-value metadata from a study's name and hash (as a manifest records them).
pub fn metadata_of(study_name: &str, study_sha256: &str, table: &str) -> Vec<(String, String)> {
    vec![
        ("chutesweep.version".into(), TOOL_VERSION.into()),
        ("chutesweep.table".into(), table.into()),
        ("chutesweep.study".into(), study_name.into()),
        ("chutesweep.study_sha256".into(), study_sha256.into()),
        ("chutesweep.units".into(), UNITS_NOTE.into()),
    ]
}

/// The `chutesweep.units` entry of every table.
pub const UNITS_NOTE: &str = "every dimensional column name ends in its unit: _ft, _fps (ft/s), _s, _deg, _psf (lbf/ft^2), _rad_s, _ft3; others are dimensionless";

/// The `runs.parquet` frame of some records (all columns, even with no records).
pub fn runs_frame(study: &Study, records: &[RunRecord]) -> PolarsResult<DataFrame> {
    let n = records.len();
    let mut columns: Vec<Column> = vec![
        Column::new(
            "run_id".into(),
            records.iter().map(|r| r.run_id).collect::<Vec<u64>>(),
        ),
        Column::new(
            "status".into(),
            records
                .iter()
                .map(|r| if r.error.is_none() { "ok" } else { "failed" })
                .collect::<Vec<&str>>(),
        ),
        Column::new(
            "error".into(),
            records
                .iter()
                .map(|r| r.error.as_deref())
                .collect::<Vec<Option<&str>>>(),
        ),
        Column::new(
            "seed".into(),
            records.iter().map(|r| r.seed).collect::<Vec<u64>>(),
        ),
    ];
    for (i, p) in study.parameters.iter().enumerate() {
        let column = if p.is_text {
            Column::new(
                p.path.as_str().into(),
                records
                    .iter()
                    .map(|r| match &r.values[i] {
                        ParamValue::Text(s) => Some(s.as_str()),
                        ParamValue::Number(_) => None,
                    })
                    .collect::<Vec<Option<&str>>>(),
            )
        } else {
            Column::new(
                p.path.as_str().into(),
                records
                    .iter()
                    .map(|r| r.values[i].as_number())
                    .collect::<Vec<Option<f64>>>(),
            )
        };
        columns.push(column);
    }
    for (i, m) in study.metrics.iter().enumerate() {
        columns.push(Column::new(
            m.name().as_ref().into(),
            records
                .iter()
                .map(|r| r.metrics[i])
                .collect::<Vec<Option<f64>>>(),
        ));
    }
    if !matches!(study.model, crate::study::StudyModel::Ishigami { .. }) {
        // The kind of motion (sim_core::analysis::motion): null for a failed run.
        columns.push(Column::new(
            "motion".into(),
            records
                .iter()
                .map(|r| r.motion.map(|m| m.name()))
                .collect::<Vec<Option<&str>>>(),
        ));
        columns.push(Column::new(
            "steps".into(),
            records
                .iter()
                .map(|r| r.steps)
                .collect::<Vec<Option<u64>>>(),
        ));
        columns.push(Column::new(
            "rhs_evaluations".into(),
            records
                .iter()
                .map(|r| r.rhs_evaluations)
                .collect::<Vec<Option<u64>>>(),
        ));
    }
    DataFrame::new(n, columns)
}

/// The `trajectories.parquet` frame of some records: run_id plus the trajectory columns.
pub fn trajectories_frame(records: &[RunRecord]) -> PolarsResult<DataFrame> {
    let rows: usize = records
        .iter()
        .map(|r| r.trajectory.as_ref().map_or(0, |t| t.len()))
        .sum();
    let mut run_id = Vec::with_capacity(rows);
    let mut data: Vec<Vec<f64>> = vec![Vec::with_capacity(rows); TRAJECTORY_COLUMNS.len()];
    for r in records {
        if let Some(t) = &r.trajectory {
            for row in &t.rows {
                run_id.push(r.run_id);
                for (c, v) in data.iter_mut().zip(row) {
                    c.push(*v);
                }
            }
        }
    }
    let mut columns = vec![Column::new("run_id".into(), run_id)];
    for (name, values) in TRAJECTORY_COLUMNS.iter().zip(data) {
        columns.push(Column::new((*name).into(), values));
    }
    DataFrame::new(rows, columns)
}

/// A Parquet writer for our tables: zstd pages, the row groups its caller cuts, our
/// key-value metadata, and every string column stored as Arrow `LargeUtf8` (polars' oldest
/// compatibility level) instead of `Utf8View`.
///
/// Why not polars' own `ParquetWriter`: in polars 0.55 it always converts the frame at
/// `CompatLevel::newest()`, so the `ARROW:schema` entry of the footer says `string_view`, and
/// pyarrow (which trusts that entry) then reads `status` and `error` as `string_view`, a type
/// its sort and filter kernels do not support. Later polars adds a compatibility level to its
/// Parquet write options for exactly this; here the same thing is done with polars-parquet's
/// public writer. The pages are the same either way (strings are Parquet `BYTE_ARRAY` with the
/// `String` logical type); only the stored Arrow schema differs. polars reads either back as
/// its own string type.
pub(crate) struct ParquetFileWriter<W: Write> {
    writer: FileWriter<W>,
    arrow_schema: ArrowSchema,
    fields: Vec<ParquetType>,
    options: WriteOptions,
    metadata: Vec<(String, String)>,
}

/// The compatibility level of every table we write (see `ParquetFileWriter`).
pub const WRITE_COMPAT_LEVEL: CompatLevel = CompatLevel::oldest();

impl<W: Write> ParquetFileWriter<W> {
    pub(crate) fn new(
        writer: W,
        schema: &Schema,
        metadata: &[(String, String)],
    ) -> PolarsResult<Self> {
        let arrow_schema = schema.to_arrow(WRITE_COMPAT_LEVEL);
        let options = WriteOptions {
            statistics: StatisticsOptions::default(),
            compression: ParquetCompression::Zstd(None).into(),
            version: Version::V1,
            data_page_size: None,
        };
        let writer = FileWriter::try_new(writer, arrow_schema.clone(), options)?;
        let fields = writer.parquet_schema().fields().to_vec();
        Ok(ParquetFileWriter {
            writer,
            arrow_schema,
            fields,
            options,
            metadata: metadata.to_vec(),
        })
    }

    /// Writes `df` (one chunk per column: rechunk it first) as one row group.
    pub(crate) fn write_row_group(&mut self, df: &DataFrame) -> PolarsResult<()> {
        if df.height() == 0 {
            return Ok(());
        }
        let encodings = get_encodings(&self.arrow_schema);
        for batch in df.iter_chunks(WRITE_COMPAT_LEVEL, false) {
            let rows = batch.len() as u64;
            let columns =
                row_group_iter(batch, encodings.clone(), self.fields.clone(), self.options);
            self.writer.write(rows, columns)?;
        }
        Ok(())
    }

    /// Writes `df` in row groups of `row_group` rows (the last one shorter).
    pub(crate) fn write_in_row_groups(
        &mut self,
        df: &DataFrame,
        row_group: usize,
    ) -> PolarsResult<()> {
        let mut offset = 0;
        while offset < df.height() {
            let take = row_group.min(df.height() - offset);
            let mut group = df.slice(offset as i64, take);
            group.rechunk_mut();
            self.write_row_group(&group)?;
            offset += take;
        }
        Ok(())
    }

    /// Writes the footer: the Arrow schema first (as polars and pyarrow do), then ours.
    pub(crate) fn finish(mut self) -> PolarsResult<W> {
        let mut key_values = vec![schema_to_metadata_key(&self.arrow_schema)];
        key_values.extend(self.metadata.iter().map(|(key, value)| KeyValue {
            key: key.clone(),
            value: Some(value.clone()),
        }));
        self.writer.end(Some(key_values))?;
        Ok(self.writer.into_inner())
    }
}

/// A temporary sibling of `path` that no reader mistakes for the final file.
pub fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}.tmp", std::process::id()));
    path.with_file_name(name)
}

/// Moves a finished temporary file to its final name, durably.
fn commit(tmp: &Path, path: &Path) -> std::io::Result<()> {
    File::open(tmp)?.sync_all()?;
    std::fs::rename(tmp, path)?;
    if let Some(dir) = path.parent() {
        // Persist the rename itself; not every filesystem allows fsync on a directory.
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename); a failed write
/// (a full disk fails after creating the file) leaves no temporary file behind.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temporary_path(path);
    let result = std::fs::write(&tmp, bytes).and_then(|()| commit(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.on(path, "write")
}

/// Writes `value` as pretty JSON to `path` atomically.
pub fn write_json_atomic<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Error::Internal(format!("cannot encode {}: {e}", path.display())))?;
    write_bytes_atomic(path, (text + "\n").as_bytes())
}

/// Writes `df` to `path` atomically (temporary file, fsync, rename).
pub fn write_parquet_atomic(
    path: &Path,
    df: &mut DataFrame,
    metadata: &[(String, String)],
    row_group: usize,
) -> Result<()> {
    let tmp = temporary_path(path);
    let result = (|| -> Result<()> {
        let file = File::create(&tmp).on(path, "write")?;
        df.rechunk_mut();
        let mut writer = ParquetFileWriter::new(BufWriter::new(file), df.schema(), metadata)
            .map_err(|e| Error::polars("write", path, e))?;
        writer
            .write_in_row_groups(df, row_group)
            .map_err(|e| Error::polars("write", path, e))?;
        writer
            .finish()
            .map_err(|e| Error::polars("write", path, e))?
            .flush()
            .on(path, "write")?;
        commit(&tmp, path).on(path, "write")
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Reads a Parquet file whole.
pub fn read_parquet(path: &Path) -> Result<DataFrame> {
    let file = File::open(path).on(path, "open")?;
    ParquetReader::new(file)
        .finish()
        .map_err(|e| Error::polars("read", path, e))
}

/// The key-value metadata of a Parquet file (its footer only: no column is read).
pub fn read_key_value_metadata(path: &Path) -> Result<std::collections::BTreeMap<String, String>> {
    let file = File::open(path).on(path, "open")?;
    let mut reader = ParquetReader::new(file);
    let metadata = reader
        .get_metadata()
        .map_err(|e| Error::polars("read", path, e))?;
    Ok(metadata
        .key_value_metadata
        .clone()
        .unwrap_or_default()
        .into_iter()
        .map(|kv| (kv.key, kv.value.unwrap_or_default()))
        .collect())
}

/// Some columns of a Parquet file (so checking a big table does not load all of it).
pub fn read_columns(path: &Path, columns: &[&str]) -> Result<DataFrame> {
    let file = File::open(path).on(path, "open")?;
    ParquetReader::new(file)
        .with_columns(Some(columns.iter().map(|c| c.to_string()).collect()))
        .finish()
        .map_err(|e| Error::polars("read", path, e))
}
