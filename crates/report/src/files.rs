//! Writing the report's files so that none is ever seen half-written: each file goes to a
//! temporary sibling and is renamed; the whole report is built beside `report/` and moved in
//! at the end, so a failed report leaves the previous one intact. Only what a report wrote
//! is replaced: `report/.chutesweep.json` lists the files the last report wrote (a report
//! folder written before that list existed counts the report's own names,
//! `sweep::owned::REPORT_LEGACY`); anything else there (a user's notes, their figures) is
//! kept and said.

use std::path::{Path, PathBuf};
use sweep::error::{IoContext, Result};
use sweep::owned::Marker;

/// A hidden temporary sibling of `path` that keeps the extension `ext` (the bitmap backend
/// chooses its encoder from it).
pub fn temporary_sibling(path: &Path, ext: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{stem}.{}.tmp.{ext}", std::process::id()))
}

/// Renames a finished temporary file to its final name.
pub fn commit(tmp: &Path, path: &Path) -> Result<()> {
    std::fs::rename(tmp, path).on(path, "write")
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    sweep::output::write_bytes_atomic(path, bytes)
}

/// A report folder being built: `DIR/.report.<pid>.tmp/`, swapped in as `DIR/report/` by
/// [`Staging::finish`]; dropped unfinished, it removes itself.
pub struct Staging {
    /// The folder being written.
    pub dir: PathBuf,
    target: PathBuf,
    finished: bool,
}

impl Staging {
    /// Starts building `target` (its parent must exist).
    pub fn new(target: &Path) -> Result<Staging> {
        let parent = target.parent().unwrap_or(Path::new("."));
        let name = target
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "report".into());
        let dir = parent.join(format!(".{name}.{}.tmp", std::process::id()));
        if dir.exists() {
            std::fs::remove_dir_all(&dir).on(&dir, "clear")?;
        }
        std::fs::create_dir_all(dir.join("figures")).on(&dir, "create")?;
        Ok(Staging {
            dir,
            target: target.to_path_buf(),
            finished: false,
        })
    }

    /// The figures folder inside the staging folder.
    pub fn figures(&self) -> PathBuf {
        self.dir.join("figures")
    }

    /// Moves the staged report into `target`: its files replace the previous report's,
    /// the previous report's files it does not write again are removed, and every other
    /// entry of `target` is kept. Returns `target` and what was kept (relative to it).
    pub fn finish(mut self) -> Result<(PathBuf, Vec<String>)> {
        let new_files = files_under(&self.dir, "");
        if !self.target.exists() {
            Marker::new("report", new_files).write(&self.dir)?;
            std::fs::rename(&self.dir, &self.target).on(&self.target, "write")?;
            self.finished = true;
            return Ok((self.target.clone(), Vec::new()));
        }
        let (old_files, kept) = sweep::owned::report_contents(&self.target);
        // First a list that covers both reports, so a kill while the files move leaves no
        // file of ours unlisted (the next report would take it for the user's).
        let mut both: Vec<String> = old_files.iter().chain(&new_files).cloned().collect();
        both.sort();
        both.dedup();
        Marker::new("report", both).write(&self.target)?;
        for rel in &new_files {
            let to = self.target.join(rel);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent).on(parent, "create")?;
            }
            std::fs::rename(self.dir.join(rel), &to).on(&to, "write")?;
        }
        for rel in old_files.iter().filter(|f| !new_files.contains(f)) {
            let stale = self.target.join(rel);
            match std::fs::remove_file(&stale) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(sweep::error::Error::io("remove", &stale, e))
                }
                _ => {}
            }
            // Its folder goes too once empty (a figures folder of an older layout).
            if let Some(parent) = stale.parent().filter(|p| *p != self.target) {
                let _ = std::fs::remove_dir(parent);
            }
        }
        Marker::new("report", new_files).write(&self.target)?;
        self.finished = true;
        let _ = std::fs::remove_dir_all(&self.dir);
        if let Ok(d) = std::fs::File::open(&self.target) {
            // Persist the renames; not every filesystem allows fsync on a folder.
            let _ = d.sync_all();
        }
        Ok((self.target.clone(), kept))
    }
}

/// The regular files under `dir`, relative to it, `/`-separated, sorted.
fn files_under(dir: &Path, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let rel = format!("{prefix}{name}");
        match e.file_type() {
            Ok(t) if t.is_dir() => out.extend(files_under(&e.path(), &format!("{rel}/"))),
            Ok(t) if t.is_file() => out.push(rel),
            _ => {}
        }
    }
    out.sort();
    out
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.finished {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staging_replaces_the_old_report_whole_or_not_at_all() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("report");
        std::fs::create_dir_all(target.join("figures")).unwrap();
        std::fs::write(target.join("figures/stale.png"), b"old").unwrap();
        // An abandoned build leaves the old report alone.
        {
            let s = Staging::new(&target).unwrap();
            write_atomic(&s.dir.join("report.md"), b"half").unwrap();
        }
        assert!(target.join("figures/stale.png").is_file());
        let s = Staging::new(&target).unwrap();
        write_atomic(&s.dir.join("report.md"), b"# new\n").unwrap();
        let (_, kept) = s.finish().unwrap();
        assert!(kept.is_empty(), "{kept:?}");
        assert_eq!(std::fs::read(target.join("report.md")).unwrap(), b"# new\n");
        assert!(!target.join("figures/stale.png").exists());
        let leftovers: Vec<_> = std::fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(leftovers, vec![std::ffi::OsString::from("report")]);
    }

    /// A report replaces only what a report wrote in `report/`: a user's notes, folders and
    /// figures beside it stay, whether the folder lists its files (marker) or was written
    /// before the list existed; what the last report wrote and this one does not is removed.
    #[test]
    fn a_report_keeps_what_it_did_not_write() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("report");
        let put = |rel: &str, text: &str| {
            let p = target.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        };
        let build = |files: &[&str]| {
            let s = Staging::new(&target).unwrap();
            for f in files {
                let p = s.dir.join(f);
                std::fs::create_dir_all(p.parent().unwrap()).unwrap();
                write_atomic(&p, format!("new {f}").as_bytes()).unwrap();
            }
            s.finish().unwrap().1
        };
        // A report written before the list: its own names are replaced or removed.
        put("report.md", "old");
        put("figures/old-only.png", "old");
        put("correlation.parquet", "old");
        put("notes.md", "mine");
        put("analysis/plot.py", "mine");
        put("figures/mine.pdf", "mine");
        let kept = build(&["report.md", "figures/a.png", "figures/a.svg"]);
        assert_eq!(kept, vec!["analysis/", "figures/mine.pdf", "notes.md"]);
        assert_eq!(
            std::fs::read_to_string(target.join("report.md")).unwrap(),
            "new report.md"
        );
        assert!(!target.join("figures/old-only.png").exists());
        assert!(!target.join("correlation.parquet").exists());
        for mine in ["notes.md", "analysis/plot.py", "figures/mine.pdf"] {
            assert_eq!(
                std::fs::read_to_string(target.join(mine)).unwrap(),
                "mine",
                "{mine}"
            );
        }
        // Now listed: a user's PNG beside the report's is kept, the report's stale one goes.
        put("figures/annotated.png", "mine");
        let kept = build(&["report.md", "figures/b.png"]);
        assert_eq!(
            kept,
            vec![
                "analysis/",
                "figures/annotated.png",
                "figures/mine.pdf",
                "notes.md"
            ]
        );
        assert!(!target.join("figures/a.png").exists() && !target.join("figures/a.svg").exists());
        assert!(target.join("figures/b.png").is_file());
        assert_eq!(
            std::fs::read_to_string(target.join("figures/annotated.png")).unwrap(),
            "mine"
        );
        let marker = Marker::read(&target).unwrap();
        assert_eq!(marker.files, vec!["figures/b.png", "report.md"]);
        let leftovers: Vec<_> = std::fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(leftovers, vec![std::ffi::OsString::from("report")]);
    }
}
