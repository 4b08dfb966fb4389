//! `sweep slurm`: writes a study's Slurm job array (task K runs shard K of N into
//! `DIR/shards/K`, resumably) and the merge job that joins the shards into `DIR` once every
//! task has succeeded; with `--submit`, submits both (`sbatch --parsable`, then the merge
//! with `--dependency=afterok:<array>`).
//!
//! Each task plans only its own shard (a plan computes run k from the seed and k), so a task of
//! a 10^8-run study costs what its own runs cost; the merge streams the shards batch by batch,
//! so its memory does not grow with the number of tasks. The scripts stay short whatever N:
//! the merge job lists its shard folders with a loop, not one line per shard.
//!
//! The scripts name the sweep binary, the study file and `DIR` by absolute path, so they run
//! from any working directory on any node that sees the same filesystem. They fix the shard
//! count N instead of reading `SLURM_ARRAY_TASK_COUNT` (what `--shard auto` does): a task
//! resubmitted alone with `sbatch --array=K` is an array of one (count 1, min K), and must
//! still run shard K of N.

use crate::error::{Error, IoContext, Result};
use crate::manifest::Manifest;
use crate::study::{InputError, Study};
use std::ffi::OsStr;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The arguments of `sweep slurm`.
#[derive(Debug, Clone, clap::Args)]
pub struct SlurmArgs {
    /// The study file.
    pub study: PathBuf,
    /// Number of array tasks: the study is split into this many shards, one per task.
    #[arg(long, value_name = "N")]
    pub tasks: usize,
    /// Slurm partition of the array and the merge job.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task and of the merge job, in Slurm's format (e.g. 30, 02:00:00,
    /// 1-12:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs per task; each task runs that many threads (default: 1).
    #[arg(long)]
    pub cpus_per_task: Option<usize>,
    /// Output folder (default: results/NAME, NAME the study's name): shards in
    /// DIR/shards/K, the merged tables in DIR, the scripts and logs in DIR/slurm.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Layout of the merged tables: one file each, partitioned datasets, or auto (datasets
    /// above 2^24 runs).
    #[arg(long, value_enum, default_value_t)]
    pub layout: crate::dataset::LayoutChoice,
    /// Submit the array, then the merge to run after every task succeeded; print the job ids.
    #[arg(long)]
    pub submit: bool,
}

/// Everything the two scripts say, with every path absolute.
#[derive(Debug, Clone, PartialEq)]
pub struct JobSpec {
    /// The study's name (the job names).
    pub study_name: String,
    /// Runs in the whole study.
    pub planned_runs: usize,
    /// Array tasks (= shards).
    pub tasks: usize,
    /// The `sweep` binary the tasks run.
    pub sweep_bin: PathBuf,
    /// The study file.
    pub study_file: PathBuf,
    /// The output folder.
    pub out_dir: PathBuf,
    /// `#SBATCH --partition`.
    pub partition: Option<String>,
    /// `#SBATCH --time`.
    pub time: Option<String>,
    /// `#SBATCH --cpus-per-task`.
    pub cpus_per_task: Option<usize>,
    /// `sweep merge --layout`.
    pub layout: crate::dataset::LayoutChoice,
}

/// Where the scripts were written.
#[derive(Debug, Clone, PartialEq)]
pub struct Scripts {
    /// `DIR/slurm/array.sbatch`.
    pub array: PathBuf,
    /// `DIR/slurm/merge.sbatch`.
    pub merge: PathBuf,
}

/// Job ids of a submission.
#[derive(Debug, Clone, PartialEq)]
pub struct Submitted {
    /// The array job.
    pub array_job: String,
    /// The merge job (held until the array succeeds).
    pub merge_job: String,
}

/// Runs `sweep slurm`: validates, writes the scripts, prints how to submit them or submits.
pub fn slurm(args: &SlurmArgs) -> Result<()> {
    let study = Study::load(&args.study)?;
    let spec = job_spec(&study, args)?;
    let scripts = write_scripts(&spec)?;
    crate::outln!(
        "{}: {} runs in {} task(s); wrote {} and {}",
        spec.study_name,
        spec.planned_runs,
        spec.tasks,
        scripts.array.display(),
        scripts.merge.display()
    );
    if !args.submit {
        let (array, merge) = (quote(&scripts.array)?, quote(&scripts.merge)?);
        crate::outln!("submit both (the merge waits until every task has succeeded):");
        crate::outln!("  jobid=$(sbatch --parsable {array})");
        crate::outln!("  sbatch --dependency=afterok:${{jobid%%;*}} {merge}");
        crate::outln!("(or run this command again with --submit)");
        print_rerun_hint(&spec, &scripts)?;
        return Ok(());
    }
    let submitted = submit(&scripts, OsStr::new("sbatch"))?;
    crate::outln!(
        "array job {} ({} tasks) -> {}",
        submitted.array_job,
        spec.tasks,
        spec.out_dir.join("shards").display()
    );
    crate::outln!(
        "merge job {} (after array job {} succeeds) -> {}",
        submitted.merge_job,
        submitted.array_job,
        spec.out_dir.display()
    );
    crate::outln!(
        "logs: {}",
        spec.out_dir.join("slurm").join("logs").display()
    );
    print_rerun_hint(&spec, &scripts)?;
    Ok(())
}

fn print_rerun_hint(spec: &JobSpec, scripts: &Scripts) -> Result<()> {
    crate::outln!(
        "a failed task K (0..{}): sbatch --array=K {} resumes it from its last finished chunk; then sbatch {}",
        spec.tasks - 1,
        quote(&scripts.array)?,
        quote(&scripts.merge)?
    );
    Ok(())
}

/// Checks the arguments against the study and resolves every path; errors are
/// [`InputError`]s (exit 2) and nothing is written.
fn job_spec(study: &Study, args: &SlurmArgs) -> Result<JobSpec> {
    let planned_runs = study.planned_runs();
    if args.tasks == 0 {
        return Err(Error::input(
            "--tasks: expected at least 1 (one array task per shard)",
        ));
    }
    if args.tasks > planned_runs {
        return Err(Error::input(format!(
            "--tasks {}: study {:?} plans only {planned_runs} run(s); use at most {planned_runs} task(s)",
            args.tasks,
            study.name()
        )));
    }
    if args.cpus_per_task == Some(0) {
        return Err(Error::input("--cpus-per-task: expected at least 1"));
    }
    if let Some(p) = &args.partition {
        let ok = |c: char| c.is_ascii_alphanumeric() || "-_.,".contains(c);
        if p.is_empty() || !p.chars().all(ok) {
            return Err(Error::input(format!(
                "--partition: expected a Slurm partition name (letters, digits, '-', '_', '.', ',' between names), got {p:?}"
            )));
        }
    }
    if let Some(t) = &args.time {
        if !is_slurm_time(t) {
            return Err(Error::input(format!(
                "--time: expected minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS or UNLIMITED, got {t:?}"
            )));
        }
    }
    let cwd = std::env::current_dir()
        .map_err(|e| Error::Internal(format!("cannot read the current directory: {e}")))?;
    let study_file = std::fs::canonicalize(&study.file).on(&study.file, "resolve")?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(study.name()));
    let out_dir = cwd.join(out);
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(Error::input(format!(
            "{}: the output path exists and is not a folder",
            out_dir.display()
        )));
    }
    let sweep_bin = std::env::current_exe()
        .map_err(|e| Error::Internal(format!("cannot find the sweep binary's path: {e}")))?;
    for (what, path) in [
        ("the study file", &study_file),
        ("--out", &out_dir),
        ("the sweep binary", &sweep_bin),
    ] {
        let text = path.to_str().ok_or_else(|| {
            InputError::new(format!(
                "{}: {what}'s path is not UTF-8; a job script cannot name it",
                path.display()
            ))
        })?;
        if text.contains(['\n', '\r']) {
            return Err(Error::input(format!(
                "{what}: the path {text:?} holds a line break; a job script cannot name it"
            )));
        }
    }
    if out_dir.to_string_lossy().contains(['%', '"', '\\']) {
        return Err(Error::input(format!(
            "--out {}: Slurm's log file patterns give '%', '\"' and '\\' a meaning; choose a folder without them",
            out_dir.display()
        )));
    }
    // Its merge job runs `sweep merge --force` into the folder: refuse one that would make
    // it fail at the end (another tool's, or holding other files) before anything is queued.
    crate::folder::check_job_folder(&out_dir)?;
    check_existing_shards(&out_dir.join("shards"), args.tasks, &study.sha256)?;
    Ok(JobSpec {
        study_name: study.name().to_string(),
        planned_runs,
        tasks: args.tasks,
        sweep_bin,
        study_file,
        out_dir,
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task,
        layout: args.layout,
    })
}

/// Slurm's time formats: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S`, or unlimited.
fn is_slurm_time(text: &str) -> bool {
    if ["infinite", "unlimited"].contains(&text.to_ascii_lowercase().as_str()) {
        return true;
    }
    let digits = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit());
    let (days, rest) = match text.split_once('-') {
        Some((d, rest)) => (Some(d), rest),
        None => (None, text),
    };
    let fields: Vec<&str> = rest.split(':').collect();
    days.is_none_or(digits) && fields.len() <= 3 && fields.iter().all(|f| digits(f))
}

/// Refuses shard folders that the new array would not finish correctly: a shard index the
/// array does not have, or a run of another shard count or another study (a task would
/// fail on `--resume`, or merge would refuse, only after the queue wait).
fn check_existing_shards(shards: &Path, tasks: usize, sha256: &str) -> Result<(), InputError> {
    let Ok(entries) = std::fs::read_dir(shards) else {
        return Ok(());
    };
    let advice = format!(
        "remove {} (or choose another --out) to start over",
        shards.display()
    );
    for entry in entries.flatten() {
        let path = entry.path();
        let Some(index) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.parse::<usize>().ok())
        else {
            continue;
        };
        let (count, study) = if let Ok(m) = Manifest::read(&path.join("manifest.json")) {
            (Some(m.shard.count), Some(m.study_sha256))
        } else if let Some(state) = std::fs::read_to_string(path.join(".parts/state.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        {
            (
                state["shard_count"].as_u64().map(|c| c as usize),
                state["study_sha256"].as_str().map(str::to_string),
            )
        } else {
            (None, None)
        };
        if study.as_deref().is_some_and(|s| s != sha256) {
            return Err(InputError::new(format!(
                "{}: holds a run of another (or a changed) study; {advice}",
                path.display()
            )));
        }
        if let Some(count) = count.filter(|&c| c != tasks) {
            return Err(InputError::new(format!(
                "{}: holds shard {index} of {count}, not of --tasks {tasks}; use --tasks {count} to continue it, or {advice}",
                path.display()
            )));
        }
        if index >= tasks && count.is_some() {
            return Err(InputError::new(format!(
                "{}: shard {index} is outside the array 0..{}; {advice}",
                path.display(),
                tasks - 1
            )));
        }
    }
    Ok(())
}

/// A word for bash: as is when plainly safe, else in single quotes.
fn quote(path: &Path) -> Result<String> {
    let text = path
        .to_str()
        .ok_or_else(|| InputError::new(format!("{}: not UTF-8", path.display())))?;
    Ok(shell_word(text))
}

fn shell_word(text: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "/._-+=:,@".contains(c);
    if !text.is_empty() && text.chars().all(plain) {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', r"'\''"))
    }
}

/// A value for an `#SBATCH` line: double-quoted when it holds a space or a quote (sbatch
/// strips the quotes; `job_spec` has refused `"` in the output folder).
fn sbatch_value(text: &str) -> String {
    if text.contains([' ', '\t', '\'']) {
        format!("\"{text}\"")
    } else {
        text.to_string()
    }
}

impl JobSpec {
    fn common_header(&self, job_name: &str, log: &Path) -> String {
        let mut s = String::from("#!/bin/bash\n");
        s += &format!(
            "# Written by `sweep slurm` (chutesweep {}) for study {:?}: {} runs in {} shards.\n",
            env!("CARGO_PKG_VERSION"),
            self.study_name,
            self.planned_runs,
            self.tasks
        );
        s += &format!("#SBATCH --job-name={}\n", sbatch_value(job_name));
        s += &format!(
            "#SBATCH --output={}\n",
            sbatch_value(&log.to_string_lossy())
        );
        if let Some(p) = &self.partition {
            s += &format!("#SBATCH --partition={p}\n");
        }
        if let Some(t) = &self.time {
            s += &format!("#SBATCH --time={t}\n");
        }
        s
    }

    fn logs(&self) -> PathBuf {
        self.out_dir.join("slurm").join("logs")
    }

    /// The job-array script: task K runs shard K of N into `DIR/shards/K`, with `--resume`.
    fn array_script(&self) -> String {
        let n = self.tasks;
        let array = self.out_dir.join("slurm").join("array.sbatch");
        let mut s = self.common_header(&self.study_name, &self.logs().join("%A_%a.out"));
        s += &format!("#SBATCH --array=0-{}\n", n - 1);
        if let Some(c) = self.cpus_per_task {
            s += &format!("#SBATCH --cpus-per-task={c}\n");
        }
        s += &format!(
            "# Submit: sbatch {a}   (then the merge: see merge.sbatch beside this file)\n\
             # A task that failed or was killed: sbatch --array=K {a}\n\
             # resumes shard K from its last finished chunk; then sbatch merge.sbatch again.\n",
            a = shell_word(&array.to_string_lossy())
        );
        s += "set -euo pipefail\n";
        s += &format!(
            "# The shard count is fixed ({n}): a task resubmitted alone is an array of one, so\n\
             # SLURM_ARRAY_TASK_COUNT (what --shard auto reads) would no longer say {n}.\n\
             shard=\"${{SLURM_ARRAY_TASK_ID:?run this script with sbatch}}\"\n\
             echo \"chutesweep: shard $shard/{n} of {name} on $(hostname) (job ${{SLURM_JOB_ID:-?}})\"\n",
            name = self.study_name
        );
        s += "status=0\n";
        s += &format!(
            "{bin} {study} --shard \"$shard/{n}\" --out {shards}/\"$shard\" \\\n    \
             --resume --quiet --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" || status=$?\n",
            bin = shell_word(&self.sweep_bin.to_string_lossy()),
            study = shell_word(&self.study_file.to_string_lossy()),
            shards = shell_word(&self.out_dir.join("shards").to_string_lossy()),
        );
        s += "# Exit 1: the shard is complete but some runs failed (their rows in runs.parquet\n\
              # say why). That is a result, not a task failure: let the merge run.\n\
              if [ \"$status\" -eq 1 ]; then\n  \
              echo \"chutesweep: shard $shard finished; some runs failed (see runs.parquet)\" >&2\n  \
              exit 0\nfi\nexit \"$status\"\n";
        s
    }

    /// The merge script: `sweep merge --out DIR --force --layout L DIR/shards/0 ...
    /// DIR/shards/N-1`, the shard folders listed by a loop (short for any N).
    fn merge_script(&self) -> String {
        let mut s = self.common_header(
            &format!("{}-merge", self.study_name),
            &self.logs().join("merge_%j.out"),
        );
        let array = self.out_dir.join("slurm").join("array.sbatch");
        let merge = self.out_dir.join("slurm").join("merge.sbatch");
        s += &format!(
            "# Submit after the array: sbatch --dependency=afterok:ARRAY_JOB_ID {m}\n\
             # or, once every shard has finished, alone: sbatch {m}\n\
             # It refuses a missing or unfinished shard (resubmit it: sbatch --array=K {a}).\n\
             # It streams the shards, so its memory does not grow with their number.\n",
            m = shell_word(&merge.to_string_lossy()),
            a = shell_word(&array.to_string_lossy())
        );
        s += "set -euo pipefail\nstatus=0\n";
        s += &format!(
            "shards=()\nfor ((k = 0; k < {n}; k++)); do shards+=({dir}/\"$k\"); done\n",
            n = self.tasks,
            dir = shell_word(&self.out_dir.join("shards").to_string_lossy())
        );
        s += &format!(
            "{} merge --out {} --force --layout {} \"${{shards[@]}}\" || status=$?\n",
            shell_word(&self.sweep_bin.to_string_lossy()),
            shell_word(&self.out_dir.to_string_lossy()),
            self.layout_name()
        );
        s += "# Exit 1: merged, with failed runs among them (their rows say why).\n\
              if [ \"$status\" -eq 1 ]; then exit 0; fi\nexit \"$status\"\n";
        s
    }

    fn layout_name(&self) -> &'static str {
        match self.layout {
            crate::dataset::LayoutChoice::Auto => "auto",
            crate::dataset::LayoutChoice::File => "file",
            crate::dataset::LayoutChoice::Dataset => "dataset",
        }
    }
}

/// Writes `DIR/slurm/array.sbatch` and `DIR/slurm/merge.sbatch` (atomically) and creates
/// the log and shard folders (Slurm does not create a log file's folder; a task whose log
/// cannot be opened fails without a word).
fn write_scripts(spec: &JobSpec) -> Result<Scripts> {
    let slurm_dir = spec.out_dir.join("slurm");
    crate::folder::mark_study_folder(&spec.out_dir)?;
    for dir in [spec.logs(), spec.out_dir.join("shards")] {
        std::fs::create_dir_all(&dir).on(&dir, "create")?;
    }
    let scripts = Scripts {
        array: slurm_dir.join("array.sbatch"),
        merge: slurm_dir.join("merge.sbatch"),
    };
    write_script(&scripts.array, &spec.array_script())?;
    write_script(&scripts.merge, &spec.merge_script())?;
    Ok(scripts)
}

fn write_script(path: &Path, text: &str) -> Result<()> {
    let tmp = crate::output::temporary_path(path);
    let result = (|| -> std::io::Result<()> {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(text.as_bytes())?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            file.set_permissions(std::fs::Permissions::from_mode(0o755))?;
        }
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.on(path, "write")
}

/// Submits the array, then the merge held by `--dependency=afterok:<array>`, with the
/// `sbatch` program `sbatch`. Errors (no sbatch, a refused submission) are plain errors
/// (exit 3) that say what was and was not submitted.
pub fn submit(scripts: &Scripts, sbatch: &OsStr) -> Result<Submitted> {
    let array_job = run_sbatch(
        sbatch,
        &[OsStr::new("--parsable"), scripts.array.as_os_str()],
    )
    .map_err(|e| Error::Internal(format!("the job array was not submitted: {}", e.chain())))?;
    let dependency = format!("--dependency=afterok:{array_job}");
    let merge_job = run_sbatch(
        sbatch,
        &[
            OsStr::new("--parsable"),
            OsStr::new(&dependency),
            scripts.merge.as_os_str(),
        ],
    )
    .map_err(|e| {
        Error::Internal(format!(
            "array job {array_job} is submitted, but the merge job was not; submit it by hand \
             (sbatch {dependency} {}) or cancel the array (scancel {array_job}): {}",
            scripts.merge.display(),
            e.chain()
        ))
    })?;
    Ok(Submitted {
        array_job,
        merge_job,
    })
}

/// Runs `sbatch ARGS` and returns the job id it printed (`--parsable`: `id[;cluster]`).
fn run_sbatch(sbatch: &OsStr, args: &[&OsStr]) -> Result<String> {
    let shown = || {
        std::iter::once(sbatch)
            .chain(args.iter().copied())
            .map(|a| a.to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let output = match Command::new(sbatch).args(args).output() {
        Ok(o) => o,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(Error::Internal(format!(
                "{}: not found on PATH; --submit needs the Slurm client (sbatch) on this machine \
             (a cluster's login node); the scripts are written, submit them there as shown \
             without --submit",
                sbatch.to_string_lossy()
            )))
        }
        Err(e) => return Err(Error::Internal(format!("cannot run {}: {e}", shown()))),
    };
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        return Err(Error::Internal(format!(
            "{} failed ({}): {}",
            shown(),
            output
                .status
                .code()
                .map_or("killed by a signal".to_string(), |c| format!("exit {c}")),
            stderr.trim()
        )));
    }
    let id = stdout
        .lines()
        .next()
        .unwrap_or("")
        .split(';')
        .next()
        .unwrap_or("")
        .trim();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(Error::Internal(format!(
            "{} printed {:?}, not a job id{}",
            shown(),
            stdout.trim(),
            if stderr.trim().is_empty() {
                String::new()
            } else {
                format!(" ({})", stderr.trim())
            }
        )));
    }
    Ok(id.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(out: &str) -> JobSpec {
        JobSpec {
            study_name: "pm".into(),
            planned_runs: 200,
            tasks: 4,
            sweep_bin: "/opt/chute sweep/bin/sweep".into(),
            study_file: "/data/pm.toml".into(),
            out_dir: out.into(),
            partition: Some("short".into()),
            time: Some("00:30:00".into()),
            cpus_per_task: Some(4),
            layout: crate::dataset::LayoutChoice::Auto,
        }
    }

    #[test]
    fn the_array_runs_shard_k_of_n_resumably() {
        let s = spec("/data/res/pm").array_script();
        for line in [
            "#SBATCH --array=0-3\n",
            "#SBATCH --output=/data/res/pm/slurm/logs/%A_%a.out\n",
            "#SBATCH --partition=short\n",
            "#SBATCH --time=00:30:00\n",
            "#SBATCH --cpus-per-task=4\n",
            "'/opt/chute sweep/bin/sweep' /data/pm.toml --shard \"$shard/4\" --out /data/res/pm/shards/\"$shard\" \\\n    --resume --quiet --threads \"${SLURM_CPUS_PER_TASK:-1}\" || status=$?\n",
        ] {
            assert!(s.contains(line), "{line:?} missing from\n{s}");
        }
        assert!(s.starts_with("#!/bin/bash\n"));
    }

    #[test]
    fn the_merge_names_every_shard_in_order() {
        let s = spec("/data/it's/pm").merge_script();
        assert!(
            s.contains("#SBATCH --output=\"/data/it's/pm/slurm/logs/merge_%j.out\"\n"),
            "{s}"
        );
        assert!(
            s.contains(
                "shards=()\nfor ((k = 0; k < 4; k++)); do shards+=('/data/it'\\''s/pm/shards'/\"$k\"); done\n"
            ),
            "{s}"
        );
        assert!(
            s.contains(
                "merge --out '/data/it'\\''s/pm' --force --layout auto \"${shards[@]}\" || status=$?\n"
            ),
            "{s}"
        );
    }

    /// The loop lists shards 0..N-1 in order: run it with bash.
    #[test]
    fn the_merge_loop_expands_to_every_shard() {
        let mut spec = spec("/data/pm");
        spec.tasks = 500;
        let script = spec.merge_script();
        let start = script.find("shards=()").unwrap();
        let end = script[start..].find("done\n").unwrap() + start + 5;
        let listing = format!("{}printf '%s\\n' \"${{shards[@]}}\"\n", &script[start..end]);
        let out = std::process::Command::new("bash")
            .args(["-c", &listing])
            .output()
            .unwrap();
        let lines: Vec<String> = String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(str::to_string)
            .collect();
        let expected: Vec<String> = (0..500).map(|k| format!("/data/pm/shards/{k}")).collect();
        assert_eq!(lines, expected);
        assert!(script.lines().count() < 30, "{script}");
    }

    #[test]
    fn slurm_time_formats() {
        for ok in [
            "30",
            "30:00",
            "02:00:00",
            "1-12",
            "1-12:30",
            "1-12:30:00",
            "UNLIMITED",
        ] {
            assert!(is_slurm_time(ok), "{ok}");
        }
        for bad in ["", "1h", "1:2:3:4", "-1", "1-", "a-1", "10 min"] {
            assert!(!is_slurm_time(bad), "{bad}");
        }
    }

    #[test]
    fn shell_words() {
        assert_eq!(shell_word("/a/b-c_d.toml"), "/a/b-c_d.toml");
        assert_eq!(shell_word("/a b"), "'/a b'");
        assert_eq!(shell_word("/a'b"), "'/a'\\''b'");
        assert_eq!(shell_word("/a$b"), "'/a$b'");
    }

    #[test]
    fn a_missing_sbatch_is_a_clear_error() {
        let scripts = Scripts {
            array: "/nonexistent/array.sbatch".into(),
            merge: "/nonexistent/merge.sbatch".into(),
        };
        let e = submit(&scripts, OsStr::new("sbatch-that-is-not-there")).unwrap_err();
        let text = e.chain();
        assert!(text.contains("not found on PATH"), "{text}");
        assert!(text.contains("not submitted"), "{text}");
    }
}
