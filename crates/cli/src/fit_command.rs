//! The `fit` command line. Exit codes: 0 every target met; 1 finished without meeting every
//! target (best found written, and said so); 2 bad input, or an output folder another
//! process is using; 3 any other error. Results go to standard output, through
//! `sweep::console` (a closed pipe is not an error).

use crate::exit::{error_exit, finish_output, usage_error};
use clap::{Parser, Subcommand};
use fit::calibrate::{calibrate, FitOptions};
use fit::config::Calibration;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use sweep::{errln, outln};

/// Calibrate parachute coefficients until simulated behaviour matches a target.
#[derive(Debug, Parser)]
#[command(name = "fit", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a calibration (the default: `fit FILE.toml` means `fit run FILE.toml`).
    Run {
        /// The calibration file.
        file: PathBuf,
        /// Output folder (default: results/<fit name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue an interrupted calibration.
        #[arg(long, conflicts_with = "force")]
        resume: bool,
        /// Replace an existing output folder.
        #[arg(long)]
        force: bool,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// After the search, sample the parameters given the targets on the surrogates,
        /// check the draws on the real model and rank the candidate observations
        /// (posterior.parquet, posterior-corner.png/.svg, fit.json's `posterior`).
        #[arg(long)]
        posterior: bool,
    },
    /// Check a calibration file without running it.
    Validate {
        /// The calibration file.
        file: PathBuf,
    },
}

/// Runs the CLI with `args` (including the program name).
pub fn main_with_args(mut args: Vec<String>) -> ExitCode {
    const SUBCOMMANDS: [&str; 7] = ["run", "validate", "help", "-h", "--help", "-V", "--version"];
    if args
        .get(1)
        .is_some_and(|a| !SUBCOMMANDS.contains(&a.as_str()))
    {
        args.insert(1, "run".into());
    }
    let cli = match Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) => return usage_error(e),
    };
    finish_output(dispatch(cli.command).unwrap_or_else(error_exit))
}

/// The posterior's summary: the table in words, the real-model check, the candidates.
fn print_posterior(p: &fit::posterior::PosteriorReport) {
    outln!("posterior: {} draws on the surrogates", p.draws);
    for line in &p.table {
        outln!("  {line}");
    }
    let c = &p.real_check;
    outln!(
        "  checked on the real model: {} draws re-run, {} meet every target of the likelihood, {} failed",
        c.draws,
        c.meet_targets,
        c.failed
    );
    for col in c.columns.iter().filter(|col| col.in_likelihood) {
        outln!(
            "    surrogate error of {}: RMSE {:.4} ({:.2} of its tolerance)",
            col.column,
            col.rmse,
            col.rmse_over_tolerance
        );
    }
    if !p.candidates.is_empty() {
        outln!("  which added observation would fix what is loose (predicted sd over today's, mean over the loose parameters):");
        for cand in &p.candidates {
            outln!(
                "    {}. {} (+- {}): {:.2}{}",
                cand.rank,
                cand.name,
                cand.tolerance,
                cand.mean_ratio_over_loose,
                if cand.would_fix.is_empty() {
                    String::new()
                } else {
                    format!(", would fix {}", cand.would_fix.join(", "))
                }
            );
        }
    }
    for w in &p.warnings {
        errln!("warning: posterior: {w}");
    }
}

fn dispatch(command: Command) -> sweep::error::Result<ExitCode> {
    match command {
        Command::Validate { file } => {
            let cal = Calibration::load(&file)?;
            outln!(
                "{}: ok: solver {}, {} parameter(s), {} target value(s), {} scenario(s), {} candidate observation(s), at most {} evaluations ({} simulation runs)",
                file.display(),
                cal.section.solver.name(),
                cal.parameters.len(),
                cal.residual_count(),
                cal.scenarios.len(),
                cal.candidates.len(),
                cal.section.max_evaluations,
                cal.section.max_evaluations * cal.runs_per_evaluation()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Run {
            file,
            out,
            resume,
            force,
            quiet,
            threads,
            posterior,
        } => {
            let cal = Calibration::load(&file)?;
            // The same bound as `sweep --threads`, before any run.
            let threads = Some(sweep::study::limits::worker_threads(threads)?);
            let out_dir = out.unwrap_or_else(|| Path::new("results").join(&cal.section.name));
            let report = calibrate(
                &cal,
                &FitOptions {
                    out_dir: out_dir.clone(),
                    resume,
                    force,
                    quiet,
                    threads,
                    posterior,
                },
            )?;
            if !quiet {
                outln!(
                    "{}: {} after {} evaluations ({} simulation runs)",
                    report.name,
                    report.termination,
                    report.evaluations,
                    report.simulation_runs
                );
                for t in &report.targets {
                    let goal = match (t.value, t.at_least, t.at_most) {
                        (Some(v), _, _) => format!("{v:.4} +- {}", t.tolerance),
                        (None, Some(lo), Some(hi)) => format!("in [{lo}, {hi}]"),
                        (None, Some(lo), None) => format!(">= {lo}"),
                        (None, None, Some(hi)) => format!("<= {hi}"),
                        (None, None, None) => "-".into(),
                    };
                    outln!(
                        "  {:<34} target {:>22} achieved {:>10}  {}",
                        t.column,
                        goal,
                        t.achieved.map_or("-".to_string(), |a| format!("{a:.4}")),
                        if t.within_tolerance { "ok" } else { "NOT MET" }
                    );
                }
                for (path, value) in &report.parameters {
                    outln!("  {path} = {value:.6}");
                }
                if let Some(p) = &report.posterior {
                    print_posterior(p);
                }
                outln!("  -> {}", out_dir.display());
            }
            if report.best_evaluation.is_none() {
                errln!(
                    "error: every one of the {} evaluations failed, most often: {}; no calibrated parachute was written",
                    report.evaluations,
                    report.failures.first().map_or("-", |f| f.reason.as_str())
                );
            } else if !report.targets_met && !quiet {
                errln!("warning: not every target was reached; best.toml holds the best coefficients found");
            }
            Ok(if report.targets_met {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
    }
}
