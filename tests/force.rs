//! What the tools may delete: `--force` (of `sweep` and `fit`) and `sweep merge --force`
//! remove only what the tools wrote, and refuse a folder holding anything else, whole,
//! naming up to five of its entries and deleting nothing; a folder is the tools' by its
//! marker (`.chutesweep.json`) or, written before the marker existed, by a manifest the tools
//! wrote; `sweep merge` into a folder of other files is refused, so no manifest lands beside
//! them. The registry of names (`sweep::owned`) is checked against every writer: each
//! folder the tools leave holds nothing it does not name (docs/reliability.md, "What the
//! tools delete").

mod common;
use common::*;
use std::path::{Path, PathBuf};
use sweep::owned::{foreign_entries, CALIBRATION_NAMES, STUDY_NAMES};

/// A grid of 4 point-mass runs with trajectories (a second or so).
const GRID: &str = concat!(
    r#"
[study]
name = "grid"
sampler = "grid"
trajectories = true
metrics = ["t_end_s", "max_err_fps"]

"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "wind.amplitude_fps"
values = [50.0, 100.0]
[[parameter]]
path = "parachute.reference_diameter_ft"
values = [11.0, 13.0]
"#
);

/// A Sobol study (sensitivity.parquet), 4 (2 + 2) runs per base sample.
const SOBOL: &str = concat!(
    r#"
[study]
name = "sobol"
sampler = "sobol"
samples = 8
metrics = ["t_end_s"]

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

/// A campaign of two runs (its report writes correlation.parquet).
const CAMPAIGN: &str = concat!(
    r#"
[study]
name = "campaign"
sampler = "grid"
trajectories = true
report = "campaign"

"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "wind.amplitude_fps"
values = [50.0, 100.0]
"#
);

/// A study long enough to kill while it runs.
const LONG: &str = concat!(
    r#"
[study]
name = "long"
sampler = "random"
samples = 4000
trajectories = true
metrics = ["t_end_s"]

"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "wind.amplitude_fps"
range = [30.0, 200.0]
"#
);

/// A calibration of a few evaluations.
const FIT: &str = concat!(
    r#"
[fit]
name = "cal"
solver = "nelder-mead"
max_evaluations = 4

"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "parachute.nominal_drag_coefficient"
initial = 1.2
bounds = [0.5, 2.0]

[[target]]
metric = "t_end_s"
value = 300.0
tolerance = 1.0
"#
);

fn workspace() -> tempfile::TempDir {
    workspace_with(&[
        ("grid.toml", GRID),
        ("sobol.toml", SOBOL),
        ("campaign.toml", CAMPAIGN),
        ("long.toml", LONG),
        ("cal.toml", FIT),
        // A swarm after an unreachable target: it uses its whole budget.
        (
            "long-cal.toml",
            &FIT.replace(
                "solver = \"nelder-mead\"\nmax_evaluations = 4",
                "solver = \"particle-swarm\"\nparticles = 10\nmax_evaluations = 3000",
            )
            .replace("value = 300.0", "value = 1.0"),
        ),
    ])
}

fn ok(o: &std::process::Output) {
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", describe(o));
}

/// Every entry under `dir`, relative, sorted (symlinks not followed).
fn tree(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            out.push(p.strip_prefix(dir).unwrap().display().to_string());
            if e.file_type().unwrap().is_dir() {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Refused with exit 2, the message holding every fragment, and nothing deleted or added.
fn refused(o: &std::process::Output, fragments: &[&str], dir: &Path, before: &[String]) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}", describe(o));
    for f in fragments {
        assert!(stderr.contains(f), "message lacks {f:?}: {stderr}");
    }
    assert_eq!(tree(dir), before, "the folder changed: {stderr}");
}

/// Starts `bin args` and kills it once `ready(dir)`; false if it finished first.
fn start_and_kill_when(bin: &str, cwd: &Path, args: &[&str], ready: impl Fn() -> bool) -> bool {
    let mut child = std::process::Command::new(bin)
        .args(args)
        .current_dir(cwd)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        if ready() || start.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            child.wait().unwrap();
            return true;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Every folder every writer leaves holds only names of the registry, and `--force` then
/// replaces it: a new output file that the registry does not know fails here, not in a
/// user's folder.
#[test]
fn the_registry_knows_every_file_the_tools_write() {
    let tmp = workspace();
    let cwd = tmp.path();
    let mut studies: Vec<PathBuf> = Vec::new();
    // A grid with trajectories, its report (metrics figures), then again as datasets.
    ok(&sweep(cwd, &["grid.toml", "--out", "grid", "-q"]));
    ok(&sweep(cwd, &["report", "grid", "-q"]));
    studies.push(cwd.join("grid"));
    ok(&sweep(
        cwd,
        &["grid.toml", "--out", "grid-ds", "-q", "--layout", "dataset"],
    ));
    studies.push(cwd.join("grid-ds"));
    // Sensitivity indices; a campaign report with its correlation table.
    ok(&sweep(cwd, &["sobol.toml", "--out", "sobol", "-q"]));
    ok(&sweep(cwd, &["report", "sobol", "-q"]));
    studies.push(cwd.join("sobol"));
    ok(&sweep(cwd, &["campaign.toml", "--out", "campaign", "-q"]));
    ok(&sweep(cwd, &["report", "campaign", "-q"]));
    assert!(cwd.join("campaign/report/correlation.parquet").is_file());
    studies.push(cwd.join("campaign"));
    // A cluster job as its scripts run it: shards into DIR/shards/K, merged into DIR.
    ok(&sweep(
        cwd,
        &["slurm", "sobol.toml", "--tasks", "2", "--out", "job"],
    ));
    for k in 0..2 {
        let shard = format!("job/shards/{k}");
        ok(&sweep(
            cwd,
            &[
                "sobol.toml",
                "--shard",
                &format!("{k}/2"),
                "--out",
                &shard,
                "--resume",
                "-q",
            ],
        ));
    }
    std::fs::create_dir_all(cwd.join("job/slurm/logs")).unwrap();
    std::fs::write(cwd.join("job/slurm/logs/4711_0.out"), "log").unwrap();
    ok(&sweep(
        cwd,
        &[
            "merge",
            "--out",
            "job",
            "--force",
            "job/shards/0",
            "job/shards/1",
            "-q",
        ],
    ));
    ok(&sweep(cwd, &["report", "job", "-q"]));
    studies.push(cwd.join("job"));
    // A study killed while it runs (.parts).
    let killed = cwd.join("killed");
    assert!(start_and_kill(
        cwd,
        &["long.toml", "--out", "killed", "-q", "--threads", "1"],
        &killed,
        2
    ));
    studies.push(killed);
    for dir in &studies {
        let foreign = foreign_entries(dir, STUDY_NAMES);
        assert!(
            foreign.is_empty(),
            "{}: the registry misses {foreign:?}",
            dir.display()
        );
        // Replaced (by the quick grid: --force does not ask which study wrote it).
        ok(&sweep(
            cwd,
            &["grid.toml", "--out", dir.to_str().unwrap(), "--force", "-q"],
        ));
    }
    // Calibrations: finished, and killed with its journal.
    ok(&fit_tool(cwd, &["cal.toml", "--out", "cal", "-q"]));
    let killed = cwd.join("cal-killed");
    let journal = killed.join(".fit/evaluations.jsonl");
    assert!(start_and_kill_when(
        env!("CARGO_BIN_EXE_fit"),
        cwd,
        &[
            "long-cal.toml",
            "--out",
            "cal-killed",
            "-q",
            "--threads",
            "1"
        ],
        || std::fs::read_to_string(&journal).is_ok_and(|t| t.lines().count() >= 3)
    ));
    for dir in [cwd.join("cal"), killed] {
        let foreign = foreign_entries(&dir, CALIBRATION_NAMES);
        assert!(
            foreign.is_empty(),
            "{}: the registry misses {foreign:?}",
            dir.display()
        );
        ok(&fit_tool(
            cwd,
            &["cal.toml", "--out", dir.to_str().unwrap(), "--force", "-q"],
        ));
        assert!(!dir.join(".fit").exists() && dir.join("fit.json").is_file());
    }
}

/// `--force` on a folder holding anything the tools did not write is refused whole.
#[test]
fn force_refuses_a_folder_with_anything_else_and_deletes_nothing() {
    let tmp = workspace();
    let cwd = tmp.path();
    ok(&sweep(cwd, &["grid.toml", "--out", "done", "-q"]));
    ok(&sweep(cwd, &["report", "done", "-q"]));
    let done = cwd.join("done");
    type Setup = fn(&Path);
    let variants: Vec<(&str, Setup, Vec<&str>)> = vec![
        (
            "a user's notes",
            |d| write(&d.join("notes.md"), "mine"),
            vec!["notes.md"],
        ),
        (
            "an analysis folder",
            |d| write(&d.join("analysis/fit.py"), "mine"),
            vec!["analysis/"],
        ),
        (
            "a file named like ours in a folder of theirs",
            |d| write(&d.join("analysis/runs.parquet"), "mine"),
            vec!["analysis/"],
        ),
        (
            "notes inside the report",
            |d| write(&d.join("report/notes.md"), "mine"),
            vec!["report/notes.md"],
        ),
        (
            "a figure of theirs among the report's",
            |d| write(&d.join("report/figures/annotated.png"), "mine"),
            vec!["report/figures/annotated.png"],
        ),
        (
            "a symlink named like a table",
            |d| {
                std::fs::remove_file(d.join("trajectories.parquet")).unwrap();
                std::os::unix::fs::symlink(
                    d.join("../precious.parquet"),
                    d.join("trajectories.parquet"),
                )
                .unwrap();
            },
            vec!["trajectories.parquet (a symbolic link)"],
        ),
        (
            "a web app's manifest over ours",
            |d| write(&d.join("manifest.json"), r#"{"name": "app", "icons": []}"#),
            vec!["manifest.json (not one chutesweep wrote)"],
        ),
        (
            "many files",
            |d| {
                for n in ["a", "b", "c", "d", "e", "f", "g", "h"] {
                    write(&d.join(n), "mine");
                }
            },
            vec!["a, b, c, d, e and 3 more"],
        ),
    ];
    write(&cwd.join("precious.parquet"), "mine");
    for (what, setup, named) in variants {
        let dir = cwd.join(what.replace(' ', "-").replace('\'', ""));
        copy_dir(&done, &dir);
        setup(&dir);
        let before = tree(&dir);
        let o = sweep(
            cwd,
            &["grid.toml", "--out", dir.to_str().unwrap(), "--force", "-q"],
        );
        let mut fragments = vec![
            "--force: refusing to delete the folder",
            "chutesweep did not write",
        ];
        fragments.extend(named);
        refused(&o, &fragments, &dir, &before);
    }
    assert_eq!(
        std::fs::read_to_string(cwd.join("precious.parquet")).unwrap(),
        "mine"
    );
    // The clean folder is replaced.
    ok(&sweep(
        cwd,
        &["grid.toml", "--out", "done", "--force", "-q"],
    ));
    assert!(!done.join("report").exists(), "a stale report stayed");
}

/// A folder is the tools' by its marker or by a manifest the tools wrote; a file merely
/// named like theirs does not make it so, and neither tool marks it.
#[test]
fn a_folder_is_the_tools_only_by_their_own_files() {
    let tmp = workspace();
    let cwd = tmp.path();
    // A web app: manifest.json and its pages. Nothing may be created in it either.
    let app = cwd.join("app");
    write(
        &app.join("manifest.json"),
        r#"{"name": "My app", "start_url": "/"}"#,
    );
    write(&app.join("index.html"), "<html></html>");
    let before = tree(&app);
    for args in [
        vec!["grid.toml", "--out", "app", "--force"],
        vec!["grid.toml", "--out", "app", "--resume"],
        vec!["grid.toml", "--out", "app"],
    ] {
        let o = sweep(cwd, &args);
        refused(&o, &["app"], &app, &before);
    }
    let o = fit_tool(cwd, &["cal.toml", "--out", "app", "--force"]);
    refused(
        &o,
        &["is not a calibration output", "refusing to delete it"],
        &app,
        &before,
    );
    let o = sweep(cwd, &["grid.toml", "--out", "app", "--force"]);
    refused(
        &o,
        &["is not a chutesweep output", "refusing to delete it"],
        &app,
        &before,
    );
    // Only the manifest: still not ours.
    std::fs::remove_file(app.join("index.html")).unwrap();
    let before = tree(&app);
    let o = sweep(cwd, &["grid.toml", "--out", "app", "--force"]);
    refused(&o, &["is not a chutesweep output"], &app, &before);
    // A folder written before the marker existed: its manifest is ours, so --force works.
    ok(&sweep(cwd, &["grid.toml", "--out", "old", "-q"]));
    std::fs::remove_file(cwd.join("old/.chutesweep.json")).unwrap();
    ok(&sweep(cwd, &["grid.toml", "--out", "old", "--force", "-q"]));
    assert!(cwd.join("old/.chutesweep.json").is_file(), "marked now");
    // ... unless its manifest was replaced by another tool's.
    std::fs::remove_file(cwd.join("old/.chutesweep.json")).unwrap();
    write(&cwd.join("old/manifest.json"), "{\"version\": 2}");
    let before = tree(&cwd.join("old"));
    let o = sweep(cwd, &["grid.toml", "--out", "old", "--force"]);
    refused(
        &o,
        &["is not a chutesweep output"],
        &cwd.join("old"),
        &before,
    );
    // A calibration's folder is not a study's, and a study's is not a calibration's.
    ok(&fit_tool(cwd, &["cal.toml", "--out", "cal", "-q"]));
    let before = tree(&cwd.join("cal"));
    let o = sweep(cwd, &["grid.toml", "--out", "cal", "--force"]);
    refused(
        &o,
        &["holds a calibration output, not a chutesweep one"],
        &cwd.join("cal"),
        &before,
    );
    ok(&sweep(cwd, &["grid.toml", "--out", "grid", "-q"]));
    let before = tree(&cwd.join("grid"));
    let o = fit_tool(cwd, &["cal.toml", "--out", "grid", "--force"]);
    refused(
        &o,
        &["holds a study output, not a calibration one"],
        &cwd.join("grid"),
        &before,
    );
    // A calibration folder with a user's notes: fit --force refuses it too.
    write(&cwd.join("cal/notes.txt"), "mine");
    let before = tree(&cwd.join("cal"));
    let o = fit_tool(cwd, &["cal.toml", "--out", "cal", "--force"]);
    refused(
        &o,
        &["refusing to delete the folder", "notes.txt"],
        &cwd.join("cal"),
        &before,
    );
    std::fs::remove_file(cwd.join("cal/notes.txt")).unwrap();
    ok(&fit_tool(
        cwd,
        &["cal.toml", "--out", "cal", "--force", "-q"],
    ));
}

/// `sweep merge`: into a folder of other files it is refused (no manifest beside them);
/// `--force` replaces every result, a stale report too, and keeps a job's shards and
/// scripts; a shard holding another's rows is named; `--out` among the shards is said.
#[test]
fn merge_writes_only_into_its_own_folders() {
    let tmp = workspace();
    let cwd = tmp.path();
    for k in 0..2 {
        let shard = format!("s{k}");
        ok(&sweep(
            cwd,
            &[
                "grid.toml",
                "--shard",
                &format!("{k}/2"),
                "--out",
                &shard,
                "-q",
            ],
        ));
    }
    // A folder of the user's files.
    write(&cwd.join("mine/thesis.tex"), "mine");
    let before = tree(&cwd.join("mine"));
    for extra in [&[][..], &["--force"]] {
        let mut args = vec!["merge", "--out", "mine", "s0", "s1"];
        args.extend_from_slice(extra);
        let o = sweep(cwd, &args);
        refused(
            &o,
            &["mine", "holds files chutesweep did not write (thesis.tex)"],
            &cwd.join("mine"),
            &before,
        );
    }
    // Merged, reported, merged again with --force: the old report goes with the old tables.
    ok(&sweep(cwd, &["merge", "--out", "m", "s0", "s1", "-q"]));
    ok(&sweep(cwd, &["report", "m", "-q"]));
    let o = sweep(cwd, &["merge", "--out", "m", "s0", "s1", "-q"]);
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("use --force to replace them"));
    ok(&sweep(
        cwd,
        &["merge", "--out", "m", "--force", "s0", "s1", "-q"],
    ));
    assert!(
        !cwd.join("m/report").exists(),
        "merge --force kept a stale report/"
    );
    assert!(cwd.join("m/runs.parquet").is_file() && cwd.join("m/manifest.json").is_file());
    // --out one of the shards.
    let before = tree(&cwd.join("s0"));
    let o = sweep(cwd, &["merge", "--out", "s0", "s0", "s1"]);
    refused(
        &o,
        &["--out s0 is also one of the shard folders given"],
        &cwd.join("s0"),
        &before,
    );
    // A shard holding the other's rows: the shard is named, no output folder is left.
    copy_dir(&cwd.join("s0"), &cwd.join("t0"));
    copy_dir(&cwd.join("s1"), &cwd.join("t1"));
    std::fs::copy(cwd.join("s0/runs.parquet"), cwd.join("t1/runs.parquet")).unwrap();
    let o = sweep(cwd, &["merge", "--out", "bad", "t0", "t1"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    assert!(
        stderr.contains("t1: shard 1/2 should hold run_ids 2..4"),
        "{stderr}"
    );
    assert!(!stderr.contains(".tmp"), "{stderr}");
    assert!(!cwd.join("bad").exists(), "a failed merge left its folder");
    // A job folder: merge --force keeps its shards and scripts.
    ok(&sweep(
        cwd,
        &["slurm", "grid.toml", "--tasks", "2", "--out", "job"],
    ));
    for k in 0..2 {
        copy_dir(
            &cwd.join(format!("s{k}")),
            &cwd.join(format!("job/shards/{k}")),
        );
    }
    for _ in 0..2 {
        ok(&sweep(
            cwd,
            &[
                "merge",
                "--out",
                "job",
                "--force",
                "job/shards/0",
                "job/shards/1",
                "-q",
            ],
        ));
        ok(&sweep(cwd, &["report", "job", "-q"]));
    }
    for kept in [
        "slurm/array.sbatch",
        "slurm/merge.sbatch",
        "shards/0/runs.parquet",
        "shards/1/manifest.json",
    ] {
        assert!(cwd.join("job").join(kept).is_file(), "{kept}");
    }
    // sweep slurm refuses a folder its merge job would refuse.
    write(&cwd.join("job/README"), "mine");
    let before = tree(&cwd.join("job"));
    let o = sweep(cwd, &["slurm", "grid.toml", "--tasks", "2", "--out", "job"]);
    refused(
        &o,
        &["README", "sweep merge --force"],
        &cwd.join("job"),
        &before,
    );
}

/// `sweep report` replaces only what a report wrote in `DIR/report/`, without `--force`.
#[test]
fn report_keeps_the_users_files_in_its_folder() {
    let tmp = workspace();
    let cwd = tmp.path();
    ok(&sweep(cwd, &["grid.toml", "--out", "g", "-q"]));
    ok(&sweep(cwd, &["report", "g", "-q"]));
    let report = cwd.join("g/report");
    let ours = tree(&report);
    write(&report.join("notes.md"), "mine");
    write(&report.join("figures/annotated.png"), "mine");
    write(&report.join("review/comments.txt"), "mine");
    let o = sweep(cwd, &["report", "g"]);
    ok(&o);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("kept what the report did not write"),
        "{stderr}"
    );
    assert!(
        stderr.contains("figures/annotated.png")
            && stderr.contains("notes.md")
            && stderr.contains("review/"),
        "{stderr}"
    );
    for mine in ["notes.md", "figures/annotated.png", "review/comments.txt"] {
        assert_eq!(
            std::fs::read_to_string(report.join(mine)).unwrap(),
            "mine",
            "{mine}"
        );
    }
    // What the report wrote is what it writes again: the same names, nothing left over.
    let mut now = tree(&report);
    now.retain(|p| {
        ![
            "notes.md",
            "figures/annotated.png",
            "review",
            "review/comments.txt",
        ]
        .contains(&p.as_str())
    });
    assert_eq!(now, ours);
    // A report of a folder written before the list existed: its own names only.
    std::fs::remove_file(report.join(".chutesweep.json")).unwrap();
    write(&report.join("figures/stale-figure.png"), "an old report's");
    ok(&sweep(cwd, &["report", "g", "-q"]));
    assert!(!report.join("figures/stale-figure.png").exists());
    assert_eq!(
        std::fs::read_to_string(report.join("notes.md")).unwrap(),
        "mine"
    );
}

/// Copies folder `from` to `to`, recursively.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let (src, dst) = (e.path(), to.join(e.file_name()));
        if e.file_type().unwrap().is_dir() {
            copy_dir(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}
