//! A table on disk in either layout, written and read in bounded memory: one Parquet file
//! (`runs.parquet`) or a partitioned dataset (`runs/part-00000.parquet`, `runs/part-00001.parquet`,
//! ...: files of one schema that polars, pyarrow, DuckDB and Spark read as one table).
//!
//! Byte reproducibility in both layouts: row groups hold exactly [`TableKind::row_group`] rows
//! (the table's last one fewer), and file k of a dataset holds rows
//! [k P, (k + 1) P) of the table (P = [`TableKind::rows_per_file`], a multiple of the row group),
//! so the bytes depend only on the rows, never on how they were chunked, sharded or resumed.
//! Writing is atomic: a file goes to a temporary name and is renamed, a dataset is built in a
//! hidden temporary folder that is renamed into place; the other layout's leftovers are removed.
//! Reading goes batch by batch through the row groups (each file's footer read once), so a
//! table is never held whole unless a caller asks for it.

use crate::error::{Error, IoContext, Result};
use crate::output::{temporary_path, ParquetFileWriter, RUNS_ROW_GROUP, TRAJECTORY_ROW_GROUP};
use polars::prelude::{DataFrame, FileMetadataRef, ParquetReader, Schema, SerReader};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// How a table is laid out on disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Layout {
    /// One file, `NAME.parquet`.
    File,
    /// A folder of files, `NAME/part-00000.parquet`, ...
    Dataset,
}

/// The `--layout` choice: a layout, or `auto` (a dataset above [`DATASET_ABOVE_RUNS`] runs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum LayoutChoice {
    /// One file up to 2^24 (16,777,216) runs, a dataset above.
    #[default]
    Auto,
    /// Always one file per table.
    File,
    /// Always a folder of files per table.
    Dataset,
}

/// Under `--layout auto`, a folder of more runs than this gets datasets: at about 50 bytes a
/// run, its `runs.parquet` would pass 800 MB and its footer 4,096 row groups, past what one
/// file comfortably holds for tools that read a file whole or split work by file.
pub const DATASET_ABOVE_RUNS: usize = 1 << 24;

impl LayoutChoice {
    /// The layout of a folder of `runs` runs.
    pub fn resolve(self, runs: usize) -> Layout {
        match self {
            LayoutChoice::File => Layout::File,
            LayoutChoice::Dataset => Layout::Dataset,
            LayoutChoice::Auto if runs > DATASET_ABOVE_RUNS => Layout::Dataset,
            LayoutChoice::Auto => Layout::File,
        }
    }
}

/// A table's name and its fixed sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableKind {
    /// `runs` or `trajectories`: the file `NAME.parquet` or the folder `NAME/`.
    pub name: &'static str,
    /// Rows per row group.
    pub row_group: usize,
    /// Rows per file of a dataset (a multiple of `row_group`).
    pub rows_per_file: usize,
}

/// `runs`: 2^20 runs (256 row groups, some 50 MB) per dataset file.
pub const RUNS: TableKind = TableKind {
    name: "runs",
    row_group: RUNS_ROW_GROUP,
    rows_per_file: 1 << 20,
};

/// `trajectories`: 2^22 rows (64 row groups, some 400 MB) per dataset file.
pub const TRAJECTORIES: TableKind = TableKind {
    name: "trajectories",
    row_group: TRAJECTORY_ROW_GROUP,
    rows_per_file: 1 << 22,
};

/// Rows per batch when a table is read through: 16 row groups of `runs`.
pub const BATCH_ROWS: usize = 16 * RUNS_ROW_GROUP;

impl TableKind {
    /// The single-file path in `dir`.
    pub fn file_in(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.parquet", self.name))
    }

    /// The dataset folder in `dir`.
    pub fn folder_in(&self, dir: &Path) -> PathBuf {
        dir.join(self.name)
    }

    /// How `outputs` in manifest.json names the table in this layout.
    pub fn output_name(&self, layout: Layout) -> String {
        match layout {
            Layout::File => format!("{}.parquet", self.name),
            Layout::Dataset => format!("{}/", self.name),
        }
    }
}

/// The name of file `index` of a dataset.
pub fn part_file_name(index: usize) -> String {
    format!("part-{index:05}.parquet")
}

/// The finished `part-*.parquet` files of `folder`, sorted by name (so in row order, since
/// their numbers are zero-padded); temporary files (`....parquet.<pid>.tmp`) are not listed.
pub fn part_files(folder: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder)
        .on(folder, "list")?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("part-") && n.ends_with(".parquet"))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// A table found on disk: its layout and its files, in row order.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The layout.
    pub layout: Layout,
    /// `NAME.parquet`, or `NAME/`.
    pub path: PathBuf,
    /// Its files in row order (one for a file).
    pub files: Vec<PathBuf>,
}

impl Table {
    /// The table `kind` of folder `dir` in whichever layout it has; `None` when it has neither.
    ///
    /// # Errors
    /// Both layouts at once (an interrupted change of layout), or a dataset folder without its
    /// files, or one that cannot be listed.
    pub fn find(dir: &Path, kind: TableKind) -> Result<Option<Table>> {
        let file = kind.file_in(dir);
        let folder = kind.folder_in(dir);
        match (file.is_file(), folder.is_dir()) {
            (false, false) => Ok(None),
            (true, true) => Err(Error::table(
                dir,
                format!(
                    "both {} and {}/ exist; an interrupted write left one of them; rerun the study or merge with --force",
                    file.display(),
                    folder.display()
                ),
            )),
            (true, false) => Ok(Some(Table {
                layout: Layout::File,
                path: file.clone(),
                files: vec![file],
            })),
            (false, true) => {
                let files = part_files(&folder)?;
                if files.is_empty() {
                    return Err(Error::table(
                        &folder,
                        "a dataset folder without part-*.parquet files",
                    ));
                }
                Ok(Some(Table {
                    layout: Layout::Dataset,
                    path: folder,
                    files,
                }))
            }
        }
    }

    /// [`Table::find`], with a missing table an error that names it.
    pub fn open(dir: &Path, kind: TableKind) -> Result<Table> {
        Table::find(dir, kind)?.ok_or_else(|| {
            Error::table(
                dir,
                format!(
                    "neither {} nor {}/ is there",
                    kind.file_in(dir).display(),
                    kind.folder_in(dir).display()
                ),
            )
        })
    }

    /// Number of rows (from the footers only).
    pub fn num_rows(&self) -> Result<usize> {
        let mut total = 0;
        for path in &self.files {
            total += open_reader(path)?
                .num_rows()
                .map_err(|e| read_error(path, e))?;
        }
        Ok(total)
    }

    /// The table's columns with no rows (its schema).
    pub fn empty(&self) -> Result<DataFrame> {
        let path = &self.files[0];
        open_reader(path)?
            .with_slice(Some((0, 0)))
            .finish()
            .map_err(|e| read_error(path, e))
    }

    /// The whole table (or some of its columns), for callers that need all of it at once.
    pub fn read(&self, columns: Option<&[&str]>) -> Result<DataFrame> {
        let mut out: Option<DataFrame> = None;
        for path in &self.files {
            let df = open_reader(path)?
                .with_columns(columns.map(|c| c.iter().map(|s| s.to_string()).collect()))
                .finish()
                .map_err(|e| read_error(path, e))?;
            match &mut out {
                None => out = Some(df),
                Some(all) => {
                    all.vstack_mut_owned(df).map_err(|e| read_error(path, e))?;
                }
            }
        }
        let mut df = out.unwrap_or_default();
        df.rechunk_mut();
        Ok(df)
    }

    /// The table in batches of at most `batch_rows` rows, in row order, with only `columns`
    /// (all when `None`). Memory: one batch and one file's footer at a time.
    pub fn batches(&self, columns: Option<&[&str]>, batch_rows: usize) -> Batches {
        Batches {
            files: self.files.clone(),
            next_file: 0,
            current: None,
            columns: columns.map(|c| c.iter().map(|s| s.to_string()).collect()),
            batch_rows: batch_rows.max(1),
        }
    }
}

fn read_error(path: &Path, e: polars::error::PolarsError) -> Error {
    Error::polars("read", path, e)
}

fn open_reader(path: &Path) -> Result<ParquetReader<File>> {
    Ok(ParquetReader::new(File::open(path).on(path, "open")?))
}

/// The file being read by [`Batches`]: its footer, its rows and how far it has been read.
struct OpenFile {
    path: PathBuf,
    metadata: FileMetadataRef,
    rows: usize,
    offset: usize,
}

/// Iterator over a table's batches (see [`Table::batches`]).
pub struct Batches {
    files: Vec<PathBuf>,
    next_file: usize,
    current: Option<OpenFile>,
    columns: Option<Vec<String>>,
    batch_rows: usize,
}

impl Batches {
    fn next_batch(&mut self) -> Result<Option<DataFrame>> {
        loop {
            if let Some(open) = &mut self.current {
                if open.offset < open.rows {
                    let take = self.batch_rows.min(open.rows - open.offset);
                    let mut reader = open_reader(&open.path)?
                        .with_slice(Some((open.offset, take)))
                        .with_columns(self.columns.clone());
                    reader.set_metadata(open.metadata.clone());
                    let df = reader.finish().map_err(|e| read_error(&open.path, e))?;
                    open.offset += take;
                    return Ok(Some(df));
                }
                self.current = None;
            }
            let Some(path) = self.files.get(self.next_file).cloned() else {
                return Ok(None);
            };
            self.next_file += 1;
            let mut reader = open_reader(&path)?;
            let metadata = reader
                .get_metadata()
                .map_err(|e| read_error(&path, e))?
                .clone();
            let rows = metadata.num_rows;
            self.current = Some(OpenFile {
                path,
                metadata,
                rows,
                offset: 0,
            });
        }
    }
}

impl Iterator for Batches {
    type Item = Result<DataFrame>;

    fn next(&mut self) -> Option<Self::Item> {
        match self.next_batch() {
            Ok(Some(df)) => Some(Ok(df)),
            Ok(None) => None,
            Err(e) => {
                self.next_file = self.files.len();
                self.current = None;
                Some(Err(e))
            }
        }
    }
}

/// Writes a table in either layout, row group by row group, atomically (see the module
/// documentation); nothing appears under the final name until [`TableWriter::finish`].
pub struct TableWriter {
    kind: TableKind,
    layout: Layout,
    dir: PathBuf,
    /// The temporary file (file layout) or folder (dataset layout).
    tmp: PathBuf,
    metadata: Vec<(String, String)>,
    schema: Schema,
    writer: Option<(PathBuf, ParquetFileWriter<BufWriter<File>>)>,
    rows_in_file: usize,
    files: usize,
    buffer: DataFrame,
    total: usize,
    committed: bool,
}

impl TableWriter {
    /// A writer of table `kind` into `dir` in `layout`; `empty` gives the columns (and is the
    /// table written when no rows come).
    pub fn new(
        dir: &Path,
        kind: TableKind,
        layout: Layout,
        metadata: Vec<(String, String)>,
        empty: DataFrame,
    ) -> Result<TableWriter> {
        debug_assert_eq!(kind.rows_per_file % kind.row_group, 0);
        let tmp = match layout {
            Layout::File => temporary_path(&kind.file_in(dir)),
            Layout::Dataset => {
                let tmp = dir.join(format!(".{}.{}.tmp", kind.name, std::process::id()));
                if tmp.exists() {
                    std::fs::remove_dir_all(&tmp).on(&tmp, "remove")?;
                }
                std::fs::create_dir_all(&tmp).on(&tmp, "create")?;
                tmp
            }
        };
        Ok(TableWriter {
            kind,
            layout,
            dir: dir.to_path_buf(),
            tmp,
            metadata,
            schema: empty.schema().as_ref().clone(),
            writer: None,
            rows_in_file: 0,
            files: 0,
            buffer: empty,
            total: 0,
            committed: false,
        })
    }

    /// Appends rows (same columns as `empty`), writing every full row group.
    pub fn push(&mut self, df: DataFrame) -> Result<()> {
        self.buffer.vstack_mut_owned(df).map_err(|e| {
            Error::Internal(format!("{}: rows of another shape: {e}", self.kind.name))
        })?;
        self.flush(false)
    }

    fn flush(&mut self, all: bool) -> Result<()> {
        let group = self.kind.row_group;
        while self.buffer.height() >= group || (all && self.buffer.height() > 0) {
            let take = group.min(self.buffer.height());
            let mut head = self.buffer.slice(0, take);
            head.rechunk_mut();
            self.write_group(&head)?;
            self.buffer = self.buffer.slice(take as i64, self.buffer.height() - take);
        }
        Ok(())
    }

    fn open_next_file(&mut self) -> Result<()> {
        let path = match self.layout {
            Layout::File => self.tmp.clone(),
            Layout::Dataset => self.tmp.join(part_file_name(self.files)),
        };
        let file = File::create(&path).on(&path, "create")?;
        let writer = ParquetFileWriter::new(BufWriter::new(file), &self.schema, &self.metadata)
            .map_err(|e| Error::polars("write", &path, e))?;
        self.writer = Some((path, writer));
        self.files += 1;
        self.rows_in_file = 0;
        Ok(())
    }

    fn close_file(&mut self) -> Result<()> {
        if let Some((path, writer)) = self.writer.take() {
            writer
                .finish()
                .map_err(|e| Error::polars("write", &path, e))?
                .flush()
                .on(&path, "write")?;
            File::open(&path)
                .and_then(|f| f.sync_all())
                .on(&path, "sync")?;
        }
        Ok(())
    }

    fn write_group(&mut self, group: &DataFrame) -> Result<()> {
        if self.writer.is_none() {
            self.open_next_file()?;
        }
        if let Some((path, writer)) = &mut self.writer {
            writer
                .write_row_group(group)
                .map_err(|e| Error::polars("write", path, e))?;
        }
        self.rows_in_file += group.height();
        self.total += group.height();
        if self.layout == Layout::Dataset && self.rows_in_file >= self.kind.rows_per_file {
            self.close_file()?;
        }
        Ok(())
    }

    /// Writes what is left, moves the table to its final name (replacing the table of either
    /// layout there) and returns its number of rows.
    pub fn finish(self) -> Result<usize> {
        self.finish_checked(|_, _| Ok(()))
    }

    /// [`TableWriter::finish`], calling `check` with the written table (still under its
    /// temporary name) and its row count first: a table that fails the check is removed and
    /// never appears under its final name.
    pub fn finish_checked(
        mut self,
        check: impl FnOnce(&Table, usize) -> Result<()>,
    ) -> Result<usize> {
        self.flush(true)?;
        if self.files == 0 {
            // No rows: still a table, with its columns.
            self.open_next_file()?;
        }
        self.close_file()?;
        let written = match self.layout {
            Layout::File => Table {
                layout: Layout::File,
                path: self.tmp.clone(),
                files: vec![self.tmp.clone()],
            },
            Layout::Dataset => Table {
                layout: Layout::Dataset,
                path: self.tmp.clone(),
                files: (0..self.files)
                    .map(|i| self.tmp.join(part_file_name(i)))
                    .collect(),
            },
        };
        check(&written, self.total)?;
        let file = self.kind.file_in(&self.dir);
        let folder = self.kind.folder_in(&self.dir);
        match self.layout {
            Layout::File => {
                if folder.exists() {
                    std::fs::remove_dir_all(&folder).on(&folder, "remove")?;
                }
                std::fs::rename(&self.tmp, &file).on(&file, "write")?;
            }
            Layout::Dataset => {
                if file.exists() {
                    std::fs::remove_file(&file).on(&file, "remove")?;
                }
                if folder.exists() {
                    std::fs::remove_dir_all(&folder).on(&folder, "remove")?;
                }
                std::fs::rename(&self.tmp, &folder).on(&folder, "write")?;
            }
        }
        self.committed = true;
        if let Ok(d) = File::open(&self.dir) {
            // Persist the renames; not every filesystem allows fsync on a folder.
            let _ = d.sync_all();
        }
        Ok(self.total)
    }
}

impl Drop for TableWriter {
    fn drop(&mut self) {
        if !self.committed {
            self.writer = None;
            let _ = match self.layout {
                Layout::File => std::fs::remove_file(&self.tmp),
                Layout::Dataset => std::fs::remove_dir_all(&self.tmp),
            };
        }
    }
}

/// Copies tables `sources` (in order) into one table `kind` of `dir`, batch by batch;
/// returns its rows. `empty` gives the columns when there are no sources.
pub fn concatenate(
    sources: &[Table],
    dir: &Path,
    kind: TableKind,
    layout: Layout,
    metadata: Vec<(String, String)>,
    empty: DataFrame,
) -> Result<usize> {
    let mut writer = TableWriter::new(dir, kind, layout, metadata, empty)?;
    for table in sources {
        for batch in table.batches(None, BATCH_ROWS) {
            writer.push(batch?)?;
        }
    }
    writer.finish()
}

/// Removes table `kind` of `dir` in both layouts (a `--force` that replaces a folder).
pub fn remove(dir: &Path, kind: TableKind) -> Result<()> {
    let file = kind.file_in(dir);
    if file.exists() {
        std::fs::remove_file(&file).on(&file, "remove")?;
    }
    let folder = kind.folder_in(dir);
    if folder.exists() {
        std::fs::remove_dir_all(&folder).on(&folder, "remove")?;
    }
    Ok(())
}

/// Removes what a process killed while writing tables left in `dir`: temporary files and
/// folders of our tables (`runs.parquet.PID.tmp`, `.runs.PID.tmp/`, `manifest.json.PID.tmp`,
/// ...), which never carry a final name. Other files are left alone.
pub fn remove_temporaries(dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let ours = ["runs", "trajectories", "sensitivity", "pce", "manifest"];
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let stem = name.strip_prefix('.').unwrap_or(&name);
        if !name.ends_with(".tmp") || !ours.iter().any(|o| stem.starts_with(&format!("{o}."))) {
            continue;
        }
        let path = entry.path();
        if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        }
        .on(&path, "remove")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::Column;

    fn frame(ids: std::ops::Range<u64>) -> DataFrame {
        let x: Vec<f64> = ids.clone().map(|i| i as f64 * 0.5).collect();
        let ids: Vec<u64> = ids.collect();
        let n = ids.len();
        DataFrame::new(
            n,
            vec![
                Column::new("run_id".into(), ids),
                Column::new("x".into(), x),
            ],
        )
        .unwrap()
    }

    const SMALL: TableKind = TableKind {
        name: "runs",
        row_group: 8,
        rows_per_file: 24,
    };

    fn write(dir: &Path, layout: Layout, pieces: &[std::ops::Range<u64>]) -> usize {
        let mut w = TableWriter::new(
            dir,
            SMALL,
            layout,
            vec![("k".into(), "v".into())],
            frame(0..0),
        )
        .unwrap();
        for p in pieces {
            w.push(frame(p.clone())).unwrap();
        }
        w.finish().unwrap()
    }

    fn bytes(table: &Table) -> Vec<Vec<u8>> {
        table
            .files
            .iter()
            .map(|p| std::fs::read(p).unwrap())
            .collect()
    }

    /// Files cut every `rows_per_file` rows, whatever the pieces pushed; the bytes depend on
    /// the rows only; both layouts read back to the same rows, in batches too.
    #[test]
    #[allow(clippy::single_range_in_vec_init, reason = "one piece of rows")]
    fn both_layouts_hold_the_rows_and_their_bytes_depend_on_the_rows_only() {
        let tmp = tempfile::tempdir().unwrap();
        let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        assert_eq!(write(&a, Layout::Dataset, &[0..5, 5..61, 61..70]), 70);
        assert_eq!(write(&b, Layout::Dataset, &[0..70]), 70);
        let (ta, tb) = (
            Table::open(&a, SMALL).unwrap(),
            Table::open(&b, SMALL).unwrap(),
        );
        assert_eq!(ta.layout, Layout::Dataset);
        assert_eq!(ta.files.len(), 3, "70 rows at 24 a file");
        assert_eq!(bytes(&ta), bytes(&tb));
        assert_eq!(ta.num_rows().unwrap(), 70);
        let whole = ta.read(None).unwrap();
        assert!(whole.equals(&frame(0..70)));
        let mut seen = 0;
        for batch in ta.batches(Some(&["run_id"]), 10) {
            let batch = batch.unwrap();
            assert!(batch.height() <= 10 && batch.width() == 1);
            seen += batch.height();
        }
        assert_eq!(seen, 70);

        // The same rows as one file replace the dataset.
        assert_eq!(write(&a, Layout::File, &[0..33, 33..70]), 70);
        let ta = Table::open(&a, SMALL).unwrap();
        assert_eq!(ta.layout, Layout::File);
        assert!(!a.join("runs").exists());
        assert!(ta.read(None).unwrap().equals(&frame(0..70)));
        let empty = ta.empty().unwrap();
        assert_eq!((empty.height(), empty.width()), (0, 2));
        let leftovers: Vec<_> = std::fs::read_dir(&a).unwrap().flatten().collect();
        assert_eq!(leftovers.len(), 1, "{leftovers:?}");
    }

    #[test]
    fn an_empty_table_keeps_its_columns_and_both_layouts_at_once_are_refused() {
        let tmp = tempfile::tempdir().unwrap();
        assert_eq!(write(tmp.path(), Layout::Dataset, &[]), 0);
        let t = Table::open(tmp.path(), SMALL).unwrap();
        assert_eq!(t.num_rows().unwrap(), 0);
        assert_eq!(t.read(None).unwrap().width(), 2);
        std::fs::write(tmp.path().join("runs.parquet"), b"x").unwrap();
        let e = Table::find(tmp.path(), SMALL).unwrap_err().to_string();
        assert!(e.contains("both"), "{e}");
        assert!(Table::find(&tmp.path().join("none"), SMALL)
            .unwrap()
            .is_none());
    }

    /// A writer dropped before `finish` (an error on the way) leaves nothing behind.
    #[test]
    fn an_unfinished_writer_leaves_nothing() {
        let tmp = tempfile::tempdir().unwrap();
        for layout in [Layout::File, Layout::Dataset] {
            let mut w = TableWriter::new(tmp.path(), SMALL, layout, vec![], frame(0..0)).unwrap();
            w.push(frame(0..50)).unwrap();
            drop(w);
            assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 0);
        }
    }

    #[test]
    fn temporaries_of_our_tables_are_removed_and_nothing_else() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        for name in [
            "runs.parquet.12.tmp",
            "manifest.json.3.tmp",
            "mine.tmp",
            "runs.parquet",
        ] {
            std::fs::write(dir.join(name), b"x").unwrap();
        }
        std::fs::create_dir_all(dir.join(".trajectories.77.tmp/x")).unwrap();
        remove_temporaries(dir).unwrap();
        let mut left: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, vec!["mine.tmp", "runs.parquet"]);
    }

    #[test]
    fn auto_layout_switches_above_the_threshold() {
        assert_eq!(LayoutChoice::Auto.resolve(DATASET_ABOVE_RUNS), Layout::File);
        assert_eq!(
            LayoutChoice::Auto.resolve(DATASET_ABOVE_RUNS + 1),
            Layout::Dataset
        );
        assert_eq!(LayoutChoice::Dataset.resolve(1), Layout::Dataset);
        assert_eq!(LayoutChoice::File.resolve(usize::MAX), Layout::File);
        assert_eq!(RUNS.rows_per_file % RUNS.row_group, 0);
        assert_eq!(TRAJECTORIES.rows_per_file % TRAJECTORIES.row_group, 0);
    }
}
