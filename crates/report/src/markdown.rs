//! `report.md`: one file a reviewer opens to see a study. For a campaign, our numbers beside
//! the report's with the difference (Section III table; Sections I and II); for any study,
//! its set-up, a summary of every metric, the sensitivity table and every figure, linked.

use crate::campaign::{Campaign, Group, CD_EFF_ALTITUDES_FT};
use crate::campaign_figures::{group_label, Entry};
use crate::load::Finished;
use crate::tables::CORRELATION_COLUMNS;
use polars::prelude::*;
use std::fmt::Write;

fn opt(v: Option<f64>, decimals: usize) -> String {
    v.filter(|x| x.is_finite())
        .map_or("-".into(), |x| format!("{x:.decimals$}"))
}

/// "ours - theirs", signed, with the relative difference when the reference is not zero.
fn difference(ours: Option<f64>, theirs: Option<f64>, decimals: usize) -> String {
    match (ours, theirs) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() => {
            let rel = if b != 0.0 {
                format!(" ({:+.1} %)", 100.0 * (a - b) / b)
            } else {
                String::new()
            };
            format!("{:+.decimals$}{rel}", a - b)
        }
        _ => "-".into(),
    }
}

fn figure_section(out: &mut String, entries: &[Entry]) {
    for e in entries {
        let stem = &e.figure.stem;
        let heading = if e.report_figure.is_empty() {
            e.figure.title.clone()
        } else {
            format!("{} equivalent: {}", e.report_figure, e.figure.title)
        };
        let _ = writeln!(out, "### {heading}\n");
        let _ = writeln!(out, "![{}](figures/{stem}.png)\n", e.figure.title);
        let _ = writeln!(out, "{} ([SVG](figures/{stem}.svg))\n", e.caption);
    }
}

fn correlation_row(out: &mut String, g: &Group) {
    let c = g.correlation;
    let p = g.published;
    let _ = writeln!(
        out,
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
        g.parachute,
        g.model,
        c.map_or(0, |c| c.n),
        opt(c.map(|c| c.slope), 5),
        opt(p.map(|p| p.slope), 5),
        difference(c.map(|c| c.slope), p.map(|p| p.slope), 5),
        opt(c.map(|c| c.standard_error_ft), 0),
        opt(p.map(|p| p.standard_error_ft), 0),
        difference(
            c.map(|c| c.standard_error_ft),
            p.map(|p| p.standard_error_ft),
            0
        ),
        opt(c.and_then(|c| c.ols.map(|l| l.slope)), 5),
        opt(c.and_then(|c| c.ols.map(|l| l.intercept)), 0),
    );
}

/// report.md of a campaign.
pub fn campaign(c: &Campaign, entries: &[Entry]) -> String {
    let mut out = String::new();
    let names: Vec<&str> = c.sources.iter().map(|s| s.study_name.as_str()).collect();
    let _ = writeln!(
        out,
        "# Reproduction of Ammons (NAS 1-4537): {}\n",
        names.join(" + ")
    );
    let _ = writeln!(
        out,
        "Written by `sweep report` (chutesweep {}) from the finished studies below; see \
         `docs/reproduction.md` for what each number means and every assumption behind it.\n",
        sweep::output::TOOL_VERSION
    );
    let _ = writeln!(
        out,
        "| folder | study | study file | runs | reduced |\n|---|---|---|---|---|"
    );
    for (i, s) in c.sources.iter().enumerate() {
        let reduced = c.runs.iter().filter(|r| r.source == i).count();
        let _ = writeln!(
            out,
            "| `{}` | {} | `{}` | {} | {} |",
            s.dir.display(),
            s.study_name,
            s.study_file,
            s.runs,
            reduced
        );
    }
    out.push('\n');
    for s in &c.sources {
        if !s.unchanged {
            let _ = writeln!(
                out,
                "> **Warning:** {} or a file it loads changed after the study ran (SHA-256 differs); the runs were rebuilt from the files as they are now.\n",
                s.study_file
            );
        }
        for (id, why) in &s.skipped {
            let _ = writeln!(out, "> Run {id} of {} not reduced: {why}\n", s.study_name);
        }
    }

    let _ = writeln!(out, "## Correlation (Section III, Figs. 14 and 15)\n");
    let _ = writeln!(
        out,
        "x = Vz^2/g, y = |E| / |dVw/dh| at every steady-state point of the 25 wind fields; \
         slope of the least-squares line through the origin; S = sqrt(mean((y - x)^2)) about \
         y = x, as the report defines it. The report's numbers are those of its 6-DOF runs; on \
         point-mass rows they are shown for scale (Appendix A's theory there is slope 1). Also \
         in `correlation.parquet` (columns {}).\n",
        CORRELATION_COLUMNS
            .iter()
            .map(|c| format!("`{c}`"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        out,
        "| parachute | model | points | slope | report | difference | S (ft) | report (ft) | difference (ft) | slope with intercept | intercept (ft) |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for g in &c.groups {
        correlation_row(&mut out, g);
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "Steady-state rule: at each wind inflection, the last 1-s sample above it, kept only \
         when at least 3 local time constants (the integral of g/|Vz| dt, Appendix A's \
         \"about 3 Vz^2/g\") have passed since the previous inflection; a coning run's E1 is \
         first cleared of its coning sinusoid by Appendix B's three-point filter with the \
         period found in E2.\n"
    );

    let _ = writeln!(
        out,
        "## Coning and effective drag (Section II; Section I, conclusion 5)\n"
    );
    let _ = writeln!(
        out,
        "Over the band {:.0} to {:.0} ft. The coning period is Appendix B's, from E2; the \
         half-angle is the mean angle of b3 from the vertical; C_D,eff = W / (rho Vz^2 S / 2) \
         is averaged over one coning period around each altitude when the canopy cones, and \
         over 10 s otherwise. Means over the runs.\n",
        c.runs.first().map_or(f64::NAN, |r| r.band_ft[1]),
        c.runs.first().map_or(f64::NAN, |r| r.band_ft[0]),
    );
    let _ = writeln!(
        out,
        "| parachute | model | runs coning | coning period (s) | range (s) | report (s) | difference (s) | half-angle (deg) | C_D,eff {:.0} ft | report | C_D,eff {:.0} ft | report |\n|---|---|---|---|---|---|---|---|---|---|---|---|",
        CD_EFF_ALTITUDES_FT[0], CD_EFF_ALTITUDES_FT[1]
    );
    for g in &c.groups {
        let p = g.published;
        let period = g.coning_period_s.map(|p| p[0]);
        let range = g
            .coning_period_s
            .map_or("-".into(), |p| format!("{:.2} to {:.2}", p[1], p[2]));
        let report_period = p.and_then(|p| p.coning_period_s);
        let report_cd = |k: usize| p.and_then(|p| p.cd_eff[k]);
        let _ = writeln!(
            out,
            "| {} | {} | {} of {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            g.parachute,
            g.model,
            g.coning_runs,
            g.runs.len(),
            opt(period, 2),
            range,
            opt(report_period, 1),
            difference(period, report_period, 2),
            opt(g.half_angle_deg, 1),
            opt(g.cd_eff[0], 3),
            opt(report_cd(0), 1),
            opt(g.cd_eff[1], 3),
            opt(report_cd(1), 1),
        );
    }
    out.push('\n');
    motion_table(&mut out, c);
    for g in &c.groups {
        if let Some(Err(e)) = &g.non_spinning {
            let _ = writeln!(
                out,
                "> The non-spinning twin of {} failed: {e}\n",
                group_label(g)
            );
        }
    }

    let _ = writeln!(out, "## Runs\n");
    let checked: Vec<_> = c
        .runs
        .iter()
        .filter_map(|r| Some((r.table_slope?, r.reduction.correlation?.slope)))
        .collect();
    if !checked.is_empty() {
        let agree = checked
            .iter()
            .filter(|(a, b)| (a - b).abs() <= 1e-9 * b.abs().max(1.0))
            .count();
        let _ = writeln!(
            out,
            "Check: the per-run slopes below equal `runs.parquet`'s `correlation_slope` in {agree} of {} runs.\n",
            checked.len()
        );
    }
    let _ = writeln!(
        out,
        "| parachute | model | run | Vw (ft/s) | 2dh (ft) | shear (1/s) | points | slope | S (ft) | coning period (s) | half-angle (deg) | C_D,eff {:.0} ft | C_D,eff {:.0} ft |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        CD_EFF_ALTITUDES_FT[0], CD_EFF_ALTITUDES_FT[1]
    );
    for g in &c.groups {
        for &i in &g.runs {
            let r = &c.runs[i];
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} |",
                r.parachute,
                r.model,
                r.run_id,
                r.wave.amplitude_fps,
                r.wave.period_ft,
                r.shear_per_s(),
                r.reduction.points.len(),
                opt(r.reduction.correlation.map(|c| c.slope), 4),
                opt(r.reduction.correlation.map(|c| c.standard_error_ft), 0),
                opt(r.reduction.coning.as_ref().map(|c| c.period_s), 2),
                opt(r.reduction.stats.mean_tilt_deg, 1),
                opt(r.cd_eff[0], 3),
                opt(r.cd_eff[1], 3),
            );
        }
    }
    out.push('\n');
    let _ = writeln!(out, "## Figures\n");
    figure_section(&mut out, entries);
    out
}

fn domain(p: &sweep::study::ParameterSpec) -> String {
    if let Some(v) = &p.values {
        let shown: Vec<String> = v
            .iter()
            .map(|x| match x {
                toml::Value::String(s) => format!("`{s}`"),
                other => other.to_string(),
            })
            .collect();
        return format!("values {}", shown.join(", "));
    }
    let mut parts = Vec::new();
    if let Some([lo, hi]) = p.range {
        parts.push(format!("range [{lo}, {hi}]"));
    }
    if let Some(n) = p.steps {
        parts.push(format!("{n} steps"));
    }
    if let Some(d) = p.distribution {
        parts.push(format!("{d:?}").to_lowercase());
    }
    if let (Some(m), Some(s)) = (p.mean, p.std) {
        parts.push(format!("mean {m}, std {s}"));
    }
    if parts.is_empty() {
        "from the rows".into()
    } else {
        parts.join(", ")
    }
}

/// report.md of any study.
pub fn metrics(
    f: &Finished,
    metric_names: &[String],
    failures: &[(u64, String)],
    entries: &[Entry],
) -> String {
    let m = &f.manifest;
    let mut out = String::new();
    let _ = writeln!(out, "# Study report: {}\n", m.study_name);
    if !f.file.study.description.is_empty() {
        let _ = writeln!(out, "{}\n", f.file.study.description);
    }
    let _ = writeln!(
        out,
        "| | |\n|---|---|\n| folder | `{}` |\n| study file | `{}` |\n| sampler | {} (seed {}{}) |\n| runs | {} planned in this folder, {} ok, {} failed |\n| ran | {} to {} ({:.1} s on {} threads) |\n| tool | chutesweep {} |\n",
        f.dir.display(),
        m.study_file,
        m.sampler,
        m.seed,
        m.samples.map_or(String::new(), |s| format!(", samples {s}")),
        m.planned_in_shard,
        m.ok,
        m.failed,
        m.start_time,
        m.end_time,
        m.wall_time_s,
        m.threads,
        m.version
    );
    if m.shard.count > 1 {
        let _ = writeln!(
            out,
            "> This folder holds shard {} of {} (runs {} to {}); merge the shards for the whole study.\n",
            m.shard.index,
            m.shard.count,
            m.shard.first_run_id,
            m.shard.end_run_id.saturating_sub(1)
        );
    }
    if !f.file.parameters.is_empty() {
        let _ = writeln!(out, "## Parameters\n\n| path | domain |\n|---|---|");
        for p in &f.file.parameters {
            let _ = writeln!(out, "| `{}` | {} |", p.path, domain(p));
        }
        out.push('\n');
    }
    let _ = writeln!(
        out,
        "## Metrics\n\n| metric | runs with a value | min | mean | max |\n|---|---|---|---|---|"
    );
    for name in metric_names {
        let values: Vec<f64> = f
            .number_column(name)
            .unwrap_or_default()
            .into_iter()
            .flatten()
            .filter(|v| v.is_finite())
            .collect();
        let n = values.len();
        let mean = (n > 0).then(|| values.iter().sum::<f64>() / n as f64);
        let min = values.iter().copied().reduce(f64::min);
        let max = values.iter().copied().reduce(f64::max);
        let _ = writeln!(
            out,
            "| `{name}` | {n} of {} | {} | {} | {} |",
            f.runs.height(),
            crate::plot::tick(min.unwrap_or(f64::NAN)),
            crate::plot::tick(mean.unwrap_or(f64::NAN)),
            crate::plot::tick(max.unwrap_or(f64::NAN)),
        );
    }
    out.push('\n');
    if let Some(df) = &f.sensitivity {
        let _ = writeln!(
            out,
            "## Sensitivity indices\n\nFrom `sensitivity.parquet` ({:.0} % intervals).\n",
            100.0 * f.file.study.conf_level
        );
        out.push_str(&frame_table(df));
        out.push('\n');
        for w in &f.sensitivity_warnings {
            let _ = writeln!(out, "- **Warning**: {w}");
        }
        if !f.sensitivity_warnings.is_empty() {
            out.push('\n');
        }
    }
    if !failures.is_empty() {
        let _ = writeln!(out, "## Failed runs\n");
        for (id, why) in failures.iter().take(20) {
            let _ = writeln!(out, "- run {id}: {why}");
        }
        if failures.len() > 20 {
            let _ = writeln!(
                out,
                "- ... and {} more (see `runs.parquet`)",
                failures.len() - 20
            );
        }
        out.push('\n');
    }
    let _ = writeln!(out, "## Figures\n");
    if entries.is_empty() {
        let _ = writeln!(out, "None: a single run, or no run with a value to draw.\n");
    }
    figure_section(&mut out, entries);
    out
}

/// A small table as Markdown (numbers with 4 significant decimals).
fn frame_table(df: &DataFrame) -> String {
    let mut out = String::new();
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect();
    let _ = writeln!(out, "| {} |", names.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(names.len()));
    for i in 0..df.height() {
        let cells: Vec<String> = df
            .columns()
            .iter()
            .map(|c| match c.get(i) {
                Ok(AnyValue::Float64(v)) => format!("{v:.4}"),
                Ok(AnyValue::Null) => "-".into(),
                Ok(AnyValue::String(s)) => s.to_string(),
                Ok(v) => v.to_string(),
                Err(_) => "-".into(),
            })
            .collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out
}

/// The kind of motion of each group's runs, and how regular their helix is: the numbers
/// that say whether a coning period is the report's "helix ... with the parachute
/// longitudinal axis maintaining a constant angle of attack" (Section II).
fn motion_table(out: &mut String, c: &Campaign) {
    let _ = writeln!(out, "### Motion\n");
    let _ = writeln!(
        out,
        "The kind of motion of each run (the `motion` column: steady, planar, coning, glide, \
         tumbling; docs/study-file.md gives the rules), the largest cycle-to-cycle spread of \
         the oscillation period (std / mean of E2's cycles), the largest spread of the angle of \
         attack about its running one-period mean (peak to peak), and the means of the helix \
         radius and of the glide ratio (horizontal air-relative speed over fall rate). The \
         report's helix is regular (spread at most 0.2 here) at a steady angle of attack (at \
         most 5 deg).\n"
    );
    let _ = writeln!(
        out,
        "| parachute | model | motion of the runs | largest period spread | largest alpha spread (deg) | helix radius (ft) | glide ratio |\n|---|---|---|---|---|---|---|"
    );
    for g in &c.groups {
        let runs: Vec<&crate::campaign::RunReduction> =
            g.runs.iter().map(|&i| &c.runs[i]).collect();
        let mut kinds: Vec<(String, usize)> = Vec::new();
        for r in &runs {
            let name = r.reduction.motion.name().to_string();
            match kinds.iter_mut().find(|(k, _)| *k == name) {
                Some((_, n)) => *n += 1,
                None => kinds.push((name, 1)),
            }
        }
        let kinds = kinds
            .iter()
            .map(|(k, n)| format!("{n} {k}"))
            .collect::<Vec<_>>()
            .join(", ");
        let values = |f: &dyn Fn(&crate::campaign::RunReduction) -> Option<f64>| -> Vec<f64> {
            runs.iter().filter_map(|r| f(r)).collect()
        };
        let spread = values(&|r| r.reduction.period_spread);
        let alpha = values(&|r| r.reduction.alpha_spread_deg);
        let radius = values(&|r| r.reduction.helix_radius_ft);
        let glide = values(&|r| r.reduction.glide_ratio);
        let _ = writeln!(
            out,
            "| {} | {} | {kinds} | {} | {} | {} | {} |",
            g.parachute,
            g.model,
            opt(sim_core::analysis::campaign::max(&spread), 3),
            opt(sim_core::analysis::campaign::max(&alpha), 2),
            opt(sim_core::analysis::campaign::mean(&radius), 1),
            opt(sim_core::analysis::campaign::mean(&glide), 3),
        );
    }
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_signed_with_their_relative_size() {
        assert_eq!(difference(Some(1.1), Some(1.0), 2), "+0.10 (+10.0 %)");
        assert_eq!(difference(Some(30.0), Some(47.0), 0), "-17 (-36.2 %)");
        assert_eq!(difference(None, Some(1.0), 2), "-");
        assert_eq!(opt(Some(f64::NAN), 2), "-");
    }
}
