//! `sweep report DIR`: a finished study's folder turned into `DIR/report/`: `report.md`,
//! `figures/*.png` and `*.svg`, and for campaign studies `correlation.parquet`.
//!
//! Two kinds, chosen by the study's `[study] report` key ([`ReportKind`]):
//! - **campaign** (the report's 50 data runs, Section II): every run's trajectory reduced as
//!   Section III and Appendix B do ([`campaign`]), our numbers set beside the report's
//!   (slope 1.00777 and S = 47 ft for the disc-gap-band, 0.94938 and 161 ft for the
//!   hemisphere; a 7 s coning period; C_D,eff about 0.8 at 230,000 ft and 1.5 at 150,000 ft)
//!   and its Figs. 4 to 16 redrawn ([`campaign_figures`]). Other campaign folders given with
//!   `--with` join the same tables and figures (the rigid-body DGB and hemisphere are two
//!   studies, yet Figs. 4, 10 and 16 compare them).
//! - **metrics** (any other study): each metric against each parameter and the sensitivity
//!   indices ([`metrics_figures`]), from `runs.parquet` alone (plus a few trajectories).
//!
//! Either way it also writes `DIR/view.html` ([`view`], also `sweep view DIR`): the page to
//! explore every run in a browser, linked from report.md.
//!
//! One job per file: [`load`] finds a finished study, [`campaign`] reduces, [`tables`] writes
//! the correlation table, [`plot`] draws, [`markdown`] writes report.md, [`files`] makes
//! every write atomic. A folder without a finished study is an [`InputError`] (exit 2).

pub mod campaign;
pub mod campaign_figures;
pub mod files;
pub mod load;
pub mod markdown;
pub mod metrics_figures;
pub mod plot;
pub mod posterior_figures;
pub mod tables;
pub mod view;

use campaign_figures::Entry;
use files::{write_atomic, Staging};
use load::Finished;
use std::path::{Path, PathBuf};
use sweep::error::Result;
use sweep::folder::{lock_existing, Access, STUDY};
use sweep::study::{InputError, ReportKind};

/// What a report wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOutcome {
    /// `DIR/report`.
    pub dir: PathBuf,
    /// The kind of report.
    pub kind: ReportKind,
    /// Figures drawn (each as a PNG and an SVG).
    pub figures: usize,
    /// The interactive page written beside the report (`DIR/view.html`).
    pub view: view::ViewOutcome,
    /// Entries of `DIR/report` the report did not write and kept (relative to it).
    pub kept: Vec<String>,
}

fn render_all(entries: &[Entry], staging: &Staging) -> Result<()> {
    let dir = staging.figures();
    for e in entries {
        plot::render(&e.figure, &dir)?;
    }
    Ok(())
}

/// Writes the report of the finished study in `dir` into `dir/report/`, joining the
/// campaign folders `with` (campaign reports only).
pub fn report(dir: &Path, with: &[PathBuf]) -> Result<ReportOutcome> {
    // The report writes DIR/report/: DIR is ours alone meanwhile; --with folders are read.
    let mut locks = vec![lock_existing(dir, Access::Write, &STUDY)?];
    let main = Finished::load(dir)?;
    let kind = main.report_kind();
    if kind != ReportKind::Campaign && !with.is_empty() {
        return Err(InputError::new(format!(
            "--with: {} is not a campaign study (its [study] report is not \"campaign\"); --with joins campaign folders only",
            dir.display()
        ))
        .into());
    }
    let mut folders = vec![main];
    let mut seen = vec![std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf())];
    for other in with {
        let key = std::fs::canonicalize(other).unwrap_or_else(|_| other.clone());
        if seen.contains(&key) {
            return Err(InputError::new(format!(
                "--with {}: given twice (its runs would count twice)",
                other.display()
            ))
            .into());
        }
        seen.push(key);
        locks.push(lock_existing(other, Access::Read, &STUDY)?);
        let f = Finished::load(other)?;
        if f.report_kind() != ReportKind::Campaign {
            return Err(InputError::new(format!(
                "--with {}: not a campaign study (its [study] report is not \"campaign\")",
                other.display()
            ))
            .into());
        }
        folders.push(f);
    }
    let staging = Staging::new(&dir.join("report"))?;
    let mut campaign_reduced = None;
    let figures = match kind {
        ReportKind::Campaign => {
            let reduced = campaign::reduce(&folders)?;
            if reduced.runs.is_empty() {
                return Err(InputError::new(format!(
                    "{}: no run could be reduced ({}); nothing to report",
                    dir.display(),
                    reduced
                        .sources
                        .iter()
                        .flat_map(|s| s.skipped.iter().map(|(id, why)| format!("run {id}: {why}")))
                        .take(3)
                        .collect::<Vec<_>>()
                        .join("; ")
                ))
                .into());
            }
            tables::write_correlation(&reduced, &staging.dir)?;
            let entries = campaign_figures::figures(&reduced);
            render_all(&entries, &staging)?;
            write_atomic(
                &staging.dir.join("report.md"),
                with_view_link(markdown::campaign(&reduced, &entries)).as_bytes(),
            )?;
            campaign_reduced = Some(reduced);
            entries.len()
        }
        ReportKind::Metrics => {
            let f = &folders[0];
            let statuses = f.statuses()?;
            let ok_ids: Vec<u64> = statuses.iter().filter(|s| s.1).map(|s| s.0).collect();
            let failures: Vec<(u64, String)> = statuses
                .iter()
                .filter(|s| !s.1)
                .map(|s| (s.0, s.2.clone().unwrap_or_default()))
                .collect();
            let entries = metrics_figures::figures(f, &ok_ids)?;
            render_all(&entries, &staging)?;
            let names = metrics_figures::metric_names(f);
            write_atomic(
                &staging.dir.join("report.md"),
                with_view_link(markdown::metrics(f, &names, &failures, &entries)).as_bytes(),
            )?;
            entries.len()
        }
    };
    let (out, kept) = staging.finish()?;
    // The interactive page beside the report, from the same reduction.
    let page = view::write_view(
        &folders[0],
        campaign_reduced.as_ref().map(Ok),
        &view::ViewOptions::default(),
    )?;
    drop(locks);
    Ok(ReportOutcome {
        dir: out,
        kind,
        figures,
        view: page,
        kept,
    })
}

/// report.md with a paragraph after its title that points to the study's `view.html`.
fn with_view_link(markdown: String) -> String {
    let link = format!(
        "To explore every run (brush ranges of parameters and metrics, the runs they select, \
         one run up close), open [`{0}`](../{0}) in a browser: one self-contained page, \
         written with this report (or alone by `sweep view DIR`), that works offline.\n\n",
        view::FILE_NAME
    );
    match markdown.find("\n\n") {
        Some(at) => format!("{}{link}{}", &markdown[..at + 2], &markdown[at + 2..]),
        None => format!("{markdown}\n\n{link}"),
    }
}
