//! The report's figures (Figs. 4 to 16) redrawn from a reduced campaign.
//!
//! The report's own plots are lost (only their captions survive), so each figure here is
//! drawn from its caption and the text that cites it. Altitude is in thousands of feet and
//! on the vertical axis wherever the report plots "vs. altitude" (except Fig. 13, whose
//! logarithmic error axis is vertical); single-run figures use the reference field
//! ([`REFERENCE_FIELD`]: 100 ft/s, 2 dh = 20,000 ft), and everything is restricted to the
//! reduction's altitude band (240,000 to 150,000 ft for the report's studies).

use crate::campaign::{time_window_mean, Campaign, Group, RunReduction, REFERENCE_FIELD};
use crate::plot::{color, Figure, Legend, Panel, Series};
use sim_core::analysis;
use sim_core::run::lag_distance_ft;
use sim_core::{Column, Trajectory};

/// A figure and what report.md says about it.
#[derive(Debug, Clone)]
pub struct Entry {
    /// The figure.
    pub figure: Figure,
    /// Which of the report's figures it stands for ("Fig. 4"; empty for our additions).
    pub report_figure: String,
    /// One or two sentences: what is drawn and how to read it.
    pub caption: String,
}

fn kft(h_ft: f64) -> f64 {
    h_ft / 1000.0
}

const ALTITUDE: &str = "Altitude (1,000 ft)";

/// "dgb (rigid-body)".
pub fn group_label(g: &Group) -> String {
    format!("{} ({})", g.parachute, g.model)
}

fn field_label(r: &RunReduction) -> String {
    format!(
        "Vw = {} ft/s, 2dh = {} ft",
        r.wave.amplitude_fps, r.wave.period_ft
    )
}

/// Rows of a trajectory inside the band, as (altitude in kft, value) pairs of `column`.
fn profile(
    traj: &Trajectory,
    band: [f64; 2],
    column: Column,
    f: impl Fn(f64) -> f64,
) -> Vec<(f64, f64)> {
    let h = traj.column(Column::HFt);
    let v = traj.column(column);
    h.iter()
        .zip(&v)
        .filter(|(h, _)| **h >= band[0] - 1e-6 && **h <= band[1] + 1e-6)
        .map(|(h, v)| (f(*v), kft(*h)))
        .collect()
}

/// The time the run enters the band from above (s): the report's listings count time from
/// 240,000 ft ("Time, sec. (Ref. 240,000 ft.)", Fig. 9c); the release when it starts inside.
fn band_entry_s(traj: &Trajectory, band: [f64; 2]) -> f64 {
    let h = traj.column(Column::HFt);
    let t = traj.column(Column::TS);
    analysis::interpolate_at_altitude(&h, &t, band[1])
        .or_else(|| t.first().copied())
        .unwrap_or(0.0)
}

/// (time from entering the band, value) pairs for rows inside the band.
fn series_in_time(traj: &Trajectory, band: [f64; 2], values: &[f64]) -> Vec<(f64, f64)> {
    let h = traj.column(Column::HFt);
    let t = traj.column(Column::TS);
    let t0 = band_entry_s(traj, band);
    t.iter()
        .zip(&h)
        .zip(values)
        .filter(|((_, h), _)| **h >= band[0] - 1e-6 && **h <= band[1] + 1e-6)
        .map(|((t, _), v)| (*t - t0, *v))
        .collect()
}

/// Constant dynamic pressure through the fall rate at the bottom of the band: Vz(h) =
/// Vz(bottom) sqrt(rho(bottom) / rho(h)) (Fig. 5: "a constant dynamic pressure curve
/// corresponding to the same fall rate at 150,000 feet"). The fall rate at the bottom is
/// averaged over the last `window_s` (one coning period) so the ripple does not set it.
fn constant_q_curve(
    run: &RunReduction,
    traj: &Trajectory,
    window_s: f64,
) -> Option<Vec<(f64, f64)>> {
    let t = traj.column(Column::TS);
    let vz = traj.column(Column::VelZFps);
    let t_end = *t.last()?;
    let v_bottom = time_window_mean(&t, &vz, t_end - 0.5 * window_s, window_s)?.abs();
    let bottom = run.band_ft[0];
    let rho = |h: f64| run.spec.atmosphere.properties(h).density_slug_ft3;
    let rho_bottom = rho(bottom);
    let steps = 90;
    Some(
        (0..=steps)
            .map(|k| {
                let h = bottom + (run.band_ft[1] - bottom) * k as f64 / steps as f64;
                (v_bottom * (rho_bottom / rho(h)).sqrt(), kft(h))
            })
            .collect(),
    )
}

fn coning_window_s(run: &RunReduction) -> f64 {
    run.reduction.coning.as_ref().map_or(0.0, |c| c.period_s)
}

fn fig04(c: &Campaign) -> Entry {
    let series = c
        .groups
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let r = &c.runs[g.reference];
            Series::line(
                group_label(g),
                color(k),
                profile(&r.traj, r.band_ft, Column::VelZFps, f64::abs),
            )
        })
        .collect();
    Entry {
        figure: Figure::single(
            "fig04-fall-rate",
            "Fall rate vs altitude",
            Panel {
                x_label: "Fall rate Vz (ft/s)".into(),
                y_label: ALTITUDE.into(),
                series,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 4".into(),
        caption: format!(
            "Descent rate of each parachute in the reference field ({} ft/s, 2dh = {} ft).",
            REFERENCE_FIELD.0, REFERENCE_FIELD.1
        ),
    }
}

fn fig05(c: &Campaign) -> Entry {
    let mut series = Vec::new();
    for (k, g) in c.groups.iter().enumerate() {
        let r = &c.runs[g.reference];
        series.push(Series::line(
            format!("{} fall rate", group_label(g)),
            color(k),
            profile(&r.traj, r.band_ft, Column::VelZFps, f64::abs),
        ));
        if let Some(curve) = constant_q_curve(r, &r.traj, coning_window_s(r)) {
            series.push(Series::dashed(
                format!("{} constant q", group_label(g)),
                color(k),
                curve,
            ));
        }
    }
    Entry {
        figure: Figure::single(
            "fig05-constant-q",
            "Fall rate against a constant-dynamic-pressure descent",
            Panel {
                x_label: "Fall rate Vz (ft/s)".into(),
                y_label: ALTITUDE.into(),
                series,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 5".into(),
        caption: "Solid: fall rate in the reference field; dashed: the constant-dynamic-pressure curve Vz(h) = Vz(150,000 ft) sqrt(rho(150,000 ft) / rho(h)) through the fall rate at the bottom of the band (averaged over one coning period for a coning canopy). A curve that leaves its dashed line has a changing C_D,eff.".into(),
    }
}

fn fig06(c: &Campaign) -> Option<Entry> {
    let mut series = Vec::new();
    let mut k = 0;
    for g in &c.groups {
        let Some(Ok(twin)) = &g.non_spinning else {
            continue;
        };
        let r = &c.runs[g.reference];
        series.push(Series::line(
            format!(
                "{} spinning ({:.3} rad/s)",
                group_label(g),
                r.spec.release.spin_rate_rad_s
            ),
            color(k),
            profile(&r.traj, r.band_ft, Column::VelZFps, f64::abs),
        ));
        series.push(Series::line(
            format!("{} not spinning", group_label(g)),
            color(k + 1),
            profile(twin, r.band_ft, Column::VelZFps, f64::abs),
        ));
        if let Some(curve) = constant_q_curve(r, twin, 0.0) {
            series.push(Series::dashed(
                "constant q through the non-spinning fall rate".to_string(),
                color(k + 1),
                curve,
            ));
        }
        k += 2;
    }
    (!series.is_empty()).then(|| Entry {
        figure: Figure::single(
            "fig06-spin",
            "Spinning vs non-spinning canopy",
            Panel {
                x_label: "Fall rate Vz (ft/s)".into(),
                y_label: ALTITUDE.into(),
                series,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 6".into(),
        caption: "The reference run again with no spin (simulated by `sweep report`, everything else equal). The report found the non-spinning hemisphere to fall at constant dynamic pressure (dashed).".into(),
    })
}

fn fig07(c: &Campaign) -> Entry {
    let mut series = Vec::new();
    for (k, g) in c.groups.iter().enumerate() {
        let r = &c.runs[g.reference];
        let steps = 90;
        let altitudes: Vec<f64> = (0..=steps)
            .map(|i| r.band_ft[0] + (r.band_ft[1] - r.band_ft[0]) * i as f64 / steps as f64)
            .collect();
        let ratio = analysis::drag_coefficient_ratio_at(
            &r.traj,
            &altitudes,
            analysis::CD_REFERENCE_ALTITUDE_FT,
            coning_window_s(r),
        );
        let points = altitudes
            .iter()
            .zip(ratio)
            .map(|(h, v)| (v.unwrap_or(f64::NAN), kft(*h)))
            .collect();
        series.push(Series::line(group_label(g), color(k), points));
    }
    Entry {
        figure: Figure::single(
            "fig07-cd-ratio",
            "Effective drag coefficient relative to 150,000 ft",
            Panel {
                x_label: "C_D,eff / C_D,eff(150,000 ft)".into(),
                y_label: ALTITUDE.into(),
                series,
                legend: Legend::UpperRight,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 7".into(),
        caption: "C_D,eff = W / (rho Vz^2 S / 2) in the reference field, averaged over one coning period (coning canopies), divided by its value at 150,000 ft. The report's coning hemisphere went from about 0.8 / 1.5 = 0.53 at 230,000 ft to 1; its analog-study curve (Murrow and Barker) is lost and not drawn.".into(),
    }
}

/// The helix of a rigid-body run: the CG's air-relative path (position minus the drift of the
/// wind) about its running one-period mean, seen from above and against time.
fn helix_panels(r: &RunReduction, in_time: &Placer) -> Vec<Panel> {
    let traj = &r.traj;
    let t = traj.column(Column::TS);
    let window = r.reduction.window_s;
    let detrended = |p: Column, w: Column| -> Vec<f64> {
        let air = analysis::motion::air_relative_position(&t, &traj.column(p), &traj.column(w));
        analysis::detrend_running_mean(&t, &air, window).unwrap_or_else(|_| vec![f64::NAN; t.len()])
    };
    let (x, y) = (
        detrended(Column::XFt, Column::WindXFps),
        detrended(Column::YFt, Column::WindYFps),
    );
    let h = traj.column(Column::HFt);
    let top: Vec<(f64, f64)> = (0..t.len())
        .filter(|&i| h[i] >= r.band_ft[0] && h[i] <= r.band_ft[1])
        .filter(|&i| x[i].is_finite() && y[i].is_finite())
        .map(|i| (x[i], y[i]))
        .collect();
    // Equal scales on both axes (a panel is about 1.5 times as wide as it is tall), so a
    // circle looks like one.
    let reach = top
        .iter()
        .map(|(a, b)| a.abs().max(b.abs()))
        .fold(1.0, f64::max)
        * 1.1;
    vec![
        Panel {
            title: format!(
                "(g) CG path relative to the air, from above (about its {window:.1} s running mean)"
            ),
            x_label: "East (ft)".into(),
            y_label: "North (ft)".into(),
            x_range: Some([-1.5 * reach, 1.5 * reach]),
            y_range: Some([-reach, reach]),
            series: vec![Series::line("", color(5), top)],
            ..Panel::default()
        },
        Panel {
            title: "(h) CG path relative to the air vs time".into(),
            x_label: "Time (s)".into(),
            y_label: "Offset (ft)".into(),
            series: vec![
                Series::line("east", color(0), in_time(&x)),
                Series::line("north", color(1), in_time(&y)),
            ],
            ..Panel::default()
        },
    ]
}

/// Places a column's values on a panel's axes (against altitude or time).
type Placer<'a> = dyn Fn(&[f64]) -> Vec<(f64, f64)> + 'a;

fn fig08_09(c: &Campaign, g: &Group) -> Entry {
    let r = &c.runs[g.reference];
    let band = r.band_ft;
    let traj = &r.traj;
    let h = traj.column(Column::HFt);
    let keep: Vec<bool> = h
        .iter()
        .map(|h| *h >= band[0] - 1e-6 && *h <= band[1] + 1e-6)
        .collect();
    let by_altitude = |values: &[f64]| -> Vec<(f64, f64)> {
        values
            .iter()
            .zip(&h)
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|((v, h), _)| (*v, kft(*h)))
            .collect()
    };
    let vx = traj.column(Column::VelXFps);
    let vy = traj.column(Column::VelYFps);
    let wx = traj.column(Column::WindXFps);
    let spin = traj.column(Column::SpinRateRadS);
    let alpha = traj.column(Column::AlphaDeg);
    let tilt = traj.column(Column::TiltDeg);
    let velocity_series = |f: &Placer| {
        vec![
            Series::line("V_p1 (east)", color(0), f(&vx)),
            Series::line("V_p2 (north)", color(1), f(&vy)),
            Series::dashed("V_w1 (wind)", color(6), f(&wx)),
        ]
    };
    let error_series = |f: &Placer| {
        vec![
            Series::line("E1 (along wind)", color(0), f(&r.reduction.e1_fps)),
            Series::line("E2 (across wind)", color(1), f(&r.reduction.e2_fps)),
        ]
    };
    let in_time = |values: &[f64]| series_in_time(traj, band, values);
    let time_label = format!("Time from {:.0} ft (s)", band[1]);
    let mut panels = vec![
        Panel {
            title: "(a) Horizontal velocity vs altitude".into(),
            x_label: "Velocity (ft/s)".into(),
            y_label: ALTITUDE.into(),
            series: velocity_series(&by_altitude),
            ..Panel::default()
        },
        Panel {
            title: "(b) Wind-sensing error vs altitude".into(),
            x_label: "Error E = V_p - V_w (ft/s)".into(),
            y_label: ALTITUDE.into(),
            series: error_series(&by_altitude),
            ..Panel::default()
        },
        Panel {
            title: "(c) Horizontal velocity vs time".into(),
            x_label: time_label.clone(),
            y_label: "Velocity (ft/s)".into(),
            series: velocity_series(&in_time),
            legend: Legend::UpperLeft,
            ..Panel::default()
        },
        Panel {
            title: "(d) Wind-sensing error vs time".into(),
            x_label: time_label.clone(),
            y_label: "Error (ft/s)".into(),
            series: error_series(&in_time),
            ..Panel::default()
        },
        Panel {
            title: "(e) Spin rate vs time".into(),
            x_label: time_label.clone(),
            y_label: "Spin rate about b3 (rad/s)".into(),
            series: vec![Series::line("", color(2), in_time(&spin))],
            ..Panel::default()
        },
        Panel {
            title: "(f) Attitude vs time".into(),
            x_label: time_label.clone(),
            y_label: "Angle (deg)".into(),
            series: vec![
                Series::line("angle of attack", color(3), in_time(&alpha)),
                Series::line("b3 from vertical", color(4), in_time(&tilt)),
            ],
            ..Panel::default()
        },
    ];
    let rigid = r.model == "rigid-body";
    if rigid {
        panels.extend(helix_panels(r, &in_time));
    } else {
        // A point mass has no attitude or spin.
        panels.truncate(4);
    }
    let number = if g.parachute.to_ascii_lowercase().contains("hemisphere") {
        "Fig. 8"
    } else {
        "Fig. 9"
    };
    Entry {
        figure: Figure {
            stem: format!("fig08-09-run-{}-{}", g.parachute, g.model),
            title: format!("{}: one run, {}", group_label(g), field_label(r)),
            panels,
            grid: if rigid { (4, 2) } else { (2, 2) },
            size_px: if rigid { (1500, 2000) } else { (1500, 1000) },
        },
        report_figure: number.into(),
        caption: format!(
            "A typical data run ({}): the listing's velocity and error columns against altitude and time (Figs. 8 and 9 show the hemisphere and the disc-gap-band this way); for a rigid body also the CG's path relative to the air about its running one-period mean, from above (g: a helix draws a ring) and against time (h: a helix draws a steady sinusoid).",
            group_label(g)
        ),
    }
}

fn fig10(c: &Campaign) -> Entry {
    let mut series = Vec::new();
    for (k, g) in c.groups.iter().enumerate() {
        let r = &c.runs[g.reference];
        let h = r.column(Column::HFt);
        let points = h
            .iter()
            .zip(&r.reduction.e1_fps)
            .filter(|(h, _)| **h >= r.band_ft[0] - 1e-6 && **h <= r.band_ft[1] + 1e-6)
            .map(|(h, e)| (*e, kft(*h)))
            .collect();
        series.push(Series::line(group_label(g), color(k), points));
    }
    Entry {
        figure: Figure::single(
            "fig10-error",
            format!(
                "Wind-sensing error E1 vs altitude, Vw = {} ft/s, 2dh = {} ft",
                REFERENCE_FIELD.0, REFERENCE_FIELD.1
            ),
            Panel {
                x_label: "Error along the wind E1 = V_p1 - V_w1 (ft/s)".into(),
                y_label: ALTITUDE.into(),
                series,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 10".into(),
        caption: "Error along the wind for every parachute in the reference field; a coning canopy adds the sinusoid K sin(wt + theta) of Section I, conclusion 4.".into(),
    }
}

fn fig11(c: &Campaign, g: &Group) -> Entry {
    let r = &c.runs[g.reference];
    Entry {
        figure: Figure::single(
            format!("fig11-wind-{}-{}", g.parachute, g.model),
            format!("Wind and parachute velocity vs altitude: {}", group_label(g)),
            Panel {
                title: field_label(r),
                x_label: "Horizontal velocity along the wind (ft/s)".into(),
                y_label: ALTITUDE.into(),
                series: vec![
                    Series::dashed("wind V_w1", color(6), profile(&r.traj, r.band_ft, Column::WindXFps, |v| v)),
                    Series::line("parachute V_p1", color(0), profile(&r.traj, r.band_ft, Column::VelXFps, |v| v)),
                ],
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 11".into(),
        caption: "The parachute lags the sawtooth: above the inflections it is slower than the wind, below them faster, and lower down (denser air) it follows more closely.".into(),
    }
}

/// The group's runs at the reference period, by amplitude.
fn same_period_runs<'a>(c: &'a Campaign, g: &Group) -> Vec<&'a RunReduction> {
    let period = c.runs[g.reference].wave.period_ft;
    let mut runs: Vec<&RunReduction> = g
        .runs
        .iter()
        .map(|&i| &c.runs[i])
        .filter(|r| r.wave.period_ft == period)
        .collect();
    runs.sort_by(|a, b| a.wave.amplitude_fps.total_cmp(&b.wave.amplitude_fps));
    runs
}

fn fig12(c: &Campaign, g: &Group) -> Entry {
    let runs = same_period_runs(c, g);
    let mut series = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        let h = r.column(Column::HFt);
        let vz = r.column(Column::VelZFps);
        let inside = |h: f64| h >= r.band_ft[0] - 1e-6 && h <= r.band_ft[1] + 1e-6;
        series.push(Series::line(
            format!("Vw = {} ft/s", r.wave.amplitude_fps),
            color(k),
            h.iter()
                .zip(&r.reduction.e1_fps)
                .filter(|(h, _)| inside(**h))
                .map(|(h, e)| (*e, kft(*h)))
                .collect(),
        ));
        // Appendix A's steady error (Vz^2/g)(dVw/dh): the envelope the error settles onto.
        let envelope: Vec<(f64, f64)> = h
            .iter()
            .zip(&vz)
            .filter(|(h, _)| inside(**h))
            .map(|(h, v)| (lag_distance_ft(*v) * r.shear_per_s(), kft(*h)))
            .collect();
        series.push(Series::dashed("", color(k), envelope.clone()));
        series.push(Series::dashed(
            "",
            color(k),
            envelope.into_iter().map(|(e, h)| (-e, h)).collect(),
        ));
    }
    // The envelope is huge where the error has not settled (high up); the axis follows the
    // error itself and the envelope is cut at its edge.
    let limit = 1.15
        * series
            .iter()
            .filter(|s| !s.label.is_empty())
            .flat_map(|s| s.points.iter().map(|p| p.0.abs()))
            .filter(|v| v.is_finite())
            .fold(1.0, f64::max);
    for s in series.iter_mut().filter(|s| s.label.is_empty()) {
        for p in &mut s.points {
            if p.0.abs() > limit {
                p.0 = f64::NAN;
            }
        }
    }
    let period = c.runs[g.reference].wave.period_ft;
    Entry {
        figure: Figure::single(
            format!("fig12-error-fields-{}-{}", g.parachute, g.model),
            format!("Error vs altitude in several wind fields: {}", group_label(g)),
            Panel {
                title: format!("2dh = {period} ft; dashed: +-(Vz^2/g)(Vw/dh)"),
                x_label: "Error along the wind E1 (ft/s)".into(),
                y_label: ALTITUDE.into(),
                x_range: Some([-limit, limit]),
                series,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 12".into(),
        caption: "The error stays inside the exponential envelope +-(Vz^2/g)(dVw/dh) of Appendix A (dashed, same colour) and, lower down, defines it.".into(),
    }
}

fn fig13(c: &Campaign, g: &Group) -> Entry {
    let runs = same_period_runs(c, g);
    let mut series = Vec::new();
    for (k, r) in runs.iter().enumerate() {
        series.push(Series::points(
            format!("Vw = {} ft/s", r.wave.amplitude_fps),
            color(k),
            r.reduction
                .points
                .iter()
                .map(|p| (kft(p.h_ft), p.error_fps.abs()))
                .collect(),
        ));
        let h = r.column(Column::HFt);
        let vz = r.column(Column::VelZFps);
        series.push(Series::dashed(
            "",
            color(k),
            h.iter()
                .zip(&vz)
                .filter(|(h, _)| **h >= r.band_ft[0] - 1e-6 && **h <= r.band_ft[1] + 1e-6)
                .map(|(h, v)| (kft(*h), lag_distance_ft(*v) * r.shear_per_s()))
                .collect(),
        ));
    }
    Entry {
        figure: Figure::single(
            format!("fig13-steady-error-{}-{}", g.parachute, g.model),
            format!("Steady-state error vs altitude: {}", group_label(g)),
            Panel {
                title: "points: steady-state points; dashed: (Vz^2/g)(Vw/dh)".into(),
                x_label: ALTITUDE.into(),
                y_label: "Steady-state error |E| (ft/s, log scale)".into(),
                log_y: true,
                series,
                legend: Legend::LowerRight,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 13".into(),
        caption: "The steady-state error at each inflection, on a logarithmic scale: nearly straight lines, the exponential character the report traced to the atmosphere (Appendix A).".into(),
    }
}

fn fig14_15(c: &Campaign, parachute: &str) -> Entry {
    let groups: Vec<&Group> = c
        .groups
        .iter()
        .filter(|g| g.parachute == parachute)
        .collect();
    let mut series = Vec::new();
    let mut largest: f64 = 0.0;
    let mut notes = Vec::new();
    for (k, g) in groups.iter().enumerate() {
        let points: Vec<(f64, f64)> = g
            .points
            .iter()
            .map(|p| (p.lag_distance_ft, p.ratio_ft))
            .collect();
        for (x, y) in &points {
            largest = largest.max(*x).max(*y);
        }
        let stats = g.correlation.map_or("too few points".to_string(), |c| {
            format!(
                "n = {}, slope {:.5}, S = {:.0} ft",
                c.n, c.slope, c.standard_error_ft
            )
        });
        notes.push(format!("{}: {stats}", g.model));
        series.push(Series::points(
            format!("{} ({stats})", g.model),
            color(k),
            points,
        ));
    }
    series.push(Series::dashed(
        "perfect correlation y = x",
        color(7),
        vec![(0.0, 0.0), (largest * 1.05, largest * 1.05)],
    ));
    let lower = parachute.to_ascii_lowercase();
    let (stem, number) = if lower.contains("hemisphere") {
        (format!("fig15-correlation-{parachute}"), "Fig. 15")
    } else if lower == "dgb" || lower.contains("disc-gap-band") {
        (format!("fig14-correlation-{parachute}"), "Fig. 14")
    } else {
        (format!("fig14-15-correlation-{parachute}"), "Figs. 14, 15")
    };
    let published = groups
        .first()
        .and_then(|g| g.published)
        .map_or(String::new(), |p| {
            format!(
                " The report found slope {} and S = {:.0} ft.",
                p.slope, p.standard_error_ft
            )
        });
    Entry {
        figure: Figure::single(
            stem,
            format!("Correlation plot: {parachute}"),
            Panel {
                x_label: "Lag distance Vz^2/g (ft)".into(),
                y_label: "|E| / |dVw/dh| (ft)".into(),
                x_range: Some([0.0, largest * 1.05]),
                y_range: Some([0.0, largest * 1.05]),
                series,
                legend: Legend::UpperLeft,
                ..Panel::default()
            },
        ),
        report_figure: number.into(),
        caption: format!(
            "Every steady-state point of the 25 wind fields ({}).{published}",
            notes.join("; ")
        ),
    }
}

fn fig16(c: &Campaign) -> Entry {
    let mut series = Vec::new();
    for (k, g) in c.groups.iter().enumerate() {
        let r = &c.runs[g.reference];
        series.push(Series::line(
            format!("{} Vz^2/g", group_label(g)),
            color(k),
            profile(&r.traj, r.band_ft, Column::VelZFps, lag_distance_ft),
        ));
        series.push(Series::dashed(
            format!("{} 3 Vz^2/g", group_label(g)),
            color(k),
            profile(&r.traj, r.band_ft, Column::VelZFps, |v| {
                3.0 * lag_distance_ft(v)
            }),
        ));
    }
    Entry {
        figure: Figure::single(
            "fig16-lag-distance",
            "Transient response altitude increment vs altitude",
            Panel {
                x_label: "Altitude increment (ft)".into(),
                y_label: ALTITUDE.into(),
                series,
                ..Panel::default()
            },
        ),
        report_figure: "Fig. 16".into(),
        caption: "The lag distance Vz^2/g (solid) and the altitude 3 Vz^2/g (dashed) a parachute falls after an inflection to reach 95 % of its steady error (Appendix A, Table A1).".into(),
    }
}

/// Coning period cycle by cycle against altitude, for the groups that cone (ours: the
/// calibration target of Section II is easier to judge from it).
fn coning_figure(c: &Campaign) -> Option<Entry> {
    let mut series = Vec::new();
    for (k, g) in c.groups.iter().enumerate() {
        let r = &c.runs[g.reference];
        let Some(coning) = &r.reduction.coning else {
            continue;
        };
        let t = r.column(Column::TS);
        let h = r.column(Column::HFt);
        let points = coning
            .local_periods()
            .iter()
            .map(|p| {
                // h at the cycle's middle time: the time series plays the "altitude" role.
                let altitude = analysis::interpolate_at_altitude(&t, &h, p.t_s).unwrap_or(f64::NAN);
                (p.period_s, kft(altitude))
            })
            .collect();
        series.push(Series::points(
            format!("{} (mean {:.2} s)", group_label(g), coning.period_s),
            color(k),
            points,
        ));
    }
    if series.is_empty() {
        return None;
    }
    let [lo, hi] = c.runs[c.groups[0].reference].band_ft;
    series.push(Series::dashed(
        "report: 7 s (Section II)",
        color(7),
        vec![(7.0, kft(lo)), (7.0, kft(hi))],
    ));
    Some(Entry {
        figure: Figure::single(
            "coning-period",
            "Coning period vs altitude (reference field)",
            Panel {
                x_label: "Coning period, cycle by cycle (s)".into(),
                y_label: ALTITUDE.into(),
                series,
                ..Panel::default()
            },
        ),
        report_figure: String::new(),
        caption: "Each full cycle of E2 (between crossings of the same direction), at the altitude of its middle; the report held the average at 7 s.".into(),
    })
}

/// Every figure of the campaign, in the report's order.
pub fn figures(c: &Campaign) -> Vec<Entry> {
    let mut out = vec![fig04(c), fig05(c)];
    out.extend(fig06(c));
    out.push(fig07(c));
    for g in &c.groups {
        out.push(fig08_09(c, g));
    }
    out.push(fig10(c));
    for g in &c.groups {
        out.push(fig11(c, g));
    }
    for g in &c.groups {
        out.push(fig12(c, g));
        out.push(fig13(c, g));
    }
    let mut parachutes: Vec<&str> = Vec::new();
    for g in &c.groups {
        if !parachutes.contains(&g.parachute.as_str()) {
            parachutes.push(&g.parachute);
        }
    }
    for p in parachutes {
        out.push(fig14_15(c, p));
    }
    out.push(fig16(c));
    out.extend(coning_figure(c));
    out
}
