//! One output folder, one writer: the new / `--resume` / `--force` rule that `sweep` and
//! `fit` apply to their output folder, and the lock that keeps a second process out of a
//! folder while one writes it.
//!
//! The lock is an OS advisory lock (`flock` on Unix, `LockFileEx` on Windows, through std's
//! `File::try_lock`) on `DIR/.chutesweep.lock`. The kernel releases it when the process ends,
//! however it ends, so a killed run never blocks its own `--resume`. A writer (`sweep`,
//! `fit`, `sweep merge --out`, `sweep report`) holds it exclusively for its whole run and
//! records who it is in the file (pid, host, command line, start time); a reader (`sweep
//! merge` of shard folders, `sweep report --with`) holds it shared. Nobody waits: a folder
//! that is in use is refused at once, naming the folder and the process that holds it.
//!
//! The lock file itself is never deleted or replaced (`--force` empties the folder around
//! it): were it removed, a process could lock the old file while another locks a new one, and
//! both would believe they own the folder.
//!
//! `--force` removes only what the tools wrote ([`crate::owned`]): the folder must be the
//! tool's (its marker `.chutesweep.json`, or, for a folder written before the marker
//! existed, a `manifest.json`, `fit.json` or `.parts/state.json` that the tools wrote) and
//! hold nothing else; otherwise it is refused whole, naming what else it holds, and nothing
//! is deleted. `sweep merge --out` follows the same rule ([`claim_merge_output`]), so a merge
//! never writes its manifest beside a user's files.

use crate::error::{Error, IoContext, Result};
use crate::owned::{self, Marker, Name, Role, MARKER};
use crate::study::InputError;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The lock file's name inside an output folder.
pub const LOCK_FILE: &str = owned::LOCK_FILE;

/// What a tool's output folder looks like, for the new / resume / force rule.
#[derive(Debug, Clone, Copy)]
pub struct Kind {
    /// What the folder holds, for messages ("chutesweep", "calibration").
    pub what: &'static str,
    /// What a run of the tool is called, for messages ("run", "calibration").
    pub run: &'static str,
    /// The work folder of a run in progress (`.parts`, `.fit`).
    pub work: &'static str,
    /// The file a finished run leaves (`manifest.json`, `fit.json`).
    pub finished: &'static str,
    /// What the folder's marker calls it ("study", "calibration").
    pub marker: &'static str,
    /// Every name the tools write in it.
    pub names: &'static [Name],
    /// Whether an unmarked folder (written before the marker existed) is one.
    pub is_legacy: fn(&Path) -> bool,
}

/// The output folder of `sweep STUDY`.
pub const STUDY: Kind = Kind {
    what: "chutesweep",
    run: "run",
    work: ".parts",
    finished: "manifest.json",
    marker: "study",
    names: owned::STUDY_NAMES,
    is_legacy: owned::is_legacy_study,
};

/// The output folder of `fit FILE`.
pub const CALIBRATION: Kind = Kind {
    what: "calibration",
    run: "calibration",
    work: ".fit",
    finished: "fit.json",
    marker: "calibration",
    names: owned::CALIBRATION_NAMES,
    is_legacy: owned::is_legacy_calibration,
};

/// What the command line asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intent {
    /// A new folder (or an empty one).
    New,
    /// Continue what is in the folder (`--resume`); an empty or missing folder starts afresh.
    Resume,
    /// Replace what is in the folder (`--force`).
    Force,
}

impl Intent {
    /// The intent of the `--resume` and `--force` flags (which clap keeps apart).
    pub fn of_flags(resume: bool, force: bool) -> Intent {
        if resume {
            Intent::Resume
        } else if force {
            Intent::Force
        } else {
            Intent::New
        }
    }
}

/// What the folder held when it was claimed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Found {
    /// Nothing (new, empty, or emptied by `--force`).
    Nothing,
    /// An earlier run's files, to resume (`--resume` only).
    Earlier,
}

/// Who holds a folder's lock: written into the lock file by each writer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Holder {
    /// Process id.
    pub pid: u32,
    /// Host name.
    pub host: String,
    /// The command line.
    pub command: String,
    /// When it took the lock (RFC 3339, UTC).
    pub started: String,
}

impl Holder {
    fn this_process() -> Holder {
        Holder {
            pid: std::process::id(),
            host: host_name(),
            command: std::env::args().collect::<Vec<_>>().join(" "),
            started: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
        }
    }
}

/// The machine's name, for the lock file (no std API; the kernel's file on Linux, the usual
/// variables elsewhere).
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .or_else(|| std::env::var("COMPUTERNAME").ok())
        .unwrap_or_else(|| "unknown host".into())
}

/// A held folder lock: released when dropped (or when the process ends).
#[derive(Debug)]
pub struct FolderLock {
    /// The folder.
    pub dir: PathBuf,
    // Kept open: the lock lives as long as this handle.
    _file: Option<File>,
}

/// A folder claimed for writing by [`claim`].
#[derive(Debug)]
pub struct Claimed {
    /// The lock, held until this is dropped.
    pub lock: FolderLock,
    /// What the folder held.
    pub found: Found,
}

fn busy_message(dir: &Path, exclusive_holder: bool, file: &mut File) -> String {
    let shown = dir.display();
    if !exclusive_holder {
        return format!(
            "{shown}: in use: another process is reading this folder (`sweep merge` of its shard, or `sweep report --with` it); try again when it has finished"
        );
    }
    let mut text = String::new();
    let _ = file.rewind();
    let _ = file.read_to_string(&mut text);
    match serde_json::from_str::<Holder>(&text) {
        Ok(h) => format!(
            "{shown}: in use by process {} on {} since {} (`{}`); wait for it to finish (a stopped run continues with --resume)",
            h.pid, h.host, h.started, h.command
        ),
        Err(_) => format!(
            "{shown}: in use by another process (it has not yet written its name into {LOCK_FILE}); wait for it to finish"
        ),
    }
}

/// Whether a `try_lock` error means "locks are not supported here" rather than a real fault.
fn unsupported(e: &std::io::Error) -> bool {
    matches!(e.kind(), std::io::ErrorKind::Unsupported)
        // ENOLCK (an NFS mount without its lock daemon), ENOSYS, EOPNOTSUPP (Lustre without
        // `-o flock`): Linux numbers; elsewhere `Unsupported` covers it.
        || matches!(e.raw_os_error(), Some(37 | 38 | 95))
}

fn warn_unlocked(dir: &Path, e: &std::io::Error) {
    crate::errln!(
        "warning: {}: this file system does not support file locks ({e}); nothing keeps a second process from writing this folder at the same time",
        dir.display()
    );
}

/// Locks `path` (the lock file, created if `create`) exclusively or shared, without waiting.
/// `Ok(None)`: the file system has no locks (warned). A folder in use is [`Error::Busy`].
fn lock_file(dir: &Path, create: bool, exclusive: bool) -> Result<Option<File>> {
    let path = dir.join(LOCK_FILE);
    let mut options = OpenOptions::new();
    options.read(true);
    if create {
        options.write(true).create(true).truncate(false);
    } else if exclusive {
        options.write(true);
    }
    let mut file = options.open(&path).on(&path, "open")?;
    let attempt = if exclusive {
        file.try_lock()
    } else {
        file.try_lock_shared()
    };
    match attempt {
        Ok(()) => Ok(Some(file)),
        Err(TryLockError::WouldBlock) => {
            // Shared succeeds when only readers hold it: then say so, not "a writer".
            let writer_holds = File::open(&path)
                .map(|probe| matches!(probe.try_lock_shared(), Err(TryLockError::WouldBlock)))
                .unwrap_or(true);
            Err(Error::Busy(busy_message(dir, writer_holds, &mut file)))
        }
        Err(TryLockError::Error(e)) if unsupported(&e) => {
            warn_unlocked(dir, &e);
            Ok(None)
        }
        Err(TryLockError::Error(e)) => Err(Error::io("lock", &path, e)),
    }
}

/// Records this process in a lock file it holds exclusively.
fn record_holder(file: &mut File) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(&Holder::this_process()).unwrap_or_default() + "\n";
    file.set_len(0)?;
    file.rewind()?;
    file.write_all(text.as_bytes())?;
    file.flush()
}

/// The entries of `dir` other than the lock file and the marker.
fn contents(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).on(dir, "read")?;
    let mut out = Vec::new();
    for entry in entries {
        let entry = entry.on(dir, "read")?;
        if entry.file_name() != LOCK_FILE && entry.file_name() != MARKER {
            out.push(entry.path());
        }
    }
    Ok(out)
}

/// Whether `dir` holds nothing but its lock file and marker (and a temporary of the marker
/// that a kill while it was written left).
fn holds_nothing(dir: &Path) -> Result<bool> {
    Ok(contents(dir)?.iter().all(|p| {
        p.file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_prefix(MARKER))
            .is_some_and(|rest| rest.ends_with(".tmp") && p.is_file())
    }))
}

/// Whose a folder is, by its marker or (written before the marker existed) its files.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Owner {
    /// Its marker says it is a `kind` folder.
    Marked,
    /// No marker, but a manifest (or state, or fit report) that the tools wrote.
    Legacy,
    /// Its marker says it is another kind's ("calibration" for a study).
    OtherKind(String),
    /// Nothing says it is the tools'.
    Unknown,
}

fn owner(dir: &Path, kind: &Kind) -> Owner {
    match Marker::read(dir) {
        Some(m) if m.kind == kind.marker => Owner::Marked,
        Some(m) => Owner::OtherKind(m.kind),
        None if (kind.is_legacy)(dir) => Owner::Legacy,
        None => Owner::Unknown,
    }
}

/// Whether `dir` is a `kind` folder: marked, or written before the marker by the tools, or
/// holding only the tools' names around its work folder (a run killed before it wrote
/// anything else). A file merely named like the tools' (`manifest.json`) does not count.
fn is_ours(dir: &Path, kind: &Kind) -> bool {
    match owner(dir, kind) {
        Owner::Marked | Owner::Legacy => true,
        Owner::OtherKind(_) => false,
        Owner::Unknown => {
            dir.join(kind.work).is_dir() && owned::foreign_entries(dir, kind.names).is_empty()
        }
    }
}

/// The refusal of `--force` (or `sweep merge --force`, `sweep slurm`) on a folder that is
/// not `kind`'s or holds anything the tools did not write; `None` when it may go ahead.
fn force_refusal(dir: &Path, kind: &Kind, flag: &str, refusing: &str) -> Option<String> {
    let shown = dir.display();
    let (marker, what) = (MARKER, kind.what);
    match owner(dir, kind) {
        Owner::Marked | Owner::Legacy => {}
        Owner::OtherKind(other) => {
            return Some(format!(
                "{shown}: {flag}: the folder holds a {other} output, not a {what} one; {refusing} it"
            ))
        }
        Owner::Unknown => {
            return Some(format!(
                "{shown}: {flag}: the folder is not a {what} output (no {marker}, and no {} or {} that chutesweep wrote); {refusing} it",
                kind.finished, kind.work
            ))
        }
    }
    let foreign = owned::foreign_entries(dir, kind.names);
    (!foreign.is_empty()).then(|| {
        format!(
            "{shown}: {flag}: {refusing} the folder: it holds {} chutesweep did not write: {}; move them out (or choose another folder) and try again",
            if foreign.len() == 1 { "an entry" } else { "entries" },
            owned::shown(&foreign)
        )
    })
}

/// Checks the new / resume / force rule against what `dir` holds now; `Ok(true)` when the
/// folder holds something to keep (resume) or to remove (force).
fn check_rule(dir: &Path, intent: Intent, kind: &Kind) -> Result<bool> {
    if !dir.exists() {
        return Ok(false);
    }
    if !dir.is_dir() {
        return Err(InputError::new(format!(
            "{}: the output path exists and is not a folder",
            dir.display()
        ))
        .into());
    }
    if holds_nothing(dir)? {
        return Ok(false);
    }
    match intent {
        Intent::New if is_ours(dir, kind) => Err(InputError::new(format!(
            "{}: the output folder exists; use --resume to continue it or --force to replace it",
            dir.display()
        ))
        .into()),
        Intent::New => Err(InputError::new(format!(
            "{}: the output folder exists and is not a {} output (it holds {}); choose another --out",
            dir.display(),
            kind.what,
            owned::shown(&owned::foreign_entries(dir, kind.names))
        ))
        .into()),
        Intent::Force => match force_refusal(dir, kind, "--force", "refusing to delete") {
            Some(why) => Err(InputError::new(why).into()),
            None => Ok(true),
        },
        // Resuming deletes nothing of the user's: a folder of the tools' own names with
        // its work folder is resumed even without a marker (a kill before anything else).
        Intent::Resume if is_ours(dir, kind) => Ok(true),
        Intent::Resume => Err(InputError::new(format!(
            "{}: --resume: no interrupted {} here (no {} or {})",
            dir.display(),
            kind.run,
            kind.work,
            kind.finished
        ))
        .into()),
    }
}

/// Marks `dir` as a `kind` folder (when it is not already).
fn mark(dir: &Path, kind: &Kind) -> Result<()> {
    if Marker::read(dir).is_some_and(|m| m.kind == kind.marker) {
        return Ok(());
    }
    Marker::new(kind.marker, Vec::new()).write(dir)
}

/// Removes `entries` (files or folders, never following a symlink).
fn remove_all(entries: &[PathBuf]) -> Result<()> {
    for entry in entries {
        let removed = if entry.is_dir() && !entry.is_symlink() {
            std::fs::remove_dir_all(entry)
        } else {
            std::fs::remove_file(entry)
        };
        removed.on(entry, "remove")?;
    }
    Ok(())
}

/// Claims `dir` as the output folder of one run: applies the new / resume / force rule,
/// takes the folder's lock for as long as the result lives, and with `--force` empties the
/// folder (all but the lock file and the marker; every entry checked to be the tools' own
/// first). Nothing is created or removed when the rule refuses; a folder another process
/// holds is refused at once ([`Error::Busy`], exit 2). The folder is marked as `kind`'s.
///
/// With [`Found::Earlier`] the caller checks that what it found is its own to resume.
pub fn claim(dir: &Path, intent: Intent, kind: &Kind) -> Result<Claimed> {
    // Refuse what the rule refuses before creating anything (a foreign folder must not get a
    // lock file); a lock file already there is taken first, so a folder in use is reported
    // as in use rather than as "exists".
    if !dir.join(LOCK_FILE).is_file() {
        check_rule(dir, intent, kind)?;
    }
    std::fs::create_dir_all(dir).on(dir, "create")?;
    let mut file = lock_file(dir, true, true)?;
    // Under the lock, the folder can no longer change under us: decide for real.
    let something = check_rule(dir, intent, kind)?;
    if let Some(f) = file.as_mut() {
        record_holder(f).on(&dir.join(LOCK_FILE), "write")?;
    }
    let found = match (intent, something) {
        (Intent::Force, true) => {
            remove_all(&contents(dir)?)?;
            Found::Nothing
        }
        (Intent::Resume, true) => Found::Earlier,
        _ => Found::Nothing,
    };
    mark(dir, kind)?;
    Ok(Claimed {
        lock: FolderLock {
            dir: dir.to_path_buf(),
            _file: file,
        },
        found,
    })
}

/// How [`lock_existing`] holds a folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// Shared with other readers: nobody may write the folder meanwhile.
    Read,
    /// Alone: the caller writes into the folder (`sweep report` writes `DIR/report/`).
    Write,
}

/// Locks an existing output folder of `kind` for reading or for writing into it, without
/// the new / resume / force rule. A missing folder, or one that is not a `kind` output, is
/// left alone (`Ok(None)`; the caller's own checks say what is wrong with it), so no lock
/// file is ever created in a folder that is not ours.
pub fn lock_existing(dir: &Path, access: Access, kind: &Kind) -> Result<Option<FolderLock>> {
    if !dir.is_dir() || !(is_ours(dir, kind) || dir.join(LOCK_FILE).is_file()) {
        return Ok(None);
    }
    let exclusive = access == Access::Write;
    // A finished folder on a read-only file system cannot be written by anyone: read it
    // without a lock file if none can be created.
    let created = lock_file(dir, true, exclusive);
    let file = match created {
        Err(e) if !exclusive && !dir.join(LOCK_FILE).is_file() && !matches!(e, Error::Busy(_)) => {
            return Ok(Some(FolderLock {
                dir: dir.to_path_buf(),
                _file: None,
            }));
        }
        Err(e) if !exclusive && !matches!(e, Error::Busy(_)) => lock_file(dir, false, false)?,
        other => other?,
    };
    let mut file = file;
    if exclusive {
        if let Some(f) = file.as_mut() {
            record_holder(f).on(&dir.join(LOCK_FILE), "write")?;
        }
    }
    Ok(Some(FolderLock {
        dir: dir.to_path_buf(),
        _file: file,
    }))
}

/// The output folder of `sweep merge --out`, claimed by [`claim_merge_output`].
#[derive(Debug)]
pub struct MergeOutput {
    /// The lock, held until this is dropped.
    pub lock: FolderLock,
    /// Whether the merge created the folder (so a failed merge removes it again).
    pub created: bool,
}

/// The rule of `sweep merge --out DIR`: DIR is new, empty or a study folder; a study folder
/// holding results (tables, summary, report, ...) needs `--force`, which removes them and
/// keeps a cluster job's files (`slurm/`, `shards/`: its inputs), and is refused when the
/// folder holds anything the tools did not write. A folder of other files is refused, so no
/// merge writes its manifest beside them.
fn check_merge_rule(dir: &Path, force: bool) -> Result<Vec<PathBuf>> {
    if !dir.exists() || holds_nothing(dir)? {
        return Ok(Vec::new());
    }
    if !dir.is_dir() {
        return Err(Error::input(format!(
            "{}: the output path exists and is not a folder",
            dir.display()
        )));
    }
    if let Owner::OtherKind(other) = owner(dir, &STUDY) {
        return Err(Error::input(format!(
            "{}: --out: the folder holds a {other} output, not a study's; merge into another folder",
            dir.display()
        )));
    }
    if !is_ours(dir, &STUDY) {
        return Err(Error::input(format!(
            "{}: --out: the folder holds files chutesweep did not write ({}); merge into a new or empty folder, or one of chutesweep's",
            dir.display(),
            owned::shown(&owned::foreign_entries(dir, STUDY.names))
        )));
    }
    let results = owned::entries_with_role(dir, STUDY.names, Role::Result);
    if !force {
        if results.is_empty() {
            return Ok(Vec::new());
        }
        let names: Vec<String> = results
            .iter()
            .map(|p| {
                p.file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        return Err(Error::input(format!(
            "{}: holds merged tables already (runs.parquet or runs/) or other results ({}); use --force to replace them",
            dir.display(),
            owned::shown(&names)
        )));
    }
    if let Some(why) = force_refusal(dir, &STUDY, "--force", "refusing to delete") {
        return Err(Error::input(why));
    }
    Ok(results)
}

/// Locks `dir` for `sweep merge --out`, creating it if missing, under the rule of
/// `check_merge_rule` (checked before anything is created, and again under the lock);
/// with `force`, the earlier results are removed. The folder is marked as a study's.
pub fn claim_merge_output(dir: &Path, force: bool) -> Result<MergeOutput> {
    if dir.exists() && !dir.is_dir() {
        return Err(InputError::new(format!(
            "{}: the output path exists and is not a folder",
            dir.display()
        ))
        .into());
    }
    if !dir.join(LOCK_FILE).is_file() {
        check_merge_rule(dir, force)?;
    }
    let created = !dir.exists();
    std::fs::create_dir_all(dir).on(dir, "create")?;
    let mut file = lock_file(dir, true, true)?;
    let claimed = (|| {
        let results = check_merge_rule(dir, force)?;
        if let Some(f) = file.as_mut() {
            record_holder(f).on(&dir.join(LOCK_FILE), "write")?;
        }
        remove_all(&results)?;
        mark(dir, &STUDY)
    })();
    let lock = FolderLock {
        dir: dir.to_path_buf(),
        _file: file,
    };
    match claimed {
        Ok(()) => Ok(MergeOutput { lock, created }),
        Err(e) => {
            if created {
                abandon(lock);
            }
            Err(e)
        }
    }
}

/// Removes a folder this process created and holds, after what it was for failed: only the
/// tools' own files can be in it.
pub fn abandon(lock: FolderLock) {
    let dir = lock.dir.clone();
    if owned::foreign_entries(&dir, STUDY.names).is_empty() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    drop(lock);
}

/// Checks that `dir` may hold a `sweep slurm` job (new, empty, or a study folder holding
/// only the tools' files: its merge job runs `sweep merge --force` into it), without writing.
pub fn check_job_folder(dir: &Path) -> std::result::Result<(), InputError> {
    if !dir.is_dir() || holds_nothing(dir).unwrap_or(true) {
        return Ok(());
    }
    match force_refusal(dir, &STUDY, "sweep slurm", "refusing") {
        Some(why) => Err(InputError::new(format!(
            "{why} (the job's merge runs `sweep merge --force` into it)"
        ))),
        None => Ok(()),
    }
}

/// Marks `dir` (created if missing) as a study folder: `sweep slurm`, before it writes
/// the job's files.
pub fn mark_study_folder(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).on(dir, "create")?;
    mark(dir, &STUDY)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The message of an error the user must fix (exit code 2).
    fn message(e: Error) -> String {
        assert!(e.is_users(), "{} is the user's to fix", e.chain());
        e.to_string()
    }

    /// A `manifest.json` as `sweep` writes it (the fields the ownership test reads).
    const MANIFEST: &str = r#"{"tool": "chutesweep", "version": "0.1.0", "study": "[study]\nname = \"x\"\n", "study_sha256": "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef"}"#;

    fn write(dir: &Path, files: &[&str]) {
        for f in files {
            let path = dir.join(f);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(
                &path,
                if f.ends_with("manifest.json") {
                    MANIFEST
                } else {
                    "x"
                },
            )
            .unwrap();
        }
    }

    /// Every entry under `dir`, relative, sorted.
    fn tree(dir: &Path) -> Vec<String> {
        let mut out = Vec::new();
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                let p = e.path();
                out.push(p.strip_prefix(dir).unwrap().display().to_string());
                if p.is_dir() && !p.is_symlink() {
                    stack.push(p);
                }
            }
        }
        out.sort();
        out
    }

    #[test]
    fn a_held_folder_is_refused_with_its_holder_and_free_again_once_released() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        let first = claim(&dir, Intent::New, &STUDY).unwrap();
        assert_eq!(first.found, Found::Nothing);
        std::fs::create_dir_all(dir.join(".parts")).unwrap();
        for intent in [Intent::New, Intent::Resume, Intent::Force] {
            let m = message(claim(&dir, intent, &STUDY).unwrap_err());
            assert!(m.contains("in use by process"), "{m}");
            assert!(m.contains(&std::process::id().to_string()), "{m}");
            assert!(m.contains(&dir.display().to_string()), "{m}");
        }
        let m = message(lock_existing(&dir, Access::Read, &STUDY).unwrap_err());
        assert!(m.contains("in use by process"), "{m}");
        drop(first);
        let again = claim(&dir, Intent::Resume, &STUDY).unwrap();
        assert_eq!(again.found, Found::Earlier);
    }

    #[test]
    fn readers_share_and_keep_writers_out() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        drop(claim(&dir, Intent::New, &STUDY).unwrap());
        std::fs::write(dir.join("manifest.json"), MANIFEST).unwrap();
        let a = lock_existing(&dir, Access::Read, &STUDY).unwrap().unwrap();
        let b = lock_existing(&dir, Access::Read, &STUDY).unwrap().unwrap();
        let m = message(claim(&dir, Intent::Force, &STUDY).unwrap_err());
        assert!(m.contains("another process is reading"), "{m}");
        let m = message(lock_existing(&dir, Access::Write, &STUDY).unwrap_err());
        assert!(m.contains("another process is reading"), "{m}");
        drop((a, b));
        assert!(lock_existing(&dir, Access::Write, &STUDY)
            .unwrap()
            .is_some());
    }

    #[test]
    fn force_empties_the_folder_but_keeps_the_lock_file() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("out");
        drop(claim(&dir, Intent::New, &STUDY).unwrap());
        let inode = |p: &Path| {
            use std::os::unix::fs::MetadataExt;
            std::fs::metadata(p).unwrap().ino()
        };
        let before = inode(&dir.join(LOCK_FILE));
        std::fs::create_dir_all(dir.join(".parts/runs")).unwrap();
        write(&dir, &["manifest.json", "runs.parquet"]);
        let claimed = claim(&dir, Intent::Force, &STUDY).unwrap();
        assert_eq!(claimed.found, Found::Nothing);
        // The lock file and the marker that says the folder is the tools'.
        assert_eq!(tree(&dir), vec![MARKER, LOCK_FILE]);
        assert_eq!(
            inode(&dir.join(LOCK_FILE)),
            before,
            "the lock file was replaced"
        );
        let holder: Holder =
            serde_json::from_str(&std::fs::read_to_string(dir.join(LOCK_FILE)).unwrap()).unwrap();
        assert_eq!(holder.pid, std::process::id());
    }

    #[test]
    fn the_rule_refuses_before_touching_anything() {
        let root = tempfile::tempdir().unwrap();
        let foreign = root.path().join("documents");
        std::fs::create_dir_all(&foreign).unwrap();
        std::fs::write(foreign.join("thesis.tex"), "x").unwrap();
        for (intent, expected) in [
            // --force would refuse it: not suggested.
            (
                Intent::New,
                "exists and is not a chutesweep output (it holds thesis.tex); choose another --out",
            ),
            (Intent::Force, "refusing to delete it"),
            (Intent::Resume, "no interrupted run here"),
        ] {
            let m = message(claim(&foreign, intent, &STUDY).unwrap_err());
            assert!(m.contains(expected), "{m}");
        }
        assert!(
            !foreign.join(LOCK_FILE).exists(),
            "a lock file in a foreign folder"
        );
        assert_eq!(tree(&foreign), vec!["thesis.tex"], "nothing created");
        assert!(lock_existing(&foreign, Access::Write, &STUDY)
            .unwrap()
            .is_none());
        assert!(!foreign.join(LOCK_FILE).exists());
        let file = root.path().join("file");
        std::fs::write(&file, "x").unwrap();
        let m = message(claim(&file, Intent::New, &CALIBRATION).unwrap_err());
        assert!(m.contains("is not a folder"), "{m}");
        // An empty folder, or one holding only a lock file, is new.
        let empty = root.path().join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        drop(claim(&empty, Intent::New, &CALIBRATION).unwrap());
        assert_eq!(
            claim(&empty, Intent::Resume, &CALIBRATION).unwrap().found,
            Found::Nothing
        );
    }

    /// `--force` removes only what the tools wrote: a folder holding anything else is
    /// refused whole, naming up to five of its other entries, and nothing is deleted.
    #[test]
    fn force_refuses_a_folder_holding_anything_the_tools_did_not_write() {
        let root = tempfile::tempdir().unwrap();
        let ours = [
            "manifest.json",
            "runs.parquet",
            "summary.json",
            "report/report.md",
        ];
        for (what, extra, named) in [
            ("a user's notes", vec!["notes.txt"], "notes.txt"),
            ("an analysis folder", vec!["analysis/fit.py"], "analysis/"),
            (
                "a file named like ours inside a folder of theirs",
                vec!["analysis/runs.parquet"],
                "analysis/",
            ),
            (
                "a note inside the report",
                vec!["report/notes.md"],
                "report/notes.md",
            ),
            (
                "a file inside a dataset folder",
                vec!["runs/part-00000.parquet", "runs/readme.txt"],
                "runs/readme.txt",
            ),
            (
                "seven files",
                vec!["a", "b", "c", "d", "e", "f", "g"],
                "a, b, c, d, e and 2 more",
            ),
        ] {
            let dir = root.path().join(what.replace(' ', "-"));
            drop(claim(&dir, Intent::New, &STUDY).unwrap());
            write(&dir, &ours);
            write(&dir, &extra);
            let before = tree(&dir);
            let m = message(claim(&dir, Intent::Force, &STUDY).unwrap_err());
            assert!(
                m.contains("--force: refusing to delete the folder"),
                "{what}: {m}"
            );
            assert!(m.contains(named), "{what}: {m}");
            assert_eq!(tree(&dir), before, "{what}: something was deleted");
        }
        // A symlink is never the tools', whatever its name (and what it points to stays).
        let dir = root.path().join("linked");
        drop(claim(&dir, Intent::New, &STUDY).unwrap());
        write(&dir, &ours);
        write(root.path(), &["precious/data.csv"]);
        std::os::unix::fs::symlink(root.path().join("precious"), dir.join("trajectories")).unwrap();
        let m = message(claim(&dir, Intent::Force, &STUDY).unwrap_err());
        assert!(m.contains("trajectories (a symbolic link)"), "{m}");
        assert!(root.path().join("precious/data.csv").is_file());
    }

    /// A folder is the tools' by its marker, or (written before the marker existed) by a
    /// manifest the tools wrote; a file merely named `manifest.json` does not make it so.
    #[test]
    fn a_folder_is_the_tools_by_its_marker_or_its_own_manifest() {
        let root = tempfile::tempdir().unwrap();
        // A web app's folder: its manifest.json is not ours.
        let app = root.path().join("app");
        std::fs::create_dir_all(&app).unwrap();
        std::fs::write(
            app.join("manifest.json"),
            r#"{"name": "My app", "start_url": "/"}"#,
        )
        .unwrap();
        std::fs::write(app.join("index.html"), "<html>").unwrap();
        for intent in [Intent::Force, Intent::Resume, Intent::New] {
            assert!(claim(&app, intent, &STUDY).is_err(), "{intent:?}");
        }
        let m = message(claim(&app, Intent::Force, &STUDY).unwrap_err());
        assert!(m.contains("is not a chutesweep output"), "{m}");
        assert_eq!(
            tree(&app),
            vec!["index.html", "manifest.json"],
            "nothing created or deleted"
        );
        // Alone, it still is not ours.
        std::fs::remove_file(app.join("index.html")).unwrap();
        assert!(claim(&app, Intent::Force, &STUDY).is_err());
        assert_eq!(tree(&app), vec!["manifest.json"]);
        // A folder written before the marker: its manifest is ours, so --force replaces it.
        let old = root.path().join("old");
        write(
            &old,
            &["manifest.json", "runs.parquet", ".parts/state.json"],
        );
        drop(claim(&old, Intent::Force, &STUDY).unwrap());
        assert_eq!(tree(&old), vec![MARKER, LOCK_FILE]);
        // A calibration's folder is not a study's, and the other way round.
        let cal = root.path().join("cal");
        drop(claim(&cal, Intent::New, &CALIBRATION).unwrap());
        write(&cal, &["fit.json", "best.toml", "evaluations.parquet"]);
        let m = message(claim(&cal, Intent::Force, &STUDY).unwrap_err());
        assert!(
            m.contains("holds a calibration output, not a chutesweep one"),
            "{m}"
        );
        write(
            &cal,
            &[
                "posterior.parquet",
                "posterior-corner.png",
                ".fit/evaluations.jsonl",
            ],
        );
        drop(claim(&cal, Intent::Force, &CALIBRATION).unwrap());
        assert_eq!(tree(&cal), vec![MARKER, LOCK_FILE]);
    }

    /// `sweep merge --out`: a folder of other files is refused (no manifest is written
    /// beside them); results need --force, which keeps a cluster job's scripts and shards.
    #[test]
    fn a_merge_output_is_new_empty_or_a_study_folder() {
        let root = tempfile::tempdir().unwrap();
        let mine = root.path().join("mine");
        write(&mine, &["thesis.tex"]);
        for force in [false, true] {
            let m = message(claim_merge_output(&mine, force).unwrap_err());
            assert!(
                m.contains("holds files chutesweep did not write (thesis.tex)"),
                "{m}"
            );
        }
        assert_eq!(tree(&mine), vec!["thesis.tex"]);
        let job = root.path().join("job");
        write(
            &job,
            &[
                "slurm/array.sbatch",
                "slurm/logs/1_0.out",
                "shards/0/manifest.json",
                "shards/0/runs.parquet",
            ],
        );
        mark_study_folder(&job).unwrap();
        let out = claim_merge_output(&job, false).unwrap();
        assert!(!out.created);
        drop(out);
        write(
            &job,
            &[
                "runs.parquet",
                "manifest.json",
                "summary.json",
                "report/report.md",
                "view.html",
            ],
        );
        let m = message(claim_merge_output(&job, false).unwrap_err());
        assert!(m.contains("use --force to replace them"), "{m}");
        drop(claim_merge_output(&job, true).unwrap());
        assert_eq!(
            tree(&job),
            vec![
                MARKER,
                LOCK_FILE,
                "shards",
                "shards/0",
                "shards/0/manifest.json",
                "shards/0/runs.parquet",
                "slurm",
                "slurm/array.sbatch",
                "slurm/logs",
                "slurm/logs/1_0.out",
            ]
        );
        write(&job, &["README"]);
        let m = message(claim_merge_output(&job, true).unwrap_err());
        assert!(m.contains("README"), "{m}");
        let m = check_job_folder(&job).unwrap_err().to_string();
        assert!(
            m.contains("README") && m.contains("sweep merge --force"),
            "{m}"
        );
        // A merge into a new folder creates it; abandoning it removes it.
        let fresh = root.path().join("fresh");
        let out = claim_merge_output(&fresh, false).unwrap();
        assert!(out.created);
        abandon(out.lock);
        assert!(!fresh.exists());
    }
}
