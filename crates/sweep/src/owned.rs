//! What the tools write into their output folders: the one registry of the names `sweep`,
//! `fit`, `sweep merge`, `sweep slurm`, `sweep report` and `sweep view` write there, the
//! marker file that says a folder is the tools', and the scan that finds anything else a
//! folder holds. `--force` (of `sweep` and `fit`) and `sweep merge --force` remove only
//! what this registry names, and refuse a folder that holds anything else ([`crate::folder`]);
//! `sweep report` replaces only what it wrote in `report/` ([`report_contents`]).
//!
//! A new output file is one [`Name`] in [`STUDY_NAMES`] or [`CALIBRATION_NAMES`] (or in a
//! folder's list below them); its temporary names (`NAME.<pid>.tmp`, `.STEM.<pid>.tmp.EXT`,
//! `.FOLDER.<pid>.tmp/`, `.FOLDER.<pid>.old/`) are covered with it. The tests in
//! `tests/force.rs` run every writer and check that the registry knows each file it leaves.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The marker file of a tools' folder (study and calibration folders, and `report/`).
pub const MARKER: &str = ".chutesweep.json";

/// The lock file's name inside an output folder (see [`crate::folder`]).
pub const LOCK_FILE: &str = ".chutesweep.lock";

/// What [`MARKER`] holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Marker {
    /// Always "chutesweep".
    pub tool: String,
    /// What the folder is: "study", "calibration" or "report".
    pub kind: String,
    /// The version that wrote it.
    pub version: String,
    /// For `report/`: the files the report wrote, relative to it, `/`-separated.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub files: Vec<String>,
}

impl Marker {
    /// The marker of a folder of `kind` (with `files` for a report).
    pub fn new(kind: &str, files: Vec<String>) -> Marker {
        Marker {
            tool: "chutesweep".into(),
            kind: kind.into(),
            version: crate::output::TOOL_VERSION.into(),
            files,
        }
    }

    /// The marker in `dir`, if there is one the tools wrote.
    pub fn read(dir: &Path) -> Option<Marker> {
        let text = std::fs::read_to_string(dir.join(MARKER)).ok()?;
        serde_json::from_str::<Marker>(&text)
            .ok()
            .filter(|m| m.tool == "chutesweep")
    }

    /// Writes it into `dir` (atomically).
    pub fn write(&self, dir: &Path) -> crate::error::Result<()> {
        crate::output::write_json_atomic(&dir.join(MARKER), self)
    }
}

/// What an entry of a folder is.
#[derive(Debug, Clone, Copy)]
pub enum Shape {
    /// A regular file.
    File,
    /// A folder whose every entry is one of these names.
    Folder(&'static [Name]),
    /// A folder whose files its own marker lists (`report/`); one written before the
    /// marker existed holds these names.
    Recorded(&'static [Name]),
    /// A folder of study output folders named by number (`shards/`), each checked as one.
    Studies,
}

/// Which writer an entry belongs to: what `sweep merge --force` replaces and keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The folder's own (its lock and its marker): never removed.
    Folder,
    /// A run's results or its work in progress: replaced by a new run or merge.
    Result,
    /// A cluster job's files (`sweep slurm`: scripts, logs, shard folders): the inputs of
    /// its merge, which keeps them.
    Job,
}

/// A name the tools write: a pattern (`*` any text, `#` one or more digits), its shape and
/// its writer.
#[derive(Debug, Clone, Copy)]
pub struct Name {
    /// The entry's name, as a pattern.
    pub pattern: &'static str,
    /// File or folder, and what a folder may hold.
    pub shape: Shape,
    /// Whose it is.
    pub role: Role,
    /// A file that other software writes under the same name (a web app's `manifest.json`)
    /// must also read as the tools' own.
    pub check: Option<fn(&Path) -> bool>,
}

const fn file(pattern: &'static str, role: Role) -> Name {
    Name {
        pattern,
        shape: Shape::File,
        role,
        check: None,
    }
}

const fn folder(pattern: &'static str, inside: &'static [Name], role: Role) -> Name {
    Name {
        pattern,
        shape: Shape::Folder(inside),
        role,
        check: None,
    }
}

/// `part-<n>.parquet`: the files of a partitioned dataset and of `.parts/`.
const PART_FILES: &[Name] = &[file("part-#.parquet", Role::Result)];

/// `.parts/`: a study's chunks while it runs (`runner`).
const PARTS: &[Name] = &[
    file("state.json", Role::Result),
    folder("runs", PART_FILES, Role::Result),
    folder("trajectories", PART_FILES, Role::Result),
];

/// `report/` as the report wrote it before it kept a marker.
pub const REPORT_LEGACY: &[Name] = &[
    file("report.md", Role::Result),
    file("correlation.parquet", Role::Result),
    folder(
        "figures",
        &[file("*.png", Role::Result), file("*.svg", Role::Result)],
        Role::Result,
    ),
];

/// `slurm/`: the job scripts of `sweep slurm` and Slurm's logs.
const SLURM: &[Name] = &[
    file("array.sbatch", Role::Job),
    file("merge.sbatch", Role::Job),
    folder(
        "logs",
        &[file("*.out", Role::Job), file("*.err", Role::Job)],
        Role::Job,
    ),
];

/// Every name in a study's output folder (`sweep`, `sweep merge --out`, `sweep slurm`,
/// `sweep report`, `sweep view`).
pub const STUDY_NAMES: &[Name] = &[
    file(LOCK_FILE, Role::Folder),
    file(MARKER, Role::Folder),
    folder(".parts", PARTS, Role::Result),
    file("runs.parquet", Role::Result),
    folder("runs", PART_FILES, Role::Result),
    file("trajectories.parquet", Role::Result),
    folder("trajectories", PART_FILES, Role::Result),
    file("sensitivity.parquet", Role::Result),
    file("summary.json", Role::Result),
    Name {
        pattern: "manifest.json",
        shape: Shape::File,
        role: Role::Result,
        check: Some(is_study_manifest),
    },
    file("view.html", Role::Result),
    file("pce.parquet", Role::Result),
    Name {
        pattern: "report",
        shape: Shape::Recorded(REPORT_LEGACY),
        role: Role::Result,
        check: None,
    },
    folder("slurm", SLURM, Role::Job),
    Name {
        pattern: "shards",
        shape: Shape::Studies,
        role: Role::Job,
        check: None,
    },
];

/// `.fit/`: a calibration's journal and checkpoint while it runs (`fit::calibrate`).
const FIT_WORK: &[Name] = &[
    file("calibration.toml", Role::Result),
    file("evaluations.jsonl", Role::Result),
    file("checkpoint.bin", Role::Result),
];

/// Every name in a calibration's output folder (`fit`).
pub const CALIBRATION_NAMES: &[Name] = &[
    file(LOCK_FILE, Role::Folder),
    file(MARKER, Role::Folder),
    folder(".fit", FIT_WORK, Role::Result),
    file("evaluations.parquet", Role::Result),
    file("best.toml", Role::Result),
    file("fit.json", Role::Result),
    file("posterior.parquet", Role::Result),
    file("posterior-corner.png", Role::Result),
    file("posterior-corner.svg", Role::Result),
];

/// Whether `name` matches `pattern` (`*`: any text, `#`: one or more ASCII digits).
fn glob(pattern: &str, name: &str) -> bool {
    match pattern.chars().next() {
        None => name.is_empty(),
        Some('*') => (0..=name.len())
            .filter(|&i| name.is_char_boundary(i))
            .any(|i| glob(&pattern[1..], &name[i..])),
        Some('#') => {
            let digits = name.bytes().take_while(u8::is_ascii_digit).count();
            (1..=digits).any(|i| glob(&pattern[1..], &name[i..]))
        }
        Some(c) => name
            .strip_prefix(c)
            .is_some_and(|rest| glob(&pattern[c.len_utf8()..], rest)),
    }
}

/// `<base>.<pid><suffix>` -> `base`.
fn strip_pid<'a>(name: &'a str, suffix: &str) -> Option<&'a str> {
    let (base, pid) = name.strip_suffix(suffix)?.rsplit_once('.')?;
    (!pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())).then_some(base)
}

impl Name {
    /// Whether an entry called `name` (a folder or not) is this one or one of its
    /// temporaries.
    fn covers(&self, name: &str, is_dir: bool) -> bool {
        let p = self.pattern;
        match (self.shape, is_dir) {
            (Shape::File, false) => {
                glob(p, name)
                    // output::temporary_path: NAME.<pid>.tmp
                    || strip_pid(name, ".tmp").is_some_and(|base| glob(p, base))
                    // report::files::temporary_sibling: .STEM.<pid>.tmp.EXT
                    || name.strip_prefix('.').is_some_and(|rest| {
                        rest.rsplit_once(".tmp.").is_some_and(|(stem_pid, ext)| {
                            strip_pid(&format!("{stem_pid}.tmp"), ".tmp")
                                .is_some_and(|stem| glob(p, &format!("{stem}.{ext}")))
                        })
                    })
            }
            (Shape::File, true) => false,
            (_, false) => false,
            (_, true) => {
                // dataset::TableWriter and report::files::Staging build aside as
                // .NAME.<pid>.tmp, Staging and runner::remove_parts set the old one aside
                // as .NAME.<pid>.old (.parts.<pid>.old).
                let aside = |n: &str| {
                    [".tmp", ".old"]
                        .iter()
                        .any(|s| strip_pid(n, s).is_some_and(|base| glob(p, base)))
                };
                glob(p, name) || aside(name) || name.strip_prefix('.').is_some_and(aside)
            }
        }
    }
}

/// Whether the entry at `path` is a folder (not following a symlink), or `None` for a
/// symlink (the tools never write one, so it is never theirs).
fn entry_kind(path: &Path) -> Option<bool> {
    let t = std::fs::symlink_metadata(path).ok()?.file_type();
    if t.is_symlink() {
        None
    } else {
        Some(t.is_dir())
    }
}

/// The entries of `dir` as (name, path), sorted by name; an unreadable folder gives its
/// error.
fn entries(dir: &Path) -> std::io::Result<Vec<(String, std::path::PathBuf)>> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        out.push((e.file_name().to_string_lossy().into_owned(), e.path()));
    }
    out.sort();
    Ok(out)
}

/// What a scan found: the tools' files and everything else, relative to the folder
/// scanned (`/`-separated; foreign folders with a trailing `/`).
#[derive(Debug, Default)]
struct Found {
    ours: Vec<String>,
    foreign: Vec<String>,
}

/// Sorts the entries of `dir` (recursively into the tools' folders) into `found` by
/// `names`, under `prefix`.
fn scan(dir: &Path, prefix: &str, names: &[Name], found: &mut Found) {
    let listed = match entries(dir) {
        Ok(l) => l,
        Err(e) => {
            found
                .foreign
                .push(format!("{prefix} (cannot be read: {e})"));
            return;
        }
    };
    for (name, path) in listed {
        let shown = format!("{prefix}{name}");
        let Some(is_dir) = entry_kind(&path) else {
            found.foreign.push(format!("{shown} (a symbolic link)"));
            continue;
        };
        let Some(known) = names.iter().find(|n| n.covers(&name, is_dir)) else {
            found
                .foreign
                .push(format!("{shown}{}", if is_dir { "/" } else { "" }));
            continue;
        };
        if known.check.is_some_and(|check| !check(&path)) {
            found
                .foreign
                .push(format!("{shown} (not one chutesweep wrote)"));
            continue;
        }
        match known.shape {
            Shape::File => found.ours.push(shown),
            Shape::Folder(inside) => scan(&path, &format!("{shown}/"), inside, found),
            Shape::Recorded(legacy) => {
                let inner = report_scan(&path, legacy);
                let under = |f: String| format!("{shown}/{f}");
                found.ours.extend(inner.ours.into_iter().map(under));
                found.foreign.extend(inner.foreign.into_iter().map(under));
            }
            Shape::Studies => scan_studies(&path, &format!("{shown}/"), found),
        }
    }
}

/// `shards/`: numbered study folders, each holding only a study's names.
fn scan_studies(dir: &Path, prefix: &str, found: &mut Found) {
    match entries(dir) {
        Ok(listed) => {
            for (name, path) in listed {
                let numbered = !name.is_empty() && name.bytes().all(|b| b.is_ascii_digit());
                if numbered && entry_kind(&path) == Some(true) {
                    scan(&path, &format!("{prefix}{name}/"), STUDY_NAMES, found);
                } else {
                    found.foreign.push(format!("{prefix}{name}"));
                }
            }
        }
        Err(e) => found
            .foreign
            .push(format!("{prefix} (cannot be read: {e})")),
    }
}

/// Every entry of `dir` that `names` does not cover (recursively into the tools' folders,
/// into `report/` by its marker), relative to `dir`; empty when the folder holds only the
/// tools' files.
pub fn foreign_entries(dir: &Path, names: &[Name]) -> Vec<String> {
    let mut found = Found::default();
    scan(dir, "", names, &mut found);
    found.foreign
}

/// The top-level entries of `dir` with role `role` under `names` (for `sweep merge
/// --force`, which removes results and keeps a cluster job's files).
pub fn entries_with_role(dir: &Path, names: &[Name], role: Role) -> Vec<std::path::PathBuf> {
    entries(dir)
        .unwrap_or_default()
        .into_iter()
        .filter(|(name, path)| {
            entry_kind(path).is_some_and(|is_dir| {
                names
                    .iter()
                    .find(|n| n.covers(name, is_dir))
                    .is_some_and(|n| n.role == role)
            })
        })
        .map(|(_, path)| path)
        .collect()
}

/// A list of entries for a message: up to five, then how many more.
pub fn shown(entries: &[String]) -> String {
    let mut text = entries
        .iter()
        .take(5)
        .map(String::as_str)
        .collect::<Vec<_>>()
        .join(", ");
    if entries.len() > 5 {
        text += &format!(" and {} more", entries.len() - 5);
    }
    text
}

/// The files of `report/` that the report wrote and everything else in it, both relative to
/// it (`/`-separated; foreign folders with a trailing `/`): with its marker, the files it
/// lists (and the marker); without one (a report of a chutesweep before the marker), the
/// names of [`REPORT_LEGACY`].
pub fn report_contents(dir: &Path) -> (Vec<String>, Vec<String>) {
    let found = report_scan(dir, REPORT_LEGACY);
    (found.ours, found.foreign)
}

fn report_scan(dir: &Path, legacy: &[Name]) -> Found {
    let mut found = Found::default();
    let Some(marker) = Marker::read(dir).filter(|m| m.kind == "report") else {
        scan(dir, "", legacy, &mut found);
        return found;
    };
    let listed = |rel: &str| marker.files.iter().any(|f| f == rel);
    let holds_listed = |rel: &str| {
        marker
            .files
            .iter()
            .any(|f| f.starts_with(&format!("{rel}/")))
    };
    let is_marker = |name: &str| name == MARKER || strip_pid(name, ".tmp") == Some(MARKER);
    let mut folders = vec![(dir.to_path_buf(), String::new())];
    while let Some((folder, prefix)) = folders.pop() {
        for (name, path) in entries(&folder).unwrap_or_default() {
            let rel = format!("{prefix}{name}");
            match entry_kind(&path) {
                Some(false) if prefix.is_empty() && is_marker(&name) => {}
                Some(false) if listed(&rel) => found.ours.push(rel),
                Some(true) if holds_listed(&rel) => folders.push((path, format!("{rel}/"))),
                Some(false) => found.foreign.push(rel),
                Some(true) => found.foreign.push(format!("{rel}/")),
                None => found.foreign.push(format!("{rel} (a symbolic link)")),
            }
        }
    }
    found.ours.sort();
    found.foreign.sort();
    found
}

/// Whether `path` is a `manifest.json` that `sweep` wrote (the tool, its version, the
/// study's text and SHA-256), not a web app's or another tool's.
pub fn is_study_manifest(path: &Path) -> bool {
    let Some(v) = read_json(path) else {
        return false;
    };
    v["tool"] == "chutesweep"
        && v["version"].is_string()
        && v["study"].is_string()
        && v["study_sha256"].as_str().is_some_and(is_sha256)
}

/// Whether `path` is a `.parts/state.json` that `sweep` wrote.
fn is_study_state(path: &Path) -> bool {
    read_json(path).is_some_and(|v| {
        v["study_sha256"].as_str().is_some_and(is_sha256)
            && v["shard_index"].is_u64()
            && v["shard_count"].is_u64()
    })
}

/// Whether `path` is a `fit.json` that `fit` wrote.
fn is_fit_report(path: &Path) -> bool {
    read_json(path).is_some_and(|v| {
        v["version"].is_string() && v["solver"].is_string() && v["termination"].is_string()
    })
}

fn read_json(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

fn is_sha256(s: &str) -> bool {
    s.len() == 64 && s.bytes().all(|b| b.is_ascii_hexdigit())
}

/// Whether an unmarked folder (written before the marker existed) shows it is a study's:
/// a `manifest.json` or `.parts/state.json` that `sweep` wrote, or the job script of `sweep
/// slurm`.
pub fn is_legacy_study(dir: &Path) -> bool {
    is_study_manifest(&dir.join("manifest.json"))
        || is_study_state(&dir.join(".parts").join("state.json"))
        || std::fs::read_to_string(dir.join("slurm").join("array.sbatch"))
            .is_ok_and(|t| t.starts_with("#!/bin/bash\n# Written by `sweep slurm` (chutesweep"))
}

/// Whether an unmarked folder shows it is a calibration's: a `fit.json` that `fit` wrote,
/// or the journal's copy of its calibration file.
pub fn is_legacy_calibration(dir: &Path) -> bool {
    is_fit_report(&dir.join("fit.json"))
        || std::fs::read_to_string(dir.join(".fit").join("calibration.toml"))
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .is_some_and(|t| t.contains_key("fit"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_and_temporaries() {
        assert!(glob("part-#.parquet", "part-000000000016.parquet"));
        assert!(!glob("part-#.parquet", "part-.parquet"));
        assert!(!glob("part-#.parquet", "part-x1.parquet"));
        assert!(glob("*.png", "fig04-fall-rate.png"));
        assert!(!glob("*.png", "fig04.png.bak"));
        let runs = file("runs.parquet", Role::Result);
        assert!(runs.covers("runs.parquet", false));
        assert!(runs.covers("runs.parquet.4711.tmp", false));
        assert!(!runs.covers("runs.parquet.tmp", false));
        assert!(!runs.covers("runs.parquet", true));
        assert!(!runs.covers("runs.parquet.old", false));
        let png = file("posterior-corner.png", Role::Result);
        assert!(png.covers(".posterior-corner.4711.tmp.png", false));
        assert!(!png.covers(".posterior-corner.tmp.png", false));
        assert!(!png.covers(".posterior-corner.4711.tmp.svg", false));
        let dataset = folder("runs", PART_FILES, Role::Result);
        assert!(dataset.covers("runs", true));
        assert!(dataset.covers(".runs.12.tmp", true));
        assert!(!dataset.covers("runs", false));
        assert!(!dataset.covers(".runs.tmp", true));
        let parts = folder(".parts", PARTS, Role::Result);
        assert!(parts.covers(".parts.99.old", true));
    }

    #[test]
    fn a_folder_of_the_tools_files_holds_nothing_foreign_and_anything_else_is_named() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path();
        for f in [
            ".chutesweep.lock",
            "runs.parquet",
            "summary.json",
            "summary.json.77.tmp",
            ".parts/state.json",
            ".parts/runs/part-000000000000.parquet",
            "trajectories/part-00000.parquet",
            "slurm/array.sbatch",
            "slurm/logs/4711_0.out",
        ] {
            std::fs::create_dir_all(d.join(f).parent().unwrap()).unwrap();
            std::fs::write(d.join(f), "x").unwrap();
        }
        assert_eq!(foreign_entries(d, STUDY_NAMES), Vec::<String>::new());
        // A web app's manifest.json is not ours, though named like ours.
        std::fs::write(d.join("manifest.json"), r#"{"name": "app", "icons": []}"#).unwrap();
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        std::fs::create_dir_all(d.join("analysis")).unwrap();
        std::fs::write(d.join("analysis/runs.parquet"), "mine").unwrap();
        std::fs::write(d.join("trajectories/mine.csv"), "mine").unwrap();
        std::fs::create_dir_all(d.join("shards/0")).unwrap();
        std::fs::write(d.join("shards/0/notes.md"), "mine").unwrap();
        std::fs::write(d.join("shards/README"), "mine").unwrap();
        std::os::unix::fs::symlink(d.join("notes.txt"), d.join("view.html")).unwrap();
        assert_eq!(
            foreign_entries(d, STUDY_NAMES),
            vec![
                "analysis/",
                "manifest.json (not one chutesweep wrote)",
                "notes.txt",
                "shards/0/notes.md",
                "shards/README",
                "trajectories/mine.csv",
                "view.html (a symbolic link)",
            ]
        );
        assert_eq!(shown(&vec!["a".to_string(); 7]), "a, a, a, a, a and 2 more");
        assert_eq!(
            entries_with_role(d, STUDY_NAMES, Role::Job),
            vec![d.join("shards"), d.join("slurm")]
        );
    }

    #[test]
    fn a_report_folder_is_the_reports_by_its_marker_or_by_its_legacy_names() {
        let tmp = tempfile::tempdir().unwrap();
        let r = tmp.path().join("report");
        for f in [
            "report.md",
            "figures/a.png",
            "figures/a.svg",
            "notes.md",
            "figures/mine.pdf",
        ] {
            std::fs::create_dir_all(r.join(f).parent().unwrap()).unwrap();
            std::fs::write(r.join(f), "x").unwrap();
        }
        // Written before the marker: its names.
        let (ours, foreign) = report_contents(&r);
        assert_eq!(ours, vec!["figures/a.png", "figures/a.svg", "report.md"]);
        assert_eq!(foreign, vec!["figures/mine.pdf", "notes.md"]);
        // With a marker: exactly what it lists.
        Marker::new("report", vec!["report.md".into(), "figures/a.svg".into()])
            .write(&r)
            .unwrap();
        std::fs::create_dir_all(r.join("extra")).unwrap();
        let (ours, foreign) = report_contents(&r);
        assert_eq!(ours, vec!["figures/a.svg", "report.md"]);
        assert_eq!(
            foreign,
            vec!["extra/", "figures/a.png", "figures/mine.pdf", "notes.md"]
        );
    }

    #[test]
    fn legacy_folders_are_known_by_the_contents_of_their_files() {
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path();
        assert!(!is_legacy_study(d));
        std::fs::write(d.join("manifest.json"), r#"{"name": "app"}"#).unwrap();
        assert!(!is_legacy_study(d));
        let sha = "a".repeat(64);
        std::fs::write(
            d.join("manifest.json"),
            format!(r#"{{"tool": "chutesweep", "version": "0.1.0", "study": "[study]", "study_sha256": "{sha}"}}"#),
        )
        .unwrap();
        assert!(is_legacy_study(d));
        assert!(!is_legacy_calibration(d));
        std::fs::create_dir_all(d.join(".fit")).unwrap();
        std::fs::write(d.join(".fit/calibration.toml"), "[fit]\nname = \"x\"\n").unwrap();
        assert!(is_legacy_calibration(d));
    }
}
