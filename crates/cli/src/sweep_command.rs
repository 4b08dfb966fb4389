//! The `sweep` command line. Exit codes: 0 all runs ok; 1 the study ran but some runs
//! failed (their rows say why); 2 bad input, or an output folder another process is using
//! (nothing was run or written); 3 any other error (I/O, a full disk, an internal fault).
//! Results go to standard output (a closed pipe is not an error: `sweep::console`),
//! progress, warnings and errors to standard error.

use crate::exit::{error_exit, finish_output, usage_error};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use sweep::error::Result;
use sweep::merge::merge;
use sweep::paths;
use sweep::plan::Shard;
use sweep::runner::{run_study, RunOptions};
use sweep::study::{InputError, Study, StudyModel};
use sweep::summary::Summary;
use sweep::{errln, outln};

/// Parameter sweeps, sensitivity studies and reproductions of high-altitude parachute
/// descents through wind shear (after Ammons, NASA contract NAS 1-4537).
#[derive(Debug, Parser)]
#[command(name = "sweep", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a study (the default: `sweep STUDY.toml` means `sweep run STUDY.toml`).
    Run(RunArgs),
    /// List every sweepable path of a study's case with its base value and unit.
    Params {
        /// The study file.
        study: PathBuf,
    },
    /// Check a study file without running it and print the planned number of runs.
    Validate {
        /// The study file.
        study: PathBuf,
    },
    /// Write a Slurm job array (one task per shard) and its merge job into the output
    /// folder; with --submit, submit both.
    Slurm(sweep::slurm::SlurmArgs),
    /// Join the output folders of a sharded study into one.
    Merge {
        /// Where the merged tables go.
        #[arg(long)]
        out: PathBuf,
        /// Replace merged tables already in --out.
        #[arg(long)]
        force: bool,
        /// Don't print the summary (OUT/summary.json is written all the same).
        #[arg(long, short)]
        quiet: bool,
        /// Merged tables as one file each (runs.parquet), as partitioned datasets
        /// (runs/part-00000.parquet, ...), or auto: datasets above 2^24 runs.
        #[arg(long, value_enum, default_value_t)]
        layout: sweep::dataset::LayoutChoice,
        /// The shard folders (each holding a manifest.json).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
    /// Write DIR/report/ (report.md, figures, and for campaigns correlation.parquet) for
    /// the finished study in DIR.
    Report {
        /// The output folder of a finished study.
        dir: PathBuf,
        /// Another finished campaign folder whose runs join the tables and figures (e.g.
        /// the DGB beside the hemisphere); repeatable.
        #[arg(long = "with", value_name = "DIR")]
        with: Vec<PathBuf>,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write DIR/view.html, one self-contained page to review the finished study in DIR in
    /// a browser (parallel coordinates, scatter, the selected runs, one run up close).
    View {
        /// The output folder of a finished study.
        dir: PathBuf,
        /// Most runs whose trajectories the page holds for "one run up close".
        #[arg(long, value_name = "N", default_value_t = report::view::DEFAULT_TRAJECTORY_RUNS)]
        trajectories: usize,
        /// Print nothing on success.
        #[arg(long, short)]
        quiet: bool,
    },
}

#[derive(Debug, clap::Args)]
struct RunArgs {
    /// The study file.
    study: PathBuf,
    /// Output folder (default: results/<study name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar, no summary (DIR/summary.json is written all the same).
    #[arg(long, short)]
    quiet: bool,
    /// Continue an interrupted run in the output folder.
    #[arg(long, conflicts_with = "force")]
    resume: bool,
    /// Replace an existing output folder.
    #[arg(long)]
    force: bool,
    /// Run only shard K of N ("K/N", 0-based), or "auto" from SLURM_ARRAY_TASK_ID /
    /// SLURM_ARRAY_TASK_COUNT or Kubernetes' JOB_COMPLETION_INDEX (with --shard-count).
    #[arg(long)]
    shard: Option<String>,
    /// Number of shards for --shard auto with JOB_COMPLETION_INDEX.
    #[arg(long)]
    shard_count: Option<usize>,
    /// Tables as one file each (runs.parquet), as partitioned datasets
    /// (runs/part-00000.parquet, ...), or auto: datasets above 2^24 runs.
    #[arg(long, value_enum, default_value_t)]
    layout: sweep::dataset::LayoutChoice,
}

const SUBCOMMANDS: [&str; 11] = [
    "run", "slurm", "params", "validate", "merge", "report", "view", "help", "-h", "--help", "-V",
];

/// Runs the CLI with `args` (including the program name) and returns the exit code.
pub fn main_with_args(mut args: Vec<String>) -> ExitCode {
    if let Some(first) = args.get(1) {
        if !SUBCOMMANDS.contains(&first.as_str()) && first != "--version" {
            args.insert(1, "run".into());
        }
    }
    let cli = match Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) => return usage_error(e),
    };
    finish_output(dispatch(cli.command).unwrap_or_else(error_exit))
}

/// Resolves `--shard` into a shard.
fn resolve_shard(
    shard: Option<&str>,
    shard_count: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Shard, InputError> {
    let number = |name: &str| -> Result<Option<usize>, InputError> {
        match env(name) {
            None => Ok(None),
            Some(v) => v.trim().parse().map(Some).map_err(|_| {
                InputError::new(format!("--shard auto: {name}={v:?} is not a whole number"))
            }),
        }
    };
    match shard {
        None => Ok(Shard::WHOLE),
        Some("auto") => {
            if let (Some(id), Some(count)) = (
                number("SLURM_ARRAY_TASK_ID")?,
                number("SLURM_ARRAY_TASK_COUNT")?,
            ) {
                let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
                let index = id.checked_sub(min).ok_or_else(|| {
                    InputError::new(format!("--shard auto: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"))
                })?;
                return Shard::parse(&format!("{index}/{count}")).map_err(|e| {
                    InputError::new(format!("{e} (from SLURM_ARRAY_TASK_ID={id}, SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_COUNT={count}; the array must be contiguous)"))
                });
            }
            if let Some(index) = number("JOB_COMPLETION_INDEX")? {
                let count = shard_count.ok_or_else(|| {
                    InputError::new("--shard auto: JOB_COMPLETION_INDEX is set; give the number of shards with --shard-count (the Job's completions)")
                })?;
                return Shard::parse(&format!("{index}/{count}"));
            }
            Err(InputError::new(
                "--shard auto: neither SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT (a Slurm job array) nor JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) is set; give --shard K/N",
            ))
        }
        Some(text) => Shard::parse(text),
    }
}

/// Prints the summary that `sweep` or `sweep merge` wrote into `dir`, then the next command.
fn print_summary(dir: &Path) {
    match Summary::read(dir) {
        Ok(summary) => {
            for line in summary.lines() {
                outln!("{line}");
            }
            outln!("next: {}", summary.next);
        }
        Err(e) => errln!("warning: no summary to show: {}", e.chain()),
    }
}

fn dispatch(command: Command) -> Result<ExitCode> {
    match command {
        Command::Run(a) => {
            let study = Study::load(&a.study)?;
            let shard =
                resolve_shard(a.shard.as_deref(), a.shard_count, |k| std::env::var(k).ok())?;
            let out_dir = a
                .out
                .unwrap_or_else(|| Path::new("results").join(study.name()));
            let options = RunOptions {
                out_dir: out_dir.clone(),
                threads: a.threads,
                quiet: a.quiet,
                resume: a.resume,
                force: a.force,
                shard,
                layout: a.layout,
            };
            let counts = run_study(&study, &options)?;
            if !a.quiet {
                outln!(
                    "{}: {} runs ({} ok, {} failed{}) -> {}",
                    study.name(),
                    counts.planned,
                    counts.ok,
                    counts.failed,
                    if counts.resumed > 0 {
                        format!(", {} resumed", counts.resumed)
                    } else {
                        String::new()
                    },
                    out_dir.display()
                );
                print_summary(&out_dir);
            }
            Ok(if counts.failed > 0 {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            })
        }
        Command::Params { study } => {
            let study = Study::load(&study)?;
            let base = study.model.base();
            let leaves = paths::leaves(base);
            let width = leaves.iter().map(|(p, _)| p.len()).max().unwrap_or(4);
            outln!("{:width$}  {:>24}  unit", "path", "base value");
            for (path, value) in leaves {
                let shown = match &value {
                    toml::Value::String(s) => s.clone(),
                    other => other.to_string(),
                };
                outln!("{path:width$}  {shown:>24}  {}", paths::unit_of(&path));
            }
            if matches!(study.model, StudyModel::Ishigami { .. }) {
                outln!("(model = \"ishigami\": inputs x1, x2, x3 on [-pi, pi]; metric y)");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate { study } => {
            let study = Study::load(&study)?;
            sweep::plan::Plan::new(&study)?;
            outln!(
                "{}: ok: sampler {}, {} parameter(s), {} metric(s), {} planned run(s)",
                study.file.display(),
                study.sampler.name(),
                study.parameters.len(),
                study.metrics.len(),
                study.planned_runs()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Slurm(args) => sweep::slurm::slurm(&args).map(|()| ExitCode::SUCCESS),
        Command::Merge {
            out,
            force,
            quiet,
            layout,
            shards,
        } => {
            let counts = merge(&shards, &out, force, quiet, layout)?;
            if !quiet {
                outln!(
                    "merged {} shard(s): {} runs ({} ok, {} failed) -> {}",
                    shards.len(),
                    counts.planned,
                    counts.ok,
                    counts.failed,
                    out.display()
                );
                print_summary(&out);
            }
            Ok(if counts.failed > 0 {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            })
        }
        Command::Report { dir, with, quiet } => {
            let outcome = report::report(&dir, &with)?;
            if !quiet {
                outln!(
                    "{} report: {} figure(s) -> {}",
                    match outcome.kind {
                        sweep::study::ReportKind::Campaign => "campaign",
                        sweep::study::ReportKind::Metrics => "metrics",
                    },
                    outcome.figures,
                    outcome.dir.join("report.md").display()
                );
                outln!("{}", outcome.view.summary());
            }
            if !quiet && !outcome.kept.is_empty() {
                errln!(
                    "note: kept what the report did not write in {}: {}",
                    outcome.dir.display(),
                    sweep::owned::shown(&outcome.kept)
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::View {
            dir,
            trajectories,
            quiet,
        } => {
            let options = report::view::ViewOptions {
                max_trajectory_runs: trajectories,
            };
            let v = report::view::view(&dir, &options)?;
            if !quiet {
                outln!("{}", v.summary());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
