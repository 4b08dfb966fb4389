//! Writing the report's files so that none is ever seen half-written: each file goes to a
//! temporary sibling and is renamed; the whole `report/` folder is built beside the old one
//! and swapped in at the end, so a failed report leaves the previous one intact.

use std::path::{Path, PathBuf};
use sweep::error::{IoContext, Result};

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

    /// Replaces `target` with the staged folder.
    pub fn finish(mut self) -> Result<PathBuf> {
        let old = self
            .target
            .with_file_name(format!(".report.{}.old", std::process::id()));
        if self.target.exists() {
            std::fs::rename(&self.target, &old).on(&self.target, "replace")?;
        }
        std::fs::rename(&self.dir, &self.target).on(&self.target, "write")?;
        self.finished = true;
        if old.exists() {
            std::fs::remove_dir_all(&old).on(&old, "remove the old report")?;
        }
        Ok(self.target.clone())
    }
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
        s.finish().unwrap();
        assert_eq!(std::fs::read(target.join("report.md")).unwrap(), b"# new\n");
        assert!(!target.join("figures/stale.png").exists());
        let leftovers: Vec<_> = std::fs::read_dir(root.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(leftovers, vec![std::ffi::OsString::from("report")]);
    }
}
