//! Faults: runs that go wrong become rows with their reason; an output folder
//! that is read-only or a disk that fills gives a clear error (exit 3), leaves every part
//! file already written readable and no half-written table under a final name, and
//! `--resume` afterwards completes to the same bytes as a clean run.
//!
//! The read-only and full-disk cases mount small tmpfs file systems, which needs root (as
//! in this project's CI container); elsewhere they print why they were skipped and pass.
//! The read-only case falls back to file permissions when not root.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// One row per way a run can fail in flight or as a sample, beside one that succeeds.
const FAILING_RUNS: &str = r#"
[study]
name = "faults"
sampler = "list"
metrics = ["t_end_s", "max_err_fps"]

[case]
model = "point-mass"
parachute = "parachutes/dgb.toml"
atmosphere = { model = "us1976" }
wind = { profile = "triangle", amplitude_fps = 100.0, period_ft = 20000.0, top_ft = 240000.0, bottom_ft = 150000.0 }
release = { altitude_ft = 240000.0, velocity = "given", velocity_fps = [0.0, 0.0, -300.0] }
stop = { altitude_ft = 200000.0 }

[[parameter]]
path = "stop.max_steps"
[[parameter]]
path = "stop.max_time_s"
[[parameter]]
path = "release.velocity_fps[0]"
[[parameter]]
path = "release.velocity_fps[2]"
[[parameter]]
path = "release.altitude_ft"
[[parameter]]
path = "output.interval_s"
[[parameter]]
path = "wind.period_ft"
"#;

/// (what the row does, its values in parameter order, a fragment of its error or None).
const ROWS: [(&str, [f64; 7], Option<&str>); 9] = [
    (
        "a good run",
        [2e6, 2e4, 0.0, -300.0, 240000.0, 1.0, 20000.0],
        None,
    ),
    (
        "a tiny step budget",
        [3.0, 2e4, 0.0, -300.0, 240000.0, 1.0, 20000.0],
        Some("step budget: 3 steps"),
    ),
    (
        "a tiny time limit",
        [2e6, 2.0, 0.0, -300.0, 240000.0, 1.0, 20000.0],
        Some("time limit"),
    ),
    // 1e300 ft/s squared overflows: the state becomes infinite, then NaN.
    (
        "an overflowing state",
        [2e6, 2e4, 1e300, -1e300, 240000.0, 1.0, 20000.0],
        Some("non-finite (NaN or infinity)"),
    ),
    // Thrown upward at 5000 ft/s, it coasts through the top of US 1976 (328,084 ft).
    (
        "a climb out of the atmosphere",
        [2e6, 2e4, 0.0, 5000.0, 240000.0, 1.0, 20000.0],
        Some("outside the atmosphere model's range"),
    ),
    (
        "a release above the atmosphere",
        [2e6, 2e4, 0.0, -300.0, 400000.0, 1.0, 20000.0],
        Some("invalid sample: case.release.altitude_ft"),
    ),
    // 1e-6 s samples of a 130-s descent would be 1.3e8 rows (23 GB): the run stops at 10^6.
    (
        "a sample interval too fine to keep",
        [2e6, 2e4, 0.0, -300.0, 240000.0, 1e-6, 20000.0],
        Some("sample budget"),
    ),
    // 1.8e11 wind kinks (1.4 TB of breakpoints) before the first step.
    (
        "a wind period too short for its band",
        [2e6, 2e4, 0.0, -300.0, 240000.0, 1.0, 1e-6],
        Some("invalid sample: case.wind.period_ft"),
    ),
    (
        "a fractional step budget",
        [2.5, 2e4, 0.0, -300.0, 240000.0, 1.0, 20000.0],
        Some("expected a whole number"),
    ),
];

fn failing_runs_study() -> String {
    let paths = [
        "stop.max_steps",
        "stop.max_time_s",
        "release.velocity_fps[0]",
        "release.velocity_fps[2]",
        "release.altitude_ft",
        "output.interval_s",
        "wind.period_ft",
    ];
    let mut text = FAILING_RUNS.to_string();
    for (what, values, _) in ROWS {
        text.push_str(&format!("# {what}\n[[row]]\n"));
        for (path, v) in paths.iter().zip(values) {
            text.push_str(&format!("\"{path}\" = {v:?}\n"));
        }
    }
    text
}

#[test]
fn every_kind_of_failed_run_is_a_row_with_its_reason() {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    write(&tmp.path().join("faults.toml"), &failing_runs_study());
    // The file itself is valid: the failures happen in the runs.
    let o = sweep(tmp.path(), &["validate", "faults.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    let started = Instant::now();
    let o = sweep(tmp.path(), &["faults.toml", "--out", "out", "--quiet"]);
    let took = started.elapsed();
    assert_eq!(
        o.status.code(),
        Some(1),
        "some runs failed: {}",
        describe(&o)
    );
    assert!(took < Duration::from_secs(60), "took {took:?}");
    let runs = read(&tmp.path().join("out/runs.parquet"));
    assert_eq!(runs.height(), ROWS.len());
    let status = runs.column("status").unwrap().str().unwrap();
    let error = runs.column("error").unwrap().str().unwrap();
    let t_end = runs.column("t_end_s").unwrap().f64().unwrap();
    for (i, (what, _, expect)) in ROWS.iter().enumerate() {
        let (s, e) = (status.get(i).unwrap(), error.get(i));
        eprintln!("{what}: {s}: {}", e.unwrap_or("-"));
        match expect {
            None => {
                assert_eq!(s, "ok", "{what}: {e:?}");
                assert!(t_end.get(i).is_some());
            }
            Some(fragment) => {
                assert_eq!(s, "failed", "{what}");
                let e = e.unwrap_or_else(|| panic!("{what}: no reason"));
                assert!(e.contains(fragment), "{what}: {e}");
                assert!(
                    t_end.get(i).is_none(),
                    "{what}: a failed run has no metrics"
                );
            }
        }
    }
    let manifest = std::fs::read_to_string(tmp.path().join("out/manifest.json")).unwrap();
    assert!(manifest.contains("\"failed\": 8"), "{manifest}");
}

/// A run whose state leaves the physical range (docs/reliability.md, "What a failed run
/// is") is a failed row with that reason, not an "ok" row with numbers of no descent (RK4
/// at 100 s on the hemisphere ended ok, motion steady, max_err_fps 1.9e220).
#[test]
fn a_run_that_leaves_the_physical_range_is_a_failed_row() {
    let study = concat!(
        r#"
[study]
name = "range"
sampler = "list"
metrics = ["t_end_s", "max_err_fps"]

"#,
        rigid_body_case!(),
        r#"integrator = { method = "rk4", step_s = 1.0 }

[[parameter]]
path = "integrator.step_s"
[[parameter]]
path = "model"

[[row]]
"integrator.step_s" = 1.0
model = "rigid-body"
[[row]]
"integrator.step_s" = 100.0
model = "rigid-body"
[[row]]
"integrator.step_s" = 5.0
model = "rigid-body"
[[row]]
"integrator.step_s" = 30.0
model = "point-mass"
[[row]]
"integrator.step_s" = 5.0
model = "point-mass"
"#
    );
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    write(&tmp.path().join("range.toml"), study);
    let o = sweep(tmp.path(), &["range.toml", "--out", "out", "--quiet"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "some runs failed: {}",
        describe(&o)
    );
    let runs = read(&tmp.path().join("out/runs.parquet"));
    let status: Vec<Option<&str>> = runs
        .column("status")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .collect();
    let error: Vec<Option<&str>> = runs
        .column("error")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .collect();
    let expected = [
        None,
        Some("speed through the air"),
        Some("speed through the air"),
        Some("ft below the stop altitude"),
        None,
    ];
    for (i, want) in expected.iter().enumerate() {
        match want {
            None => assert_eq!(status[i], Some("ok"), "row {i}: {:?}", error[i]),
            Some(fragment) => {
                assert_eq!(status[i], Some("failed"), "row {i}");
                let e = error[i].unwrap();
                assert!(
                    e.contains("left the physical range") && e.contains(fragment),
                    "row {i}: {e}"
                );
            }
        }
    }
    let max_err = runs.column("max_err_fps").unwrap().f64().unwrap();
    assert!(max_err.get(1).is_none(), "a failed run has no metrics");
    assert!(
        max_err.get(0).is_some_and(|e| e < 1e4),
        "{:?}",
        max_err.get(0)
    );
}

// ------------------------------------------------------------------------------------------
// Read-only folders and full disks
// ------------------------------------------------------------------------------------------

/// 600 point-mass runs with trajectories: ~15 MB of tables, written in several parts.
const STUDY: &str = concat!(
    r#"
[study]
name = "disk"
sampler = "random"
samples = 600
seed = 5
trajectories = true
metrics = ["t_end_s", "max_err_fps"]

"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "wind.amplitude_fps"
range = [30.0, 200.0]

[[parameter]]
path = "parachute.reference_diameter_ft"
range = [10.0, 15.0]
"#
);

fn workspace() -> tempfile::TempDir {
    workspace_with(&[("disk.toml", STUDY)])
}

/// The bytes of runs.parquet and trajectories.parquet.
type Tables = (Vec<u8>, Vec<u8>);

/// The tables of an uninterrupted run, and their total size in bytes.
fn reference() -> &'static (Tables, u64) {
    static REFERENCE: OnceLock<(Tables, u64)> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let tmp = workspace();
        let o = sweep(
            tmp.path(),
            &["disk.toml", "--out", "ref", "--quiet", "--threads", "2"],
        );
        assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
        let t = tables(&tmp.path().join("ref"));
        let size = (t.0.len() + t.1.len()) as u64;
        (t, size)
    })
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// A tmpfs mounted for one test, unmounted when dropped.
struct Tmpfs {
    dir: PathBuf,
}

impl Tmpfs {
    /// Mounts a tmpfs of `bytes` at `dir`; Err says why it could not.
    fn mount(dir: &Path, bytes: u64) -> Result<Tmpfs, String> {
        if !is_root() {
            return Err("mounting a tmpfs needs root".into());
        }
        std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
        let o = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={bytes}"), "tmpfs"])
            .arg(dir)
            .output()
            .map_err(|e| format!("cannot run mount: {e}"))?;
        if !o.status.success() {
            return Err(format!(
                "mount -t tmpfs failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            ));
        }
        Ok(Tmpfs {
            dir: dir.to_path_buf(),
        })
    }

    /// Remounts with new options (`ro`, `rw`, `size=...`).
    fn remount(&self, options: &str) {
        let o = Command::new("mount")
            .args(["-o", &format!("remount,{options}")])
            .arg(&self.dir)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "remount {options}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.dir).status();
    }
}

/// Files under `dir`, recursively.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// After a failed write: no finished study, no temporary file left (unless a killed process
/// left it mid-write: those are never read and go with `.parts`), every part file and any
/// final table readable; returns the number of parts.
fn check_what_survived(out: &Path, killed: bool) -> usize {
    assert!(
        !out.join("manifest.json").exists(),
        "the study cannot have finished"
    );
    let mut parts = 0;
    for f in files(out) {
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            killed || !name.ends_with(".tmp"),
            "temporary file left: {}",
            f.display()
        );
        if name.starts_with("part-") && name.ends_with(".parquet") {
            assert!(read(&f).height() > 0, "{} is readable", f.display());
            parts += 1;
        }
        // A final table may only be a complete one (written atomically): it must read.
        if name == "runs.parquet" || name == "trajectories.parquet" {
            assert!(read(&f).height() > 0, "{} is readable", f.display());
        }
    }
    parts
}

/// Resumes `out` and checks the tables equal the uninterrupted run's.
fn resume_matches_reference(cwd: &Path, out: &Path) {
    let o = sweep(
        cwd,
        &[
            "disk.toml",
            "--out",
            out.to_str().unwrap(),
            "--resume",
            "--quiet",
            "--threads",
            "2",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "resume: {}", describe(&o));
    let (expected, _) = reference();
    let got = tables(out);
    assert!(
        got.0 == expected.0,
        "resumed runs.parquet differs from a clean run"
    );
    assert!(
        got.1 == expected.1,
        "resumed trajectories.parquet differs from a clean run"
    );
}

/// A disk that fills (a tmpfs smaller than the tables): exit 3 with the system's reason and
/// the file being written; what was written stays readable; after making room, --resume
/// ends with the clean run's bytes. Two sizes: one fills while part files are written, the
/// other while the parts are joined into the final tables.
#[test]
fn a_full_disk_is_a_clear_error_and_resume_completes() {
    let (_, total) = *reference();
    for (label, fraction) in [("while running", 0.4), ("while finishing", 1.4)] {
        let tmp = workspace();
        let limit = ((total as f64 * fraction) as u64).max(64 * 1024);
        let fs = match Tmpfs::mount(&tmp.path().join("disk"), limit) {
            Ok(fs) => fs,
            Err(why) => {
                eprintln!("skipped: a full disk is simulated with a small tmpfs: {why}");
                return;
            }
        };
        let out = fs.dir.join("out");
        let o = sweep(
            tmp.path(),
            &[
                "disk.toml",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
                "--threads",
                "2",
            ],
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        eprintln!("disk of {limit} bytes, full {label}: {}", stderr.trim());
        assert_eq!(o.status.code(), Some(3), "{}", describe(&o));
        assert!(
            stderr.contains("No space left on device") && stderr.contains("cannot write"),
            "{}",
            describe(&o)
        );
        assert!(!stderr.contains("panicked"), "{}", describe(&o));
        let parts = check_what_survived(&out, false);
        eprintln!("  {parts} part files readable");
        assert!(parts > 0, "some runs reached the disk before it filled");
        fs.remount(&format!("size={}", 4 * total));
        resume_matches_reference(tmp.path(), &out);
    }
}

/// Starts the study and kills it (SIGKILL) once `min_parts` chunks are on disk.
fn kill_during(cwd: &Path, out: &Path, min_parts: usize) -> bool {
    let args = [
        "disk.toml",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--threads",
        "2",
    ];
    start_and_kill(cwd, &args, out, min_parts)
}

/// Makes `dir` read-only: a tmpfs remounted `ro` for root (who ignores permissions),
/// permissions otherwise. Returns a function that undoes it.
fn read_only<'a>(fs: Option<&'a Tmpfs>, dir: &Path) -> Box<dyn Fn() + 'a> {
    match fs {
        Some(fs) => {
            fs.remount("ro");
            Box::new(move || fs.remount("rw"))
        }
        None => {
            use std::os::unix::fs::PermissionsExt;
            let mut dirs = vec![dir.to_path_buf()];
            dirs.extend(
                files(dir)
                    .iter()
                    .filter_map(|f| f.parent().map(Path::to_path_buf)),
            );
            dirs.sort();
            dirs.dedup();
            for d in &dirs {
                std::fs::set_permissions(d, std::fs::Permissions::from_mode(0o555)).unwrap();
            }
            Box::new(move || {
                for d in &dirs {
                    std::fs::set_permissions(d, std::fs::Permissions::from_mode(0o755)).unwrap();
                }
            })
        }
    }
}

/// An output folder that is read-only: a new study into it, and the resume of a killed
/// one, fail with exit 3 naming the folder; the killed study's parts stay readable; once
/// writable again, --resume ends with the clean run's bytes.
#[test]
fn a_read_only_output_folder_is_a_clear_error_and_resume_completes() {
    let tmp = workspace();
    let mounted = if is_root() {
        match Tmpfs::mount(&tmp.path().join("ro"), 256 * 1024 * 1024) {
            Ok(fs) => Some(fs),
            Err(why) => {
                eprintln!("skipped: root ignores permissions, so a read-only folder needs a tmpfs remounted read-only: {why}");
                return;
            }
        }
    } else {
        std::fs::create_dir_all(tmp.path().join("ro")).unwrap();
        None
    };
    let base = tmp.path().join("ro");
    let out = base.join("out");
    let killed = kill_during(tmp.path(), &out, 2);
    assert!(
        killed,
        "the study finished before it could be killed; make it longer"
    );

    let restore = read_only(mounted.as_ref(), &base);
    // A new study cannot create its folder.
    let fresh = base.join("fresh");
    let o = sweep(
        tmp.path(),
        &["disk.toml", "--out", fresh.to_str().unwrap(), "--quiet"],
    );
    eprintln!(
        "new study into a read-only folder: {}",
        String::from_utf8_lossy(&o.stderr).trim()
    );
    assert_eq!(o.status.code(), Some(3), "{}", describe(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains(fresh.to_str().unwrap()));
    assert!(!fresh.exists());
    // The interrupted one cannot resume, and says why.
    let o = sweep(
        tmp.path(),
        &[
            "disk.toml",
            "--out",
            out.to_str().unwrap(),
            "--resume",
            "--quiet",
        ],
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    eprintln!("resume into a read-only folder: {}", stderr.trim());
    assert_eq!(o.status.code(), Some(3), "{}", describe(&o));
    assert!(
        stderr.contains(out.to_str().unwrap())
            && (stderr.contains("Read-only file system") || stderr.contains("Permission denied")),
        "{}",
        describe(&o)
    );
    assert!(!stderr.contains("panicked"));
    let parts = check_what_survived(&out, true);
    eprintln!("  {parts} part files readable");
    assert!(parts >= 2);
    restore();
    resume_matches_reference(tmp.path(), &out);
}

/// A kill between creating `.parts` and writing its `state.json` leaves an empty skeleton;
/// `--resume` must start afresh there, not refuse (it said "no interrupted run" before).
#[test]
fn a_kill_before_the_state_was_written_still_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    write(
        &tmp.path().join("one.toml"),
        &STUDY.replace("samples = 600", "samples = 3"),
    );
    for sub in ["runs", "trajectories"] {
        std::fs::create_dir_all(tmp.path().join("out/.parts").join(sub)).unwrap();
    }
    let o = sweep(
        tmp.path(),
        &["one.toml", "--out", "out", "--resume", "--quiet"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    assert_eq!(read(&tmp.path().join("out/runs.parquet")).height(), 3);
}

// ------------------------------------------------------------------------------------------
// What a resume counts as done
// ------------------------------------------------------------------------------------------

/// Copies folder `from` to `to`, recursively.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let (src, dst) = (e.path(), to.join(e.file_name()));
        if src.is_dir() {
            copy_dir(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}

/// The bytes of every file under `dir`, by relative path (both layouts).
fn bytes_under(dir: &Path, sub: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out: Vec<_> = files(&dir.join(sub))
        .into_iter()
        .map(|f| {
            (
                f.strip_prefix(dir).unwrap().to_path_buf(),
                std::fs::read(&f).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// The finished part files of an interrupted study's `table` (`runs`, `trajectories`).
fn chunk_parts(dir: &Path, table: &str) -> Vec<PathBuf> {
    let mut p: Vec<PathBuf> = std::fs::read_dir(dir.join(".parts").join(table))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
        .collect();
    p.sort();
    p
}

/// Cuts a file to half its length (a copy or a disk that lost its end).
fn truncate_half(f: &Path) {
    let len = std::fs::metadata(f).unwrap().len();
    let file = std::fs::OpenOptions::new().write(true).open(f).unwrap();
    file.set_len(len / 2).unwrap();
}

/// A chunk of an interrupted study is done only when every table it owes is there and
/// readable (its runs part and, with trajectories, its trajectories part); otherwise the
/// resume says so and runs it again. The resumed tables equal an uninterrupted run's in
/// both layouts. Before, a missing trajectories part (or one removed after the tool had
/// reported it unreadable) counted as done: the final trajectories lacked those runs, exit 0.
#[test]
fn a_resumed_chunk_is_done_only_when_every_table_it_owes_is_there() {
    let tmp = workspace();
    let cwd = tmp.path();
    write(
        &cwd.join("small.toml"),
        &STUDY.replace("samples = 600", "samples = 240"),
    );
    let clean = |out: &str, layout: &str| {
        let o = sweep(
            cwd,
            &["small.toml", "--out", out, "--quiet", "--layout", layout],
        );
        assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    };
    clean("ref", "file");
    clean("ref-dataset", "dataset");
    let killed = cwd.join("killed");
    let args = ["small.toml", "--out", "killed", "--quiet", "--threads", "1"];
    assert!(
        start_and_kill(cwd, &args, &killed, 3),
        "the study finished before it could be killed; make it longer"
    );
    assert!(chunk_parts(&killed, "runs").len() >= 3);
    type Damage = fn(&Path);
    let variants: Vec<(&str, &str, Damage)> = vec![
        (
            "a trajectories part removed (as after the tool reported it unreadable)",
            "file",
            |d| std::fs::remove_file(&chunk_parts(d, "trajectories")[1]).unwrap(),
        ),
        (
            "a trajectories part removed, resumed into datasets",
            "dataset",
            |d| std::fs::remove_file(&chunk_parts(d, "trajectories")[0]).unwrap(),
        ),
        ("a trajectories part truncated", "file", |d| {
            truncate_half(&chunk_parts(d, "trajectories")[1])
        }),
        ("a trajectories part emptied", "file", |d| {
            std::fs::write(&chunk_parts(d, "trajectories")[0], b"").unwrap()
        }),
        ("a runs part truncated", "file", |d| {
            truncate_half(&chunk_parts(d, "runs")[2])
        }),
        (
            "a trajectories part holding another chunk's runs",
            "file",
            |d| {
                let t = chunk_parts(d, "trajectories");
                std::fs::copy(&t[2], &t[0]).unwrap();
            },
        ),
        ("every trajectories part removed", "dataset", |d| {
            for t in chunk_parts(d, "trajectories") {
                std::fs::remove_file(t).unwrap();
            }
        }),
    ];
    for (i, (what, layout, damage)) in variants.iter().enumerate() {
        let out = cwd.join(format!("v{i}"));
        copy_dir(&killed, &out);
        damage(&out);
        let o = sweep(
            cwd,
            &[
                "small.toml",
                "--out",
                out.to_str().unwrap(),
                "--resume",
                "--quiet",
                "--layout",
                layout,
            ],
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{what}: {}", describe(&o));
        assert!(
            stderr.contains("the chunk is incomplete") && stderr.contains("its runs are run again"),
            "{what}: the rerun is said: {stderr}"
        );
        let reference = cwd.join(if *layout == "file" {
            "ref"
        } else {
            "ref-dataset"
        });
        for table in ["runs", "trajectories"] {
            let sub = if *layout == "file" {
                format!("{table}.parquet")
            } else {
                table.to_string()
            };
            assert!(
                bytes_under(&out, &sub) == bytes_under(&reference, &sub),
                "{what}: the resumed {sub} differs from an uninterrupted run's"
            );
        }
        eprintln!(
            "{what}: rerun and identical ({})",
            stderr.lines().next().unwrap_or("")
        );
    }
}
