//! The same study and seed give bit-identical tables whatever the thread count, the shard
//! split, or where a run was killed and resumed.

mod common;
use common::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const STUDY: &str = concat!(
    r#"
[study]
name = "repro"
sampler = "random"
samples = 600
seed = 11
trajectories = true
metrics = ["t_end_s", "max_err_fps", "rms_err_fps", "cd_eff_mean"]

"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "wind.amplitude_fps"
range = [30.0, 200.0]

[[parameter]]
path = "wind.period_ft"
values = [5000.0, 10000.0, 20000.0, 30000.0, 40000.0]

[[parameter]]
path = "parachute.reference_diameter_ft"
range = [10.0, 15.0]
"#
);

fn workspace() -> tempfile::TempDir {
    workspace_with(&[("repro.toml", STUDY)])
}

fn run(dir: &Path, out: &str, extra: &[&str]) {
    let mut args = vec!["repro.toml", "--out", out, "--quiet"];
    args.extend_from_slice(extra);
    let o = sweep(dir, &args);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
}

/// The reference: one uninterrupted run on 2 threads.
fn reference() -> &'static (Vec<u8>, Vec<u8>) {
    static REFERENCE: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        let tmp = workspace();
        run(tmp.path(), "ref", &["--threads", "2"]);
        tables(&tmp.path().join("ref"))
    })
}

#[test]
fn thread_count_does_not_change_a_byte() {
    let tmp = workspace();
    run(tmp.path(), "one", &["--threads", "1"]);
    let one = tables(&tmp.path().join("one"));
    assert!(
        one.0 == reference().0,
        "runs.parquet differs between 1 and 2 threads"
    );
    assert!(
        one.1 == reference().1,
        "trajectories.parquet differs between 1 and 2 threads"
    );
    let runs = read(&tmp.path().join("one/runs.parquet"));
    assert_eq!(runs.height(), 600);
    let ids: Vec<u64> = runs
        .column("run_id")
        .unwrap()
        .u64()
        .unwrap()
        .iter()
        .flatten()
        .collect();
    assert_eq!(ids, (0..600).collect::<Vec<u64>>());
}

#[test]
fn three_shards_merged_equal_one_process() {
    let tmp = workspace();
    for k in 0..3 {
        run(
            tmp.path(),
            &format!("shards/{k}"),
            &["--shard", &format!("{k}/3"), "--threads", "1"],
        );
    }
    let o = sweep(
        tmp.path(),
        &[
            "merge", "--out", "merged", "--quiet", "shards/0", "shards/1", "shards/2",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    let merged = tables(&tmp.path().join("merged"));
    assert!(
        merged.0 == reference().0,
        "merged runs.parquet differs from one process"
    );
    assert!(
        merged.1 == reference().1,
        "merged trajectories.parquet differs from one process"
    );

    // A missing or doubled shard is refused.
    let o = sweep(
        tmp.path(),
        &["merge", "--out", "bad", "shards/0", "shards/2"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("shard 1 is missing"),
        "{}",
        describe(&o)
    );
    let o = sweep(
        tmp.path(),
        &["merge", "--out", "bad2", "shards/0", "shards/1", "shards/1"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
}

/// Starts the study (resuming when `resume`) and kills it once `min_parts` chunks are on disk.
fn kill_during(dir: &Path, out: &str, resume: bool, min_parts: usize) -> bool {
    let mut args = vec!["repro.toml", "--out", out, "--quiet", "--threads", "2"];
    if resume {
        args.push("--resume");
    }
    start_and_kill(dir, &args, &dir.join(out), min_parts)
}

#[test]
fn killed_and_resumed_runs_end_with_identical_tables() {
    let tmp = workspace();
    let mut kills = 0;
    for (i, min_parts) in [1usize, 3, 5].into_iter().enumerate() {
        if kill_during(tmp.path(), "killed", i > 0, min_parts) {
            kills += 1;
            let out = tmp.path().join("killed");
            assert!(
                !out.join("runs.parquet").exists() || out.join("manifest.json").exists(),
                "a final table appeared before the study finished"
            );
            // No half-written file ever carries a final name.
            for p in part_files(&out) {
                assert!(read(&p).height() > 0, "{} is readable", p.display());
            }
        }
    }
    assert!(
        kills >= 1,
        "the study finished before any kill; make it longer"
    );
    run(tmp.path(), "killed", &["--resume", "--threads", "2"]);
    let resumed = tables(&tmp.path().join("killed"));
    assert!(
        resumed.0 == reference().0,
        "resumed runs.parquet differs from an uninterrupted run ({kills} kills)"
    );
    assert!(
        resumed.1 == reference().1,
        "resumed trajectories.parquet differs ({kills} kills)"
    );
    let manifest = std::fs::read_to_string(tmp.path().join("killed/manifest.json")).unwrap();
    assert!(manifest.contains("\"ok\": 600"), "{manifest}");
}

#[test]
fn resume_refuses_a_changed_study() {
    let tmp = workspace();
    assert!(
        kill_during(tmp.path(), "k", false, 1),
        "the study finished before the kill"
    );
    write(
        &tmp.path().join("repro.toml"),
        &STUDY.replace("seed = 11", "seed = 12"),
    );
    let o = sweep(
        tmp.path(),
        &["repro.toml", "--out", "k", "--resume", "--quiet"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("changed"),
        "{}",
        describe(&o)
    );
}

/// A folder holds what it holds: a finished shard resumed as the whole study (or as
/// another shard) is refused, naming what it is, instead of "already complete" with half
/// the runs; the same for an interrupted shard, and for a whole study resumed as a shard.
#[test]
fn resume_refuses_a_folder_of_another_shard() {
    let tmp = workspace();
    let cwd = tmp.path();
    write(
        &cwd.join("small.toml"),
        &STUDY.replace("samples = 600", "samples = 8"),
    );
    let run_small = |out: &str, extra: &[&str]| {
        let mut args = vec!["small.toml", "--out", out, "--quiet"];
        args.extend_from_slice(extra);
        sweep(cwd, &args)
    };
    for (out, shard) in [("s1", "1/2"), ("whole", "")] {
        let extra: Vec<&str> = if shard.is_empty() {
            vec![]
        } else {
            vec!["--shard", shard]
        };
        let o = run_small(out, &extra);
        assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    }
    let before = std::fs::read(cwd.join("s1/runs.parquet")).unwrap();
    for (out, asked, fragments) in [
        (
            "s1",
            vec![],
            vec![
                "holds shard 1/2 (run_ids 4..8), not the whole study",
                "sweep merge",
            ],
        ),
        (
            "s1",
            vec!["--shard", "0/2"],
            vec![
                "holds shard 1/2 (run_ids 4..8), not shard 0/2",
                "--shard 1/2",
            ],
        ),
        (
            "s1",
            vec!["--shard", "1/3"],
            vec!["holds shard 1/2", "not shard 1/3"],
        ),
        (
            "whole",
            vec!["--shard", "0/2"],
            vec!["holds the whole study (run_ids 0..8), not shard 0/2"],
        ),
    ] {
        let mut extra = vec!["--resume"];
        extra.extend(asked.iter().copied());
        let o = run_small(out, &extra);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{out} {asked:?}: {}",
            describe(&o)
        );
        assert!(!stderr.contains("already complete"), "{stderr}");
        for f in fragments {
            assert!(stderr.contains(f), "{out} {asked:?}: lacks {f:?}: {stderr}");
        }
    }
    assert_eq!(std::fs::read(cwd.join("s1/runs.parquet")).unwrap(), before);
    // The same shard is complete, as it was.
    let o = run_small("s1", &["--resume", "--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("already complete"));
    // An interrupted shard resumed as the whole study.
    assert!(
        start_and_kill(
            cwd,
            &[
                "repro.toml",
                "--out",
                "k1",
                "--quiet",
                "--threads",
                "1",
                "--shard",
                "1/2"
            ],
            &cwd.join("k1"),
            1
        ),
        "the shard finished before the kill"
    );
    let o = sweep(cwd, &["repro.toml", "--out", "k1", "--resume", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("the interrupted run was shard 1/2, not the whole study")
            && stderr.contains("(1/2)"),
        "{stderr}"
    );
}

/// The files of `dir` whose names are final (no temporary suffix) must each be complete:
/// readable, and runs.parquet holding every run.
fn final_names_are_complete(dir: &Path) {
    for name in ["runs.parquet", "trajectories.parquet"] {
        let p = dir.join(name);
        if p.exists() {
            let df = read(&p);
            if name == "runs.parquet" {
                assert_eq!(df.height(), 600, "{} is complete", p.display());
            }
        }
    }
    for p in part_files(dir) {
        assert!(read(&p).height() > 0, "{} is readable", p.display());
    }
}

/// Kill -9 at pseudo-random moments, then once while the parts are being joined
/// into the final tables, which the part-count kills above never reach. Whatever was
/// interrupted, each file under a final name is complete and `--resume` ends with the
/// uninterrupted run's bytes. The delays come from a seed printed for reproduction
/// (KILL_SEED=N reruns one); KILL_ROUNDS=N repeats the random kills on N fresh folders.
#[test]
fn killed_at_random_moments_and_while_finishing_resume_to_identical_tables() {
    let seed = std::env::var("KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(1, |d| d.as_nanos() as u64)
        });
    eprintln!("KILL_SEED={seed}");
    let mut state = seed;
    let mut next_delay_ms = || {
        // SplitMix64: enough to spread the kills over the run.
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        20 + (z ^ (z >> 31)) % 1500
    };
    let rounds: usize = std::env::var("KILL_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let tmp = workspace();
    let mut kills = 0;
    for round in 0..rounds {
        let name = format!("random-{round}");
        let out = tmp.path().join(&name);
        for attempt in 0..8 {
            let mut args = vec!["repro.toml", "--out", &name, "--quiet", "--threads", "2"];
            if attempt > 0 {
                args.push("--resume");
            }
            let mut child = Command::new(env!("CARGO_BIN_EXE_sweep"))
                .args(&args)
                .current_dir(tmp.path())
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap();
            let delay = Duration::from_millis(next_delay_ms());
            let started = Instant::now();
            let finished = loop {
                if let Some(status) = child.try_wait().unwrap() {
                    assert!(status.success(), "sweep failed on attempt {attempt}");
                    break true;
                }
                if started.elapsed() >= delay {
                    child.kill().unwrap();
                    child.wait().unwrap();
                    break false;
                }
                std::thread::sleep(Duration::from_millis(1));
            };
            if finished {
                break;
            }
            kills += 1;
            eprintln!("round {round}, attempt {attempt}: killed after {delay:?}");
            final_names_are_complete(&out);
        }
        run(tmp.path(), &name, &["--resume", "--threads", "2"]);
        assert!(
            tables(&out) == *reference(),
            "tables differ after {kills} random kills (KILL_SEED={seed})"
        );
    }

    // Kill while finishing: once a temporary final table appears beside .parts.
    let out = tmp.path().join("finishing");
    let mut child = Command::new(env!("CARGO_BIN_EXE_sweep"))
        .args([
            "repro.toml",
            "--out",
            "finishing",
            "--quiet",
            "--threads",
            "2",
        ])
        .current_dir(tmp.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let mut caught = false;
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        let joining = std::fs::read_dir(&out).is_ok_and(|d| {
            d.flatten()
                .any(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        });
        if joining || started.elapsed() > Duration::from_secs(60) {
            child.kill().unwrap();
            child.wait().unwrap();
            caught = joining;
            break;
        }
        std::thread::sleep(Duration::from_micros(200));
    }
    if caught {
        assert!(!out.join("manifest.json").exists());
        final_names_are_complete(&out);
        run(tmp.path(), "finishing", &["--resume", "--threads", "2"]);
        assert!(
            tables(&out) == *reference(),
            "tables differ after a kill while finishing"
        );
    } else {
        eprintln!("note: the study finished before the kill while finishing");
    }
    eprintln!("{kills} random kills survived; kill while finishing: {caught}");
}

// ---------------------------------------------------------------------------------------
// Every design: each plan computes run k from the seed and k alone, and every way of running
// it (threads, shards, kills, layouts) ends with the same bytes.

const CASE: &str = concat!(
    r#"
"#,
    point_mass_case!()
);

const SAMPLED: &str = r#"
[[parameter]]
path = "wind.amplitude_fps"
range = [30.0, 200.0]

[[parameter]]
path = "wind.period_ft"
values = [5000.0, 10000.0, 20000.0, 30000.0, 40000.0]

[[parameter]]
path = "parachute.reference_diameter_ft"
range = [10.0, 15.0]
"#;

/// A study of each sampler, a few hundred point-mass runs (one run for `single`), and of the
/// two sensitivity settings beyond a sampler's own: `sobol-second-order` (Saltelli's N (2d +
/// 2) design) and `pce` (a polynomial chaos expansion of an LHS design).
fn design_study(kind: &str) -> String {
    let (sampler, sensitivity) = match kind {
        "sobol-second-order" => ("sobol", "second_order = true\n"),
        "pce" => ("lhs", "sensitivity = \"pce\"\nnum_resamples = 40\n"),
        other => (other, ""),
    };
    let head = |extra: &str| {
        format!(
            "[study]\nname = \"{kind}\"\nsampler = \"{sampler}\"\nseed = 5\nmetrics = [\"t_end_s\", \"max_err_fps\", \"rms_err_fps\"]\n{sensitivity}{extra}\n{CASE}"
        )
    };
    match kind {
        "grid" => {
            head("trajectories = true")
                + r#"
[[parameter]]
path = "wind.amplitude_fps"
values = [30.0, 60.0, 90.0, 120.0, 160.0, 200.0]

[[parameter]]
path = "wind.period_ft"
range = [5000.0, 40000.0]
steps = 5

[[parameter]]
path = "parachute.reference_diameter_ft"
range = [10.0, 15.0]
steps = 10
"#
        }
        "lhs" | "random" | "pce" => head("samples = 300") + SAMPLED,
        "sobol" => head("samples = 64") + SAMPLED,
        "sobol-second-order" => head("samples = 32") + SAMPLED,
        "morris" => {
            head("samples = 80\nlevels = 4")
                + r#"
[[parameter]]
path = "wind.amplitude_fps"
range = [30.0, 200.0]

[[parameter]]
path = "wind.period_ft"
range = [5000.0, 40000.0]

[[parameter]]
path = "parachute.reference_diameter_ft"
range = [10.0, 15.0]
"#
        }
        "list" => {
            let mut s = head("")
                + "\n[[parameter]]\npath = \"wind.amplitude_fps\"\n[[parameter]]\npath = \"parachute.reference_diameter_ft\"\n";
            for k in 0..7 {
                s += &format!(
                    "\n[[row]]\n\"wind.amplitude_fps\" = {}\n\"parachute.reference_diameter_ft\" = {}\n",
                    30.0 + 20.0 * k as f64,
                    10.0 + 0.5 * k as f64
                );
            }
            s
        }
        "single" => head(""),
        other => panic!("no study for {other}"),
    }
}

/// Every file of a finished folder but its manifest (the only one with wall-clock values):
/// the tables in either layout and sensitivity.parquet, by relative path.
fn folder_bytes(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut std::collections::BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            let name = p.strip_prefix(root).unwrap().display().to_string();
            if p.is_dir() {
                walk(root, &p, out);
            } else if name == "summary.json" {
                // The same findings; only the suggested next command names the folder.
                let mut summary: serde_json::Value =
                    serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
                summary["next"] = serde_json::Value::Null;
                out.insert(name, serde_json::to_vec(&summary).unwrap());
            } else if name != "manifest.json" && name != ".chutesweep.lock" {
                // The manifest holds wall-clock values, the lock its holder's process id.
                out.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = std::collections::BTreeMap::new();
    walk(dir, dir, &mut out);
    assert!(!out.is_empty(), "{} holds no tables", dir.display());
    out
}

fn run_design(dir: &Path, file: &str, out: &str, extra: &[&str]) {
    let mut args = vec![file, "--out", out, "--quiet"];
    args.extend_from_slice(extra);
    let o = sweep(dir, &args);
    assert!(
        matches!(o.status.code(), Some(0) | Some(1)),
        "{}",
        describe(&o)
    );
}

fn merge_shards(dir: &Path, out: &str, shards: &[String], extra: &[&str]) {
    let mut args = vec!["merge", "--out", out, "--quiet"];
    args.extend_from_slice(extra);
    args.extend(shards.iter().map(String::as_str));
    let o = sweep(dir, &args);
    assert!(
        matches!(o.status.code(), Some(0) | Some(1)),
        "{}",
        describe(&o)
    );
}

/// Starts `file` into `out`, kills it (SIGKILL) once a chunk is on disk; false when it
/// finished first.
fn kill_after_first_chunk(dir: &Path, file: &str, out: &str) -> bool {
    let args = [file, "--out", out, "--quiet", "--threads", "1"];
    start_and_kill(dir, &args, &dir.join(out), 1)
}

/// One process on 2 threads is the reference; 1 thread, 3 shards merged, a kill and resume,
/// and the dataset layout (one process, and shards merged) give its bytes.
fn every_way_of_running_gives_the_same_bytes(sampler: &str) {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    let file = format!("{sampler}.toml");
    write(&tmp.path().join(&file), &design_study(sampler));
    let dir = tmp.path();
    run_design(dir, &file, "ref", &["--threads", "2"]);
    let reference = folder_bytes(&dir.join("ref"));
    if matches!(sampler, "sobol" | "morris" | "sobol-second-order" | "pce") {
        assert!(reference.contains_key("sensitivity.parquet"), "{sampler}");
    }
    if sampler == "pce" {
        assert!(reference.contains_key("pce.parquet"), "{reference:?}");
    }

    run_design(dir, &file, "one", &["--threads", "1"]);
    assert!(
        folder_bytes(&dir.join("one")) == reference,
        "{sampler}: 1 thread differs from 2"
    );

    let runs = read(&dir.join("ref/runs.parquet")).height();
    let count = runs.min(3);
    let shards: Vec<String> = (0..count).map(|k| format!("shards/{k}")).collect();
    for (k, shard) in shards.iter().enumerate() {
        run_design(
            dir,
            &file,
            shard,
            &["--shard", &format!("{k}/{count}"), "--threads", "1"],
        );
    }
    merge_shards(dir, "merged", &shards, &[]);
    assert!(
        folder_bytes(&dir.join("merged")) == reference,
        "{sampler}: {count} shards merged differ from one process"
    );

    if runs >= 100 {
        assert!(
            kill_after_first_chunk(dir, &file, "killed"),
            "{sampler}: finished before the kill"
        );
        run_design(dir, &file, "killed", &["--resume", "--threads", "2"]);
        assert!(
            folder_bytes(&dir.join("killed")) == reference,
            "{sampler}: killed and resumed differs"
        );
    }

    // The dataset layout: its own bytes, the same from shards, the same rows as the file.
    run_design(dir, &file, "ds", &["--threads", "2", "--layout", "dataset"]);
    let dataset = folder_bytes(&dir.join("ds"));
    assert!(
        dataset.contains_key("runs/part-00000.parquet"),
        "{dataset:?}"
    );
    merge_shards(dir, "ds-merged", &shards, &["--layout", "dataset"]);
    assert!(
        folder_bytes(&dir.join("ds-merged")) == dataset,
        "{sampler}: dataset merged from shards differs from one process"
    );
    let rows = read(&dir.join("ds/runs/part-00000.parquet"));
    assert!(
        rows.equals_missing(&read(&dir.join("ref/runs.parquet"))),
        "{sampler}: the dataset holds other rows than runs.parquet"
    );
    if let Some(s) = reference.get("sensitivity.parquet") {
        assert!(dataset.get("sensitivity.parquet") == Some(s), "{sampler}");
    }
}

#[test]
fn grid_runs_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("grid");
}

#[test]
fn random_runs_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("random");
}

#[test]
fn lhs_runs_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("lhs");
}

#[test]
fn sobol_runs_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("sobol");
}

#[test]
fn second_order_sobol_runs_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("sobol-second-order");
}

#[test]
fn pce_runs_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("pce");
}

#[test]
fn morris_runs_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("morris");
}

#[test]
fn list_and_single_run_the_same_bytes_every_way() {
    every_way_of_running_gives_the_same_bytes("list");
    every_way_of_running_gives_the_same_bytes("single");
}

/// A run's values depend on its run_id alone: shard 1 of 3 of a random study holds the
/// same rows as the same run_ids of the study run whole, and of a larger study with the
/// same seed (the plan extends, it does not reshuffle).
#[test]
fn a_larger_random_study_extends_a_smaller_one() {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    let small = design_study("random");
    write(&tmp.path().join("small.toml"), &small);
    write(
        &tmp.path().join("large.toml"),
        &small.replace("samples = 300", "samples = 99999900"),
    );
    run_design(tmp.path(), "small.toml", "small", &[]);
    // Shard 0 of 333,333: run_ids 0..300 of a study of 10^8 runs.
    run_design(tmp.path(), "large.toml", "large", &["--shard", "0/333333"]);
    let small = read(&tmp.path().join("small/runs.parquet"));
    let large = read(&tmp.path().join("large/runs.parquet"));
    assert_eq!(large.height(), 300);
    for name in [
        "run_id",
        "seed",
        "wind.amplitude_fps",
        "wind.period_ft",
        "t_end_s",
    ] {
        assert!(
            small.column(name).unwrap() == large.column(name).unwrap(),
            "{name} differs"
        );
    }
}

/// Runs drawn by two design versions are never joined: a folder interrupted under
/// version 1 (chutesweep 0.1 wrote no version) is not resumed, and a shard of version 1 is
/// not merged; both say why.
#[test]
fn resume_and_merge_refuse_another_design_version() {
    let tmp = workspace();
    assert!(
        kill_during(tmp.path(), "old", false, 1),
        "the study finished before the kill"
    );
    let state_file = tmp.path().join("old/.parts/state.json");
    let state = std::fs::read_to_string(&state_file).unwrap();
    assert!(state.contains("\"design_version\": 2"), "{state}");
    let old: String = state
        .lines()
        .filter(|l| !l.contains("design_version"))
        .collect::<Vec<_>>()
        .join("\n")
        .replace("\"planned\": 600,", "\"planned\": 600");
    std::fs::write(&state_file, old).unwrap();
    let o = sweep(
        tmp.path(),
        &["repro.toml", "--out", "old", "--resume", "--quiet"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(
        text.contains("design version 1") && text.contains("--force"),
        "{text}"
    );

    for k in 0..2 {
        run(
            tmp.path(),
            &format!("s/{k}"),
            &["--shard", &format!("{k}/2"), "--threads", "2"],
        );
    }
    let manifest_file = tmp.path().join("s/1/manifest.json");
    let manifest = std::fs::read_to_string(&manifest_file).unwrap();
    assert!(manifest.contains("\"design_version\": 2"), "{manifest}");
    std::fs::write(
        &manifest_file,
        manifest.replace("\"design_version\": 2", "\"design_version\": 1"),
    )
    .unwrap();
    let o = sweep(tmp.path(), &["merge", "--out", "m", "s/0", "s/1"]);
    assert_eq!(o.status.code(), Some(2), "{}", describe(&o));
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(text.contains("design version"), "{text}");
    assert!(!tmp.path().join("m/runs.parquet").exists());

    // The version is in the tables' metadata too.
    use polars::prelude::*;
    let mut reader =
        ParquetReader::new(std::fs::File::open(tmp.path().join("s/0/runs.parquet")).unwrap());
    let metadata = reader.get_metadata().unwrap();
    let kv = metadata.key_value_metadata.clone().unwrap_or_default();
    let version = kv
        .iter()
        .find(|k| k.key == "chutesweep.design_version")
        .and_then(|k| k.value.clone());
    assert_eq!(version.as_deref(), Some("2"));
}
