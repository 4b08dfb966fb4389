//! `fit FILE --posterior` on twin experiments whose truth is known: the posterior's 90 %
//! intervals hold the truth; two coefficients that enter the model only as a ratio give a
//! ridge (a strong correlation and wide marginals), not a false point; the draws are the same
//! to the byte on one or two threads and after a kill; and the top-ranked candidate
//! observation, added as a target, shrinks the posterior about as predicted.

mod common;
use common::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap()
}

fn posterior_of<'a>(r: &'a serde_json::Value, path: &str) -> &'a serde_json::Value {
    r["posterior"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["path"] == path)
        .unwrap_or_else(|| panic!("no posterior for {path}"))
}

/// Point mass (Appendix A): m dV/dt = q C_D S (...) - m g with m = W / g, so the motion
/// depends on C_D S / W alone, and C_D and the weight enter only as their ratio.
const RATIO_TWIN: &str = concat!(
    r#"
[fit]
name = "ratio"
solver = "surrogate"
max_evaluations = 24
seed = 3
twin = { "parachute.nominal_drag_coefficient" = 1.34, "parachute.total_weight_lbf" = 8.0 }

[posterior]
draws = 2000
burn_in = 400
refine_rounds = 2
refine_points = 4
"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "parachute.nominal_drag_coefficient"
initial = 1.1
bounds = [0.9, 1.8]
[[parameter]]
path = "parachute.total_weight_lbf"
initial = 7.0
bounds = [6.0, 10.5]

[[target]]
metric = "mean_fall_rate_fps"
tolerance = 1.0
[[target]]
metric = "t_end_s"
tolerance = 1.0
"#
);

fn run_posterior(dir: &Path, file: &str, out: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![file, "--posterior", "--out", out, "--quiet"];
    args.extend_from_slice(extra);
    let o = fit_tool(dir, &args);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", describe(&o));
    report(&dir.join(out))
}

#[test]
fn a_pair_that_enters_only_as_a_ratio_is_a_ridge_not_a_point() {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    write(&tmp.path().join("ratio.toml"), RATIO_TWIN);
    let r = run_posterior(tmp.path(), "ratio.toml", "o", &[]);
    let p = &r["posterior"];
    assert!(p["draws"].as_u64().unwrap() >= 1000, "{p}");
    let cd = posterior_of(&r, "parachute.nominal_drag_coefficient");
    let w = posterior_of(&r, "parachute.total_weight_lbf");
    // Wide marginals: the targets leave each loose.
    for q in [cd, w] {
        assert_eq!(q["identified"], "loose", "{q}");
        assert!(q["sd_ratio"].as_f64().unwrap() > 1.0 / 3.0, "{q}");
    }
    // A strong positive correlation: more drag needs more weight for the same fall.
    let rho = p["correlation"]["matrix"][0][1].as_f64().unwrap();
    assert!(rho > 0.9, "correlation {rho}");
    assert_eq!(
        p["trade_offs"].as_array().unwrap().len(),
        1,
        "{}",
        p["trade_offs"]
    );
    // A ridge, not a cloud: the ratio the model sees is fixed far more tightly than either.
    let draws = read(&tmp.path().join("o/posterior.parquet"));
    let c = column_f64(&draws, "parachute.nominal_drag_coefficient");
    let wt = column_f64(&draws, "parachute.total_weight_lbf");
    let ratio: Vec<f64> = c.iter().zip(&wt).map(|(a, b)| a / b).collect();
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let spread = sd(&ratio) / (ratio.iter().sum::<f64>() / ratio.len() as f64);
    let cd_spread = sd(&c) / (c.iter().sum::<f64>() / c.len() as f64);
    assert!(
        spread < cd_spread / 4.0,
        "ratio spread {spread}, C_D spread {cd_spread}"
    );
    // The truth's ratio lies within the posterior's.
    let truth = 1.34 / 8.0;
    let mut sorted = ratio.clone();
    sorted.sort_by(f64::total_cmp);
    let (q05, q95) = (sorted[sorted.len() / 20], sorted[sorted.len() * 19 / 20]);
    assert!(
        q05 <= truth && truth <= q95,
        "ratio 90 % [{q05}, {q95}], truth {truth}"
    );
    // The draws were checked on the real model; point-mass surrogates of two smooth metrics
    // are accurate there.
    let check = &p["real_check"];
    assert!(check["draws"].as_u64().unwrap() >= 20, "{check}");
    for col in check["columns"].as_array().unwrap() {
        assert!(col["rmse_over_tolerance"].as_f64().unwrap() < 0.5, "{col}");
    }
    for f in ["posterior-corner.png", "posterior-corner.svg"] {
        assert!(tmp.path().join("o").join(f).is_file(), "{f}");
    }
    let evals = read(&tmp.path().join("o/evaluations.parquet"));
    assert!(
        evals.column("phase").is_ok(),
        "the posterior's runs are marked"
    );
}

/// The hemisphere's coning period, half-angle and C_D,eff fix its moment scale and Magnus
/// coefficient (the fit-twin calibration of docs/calibration.md, with tolerances a flight
/// test could give).
const IDENTIFIED_TWIN: &str = concat!(
    r#"
[fit]
name = "twin"
solver = "surrogate"
max_evaluations = 28
seed = 5
window_ft = [150000.0, 240000.0]
twin = { "parachute.aero.cm_scale" = 0.3, "parachute.magnus_coefficient" = 0.003 }

[posterior]
draws = 2000
burn_in = 400
refine_rounds = 2
refine_points = 5
"#,
    rigid_body_case!(),
    r#"
[[parameter]]
path = "parachute.aero.cm_scale"
initial = 0.5
bounds = [0.1, 0.8]
[[parameter]]
path = "parachute.magnus_coefficient"
initial = 0.0015
bounds = [0.0005, 0.008]

[[target]]
metric = "coning_period_s"
tolerance = 0.1
[[target]]
metric = "coning_half_angle_deg"
tolerance = 1.0
[[target]]
metric = "cd_eff_mean"
tolerance = 0.01
"#
);

#[test]
fn a_twin_posterior_holds_the_truth_in_its_ninety_percent_intervals() {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    write(&tmp.path().join("twin.toml"), IDENTIFIED_TWIN);
    let r = run_posterior(tmp.path(), "twin.toml", "o", &[]);
    for (path, truth) in [
        ("parachute.aero.cm_scale", 0.3),
        ("parachute.magnus_coefficient", 0.003),
    ] {
        let q = posterior_of(&r, path);
        let (lo, hi) = (q["q05"].as_f64().unwrap(), q["q95"].as_f64().unwrap());
        assert!(
            lo <= truth && truth <= hi,
            "{path}: 90 % [{lo}, {hi}], truth {truth}"
        );
        // Not the prior: the targets narrowed it.
        assert!(q["sd_ratio"].as_f64().unwrap() < 0.9, "{q}");
    }
    let check = &r["posterior"]["real_check"];
    assert!(check["draws"].as_u64().unwrap() >= 20, "{check}");
    assert!(check["meet_targets"].as_u64().unwrap() > 0, "{check}");
}

#[test]
fn the_draws_are_the_same_on_one_or_two_threads_and_after_a_kill() {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    write(&tmp.path().join("ratio.toml"), RATIO_TWIN);
    run_posterior(tmp.path(), "ratio.toml", "one", &["--threads", "1"]);
    run_posterior(tmp.path(), "ratio.toml", "two", &["--threads", "2"]);
    let bytes = |d: &str, f: &str| std::fs::read(tmp.path().join(d).join(f)).unwrap();
    for f in ["posterior.parquet", "evaluations.parquet"] {
        assert!(
            bytes("one", f) == bytes("two", f),
            "{f} differs between 1 and 2 threads"
        );
    }
    // Killed once the posterior's own evaluations began (the journal holds more than the
    // search's 24), then resumed: the same draws.
    let mut child = Command::new(env!("CARGO_BIN_EXE_fit"))
        .args(["ratio.toml", "--posterior", "--out", "killed", "--quiet"])
        .current_dir(tmp.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let journal = tmp.path().join("killed/.fit/evaluations.jsonl");
    let start = Instant::now();
    let mut killed = false;
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        let lines = std::fs::read_to_string(&journal)
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if lines > 26 || start.elapsed() > Duration::from_secs(120) {
            child.kill().unwrap();
            child.wait().unwrap();
            killed = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    if killed {
        assert!(!tmp.path().join("killed/posterior.parquet").exists());
        let o = fit_tool(
            tmp.path(),
            &[
                "ratio.toml",
                "--posterior",
                "--out",
                "killed",
                "--resume",
                "--quiet",
            ],
        );
        assert!(matches!(o.status.code(), Some(0 | 1)), "{}", describe(&o));
    } else {
        eprintln!("note: the calibration finished before it could be killed; resume not exercised");
    }
    assert!(
        bytes("one", "posterior.parquet") == bytes("killed", "posterior.parquet"),
        "posterior.parquet differs after a kill and resume"
    );
}

/// The hemisphere's spin and Magnus coefficient, given its coning period alone: a slow spin
/// with a strong Magnus coefficient and a fast one with a weak coefficient cone alike
/// (docs/calibration.md). Candidates: what else an observer could measure of the same
/// descent.
const SPIN_TWIN: &str = concat!(
    r#"
[fit]
name = "spin"
solver = "surrogate"
max_evaluations = 30
seed = 11
window_ft = [150000.0, 240000.0]
twin = { "parachute.magnus_coefficient" = 0.004, "release.spin_rate_rad_s" = 1.0 }

[posterior]
draws = 4000
burn_in = 500
refine_rounds = 2
refine_points = 6
"#,
    rigid_body_case!(),
    r#"
[[parameter]]
path = "parachute.magnus_coefficient"
initial = 0.002
bounds = [0.001, 0.008]
[[parameter]]
path = "release.spin_rate_rad_s"
initial = 2.0
bounds = [0.3, 3.0]

[[target]]
metric = "coning_period_s"
tolerance = 0.1

[[candidate]]
metric = "helix_radius_ft"
tolerance = 1.0
[[candidate]]
metric = "cd_eff_mean"
tolerance = 0.01
[[candidate]]
metric = "coning_half_angle_deg"
tolerance = 0.5
"#
);

#[test]
fn the_top_candidate_added_as_a_target_shrinks_the_posterior_as_predicted() {
    let tmp = tempfile::tempdir().unwrap();
    copy_parachutes(tmp.path());
    write(&tmp.path().join("spin.toml"), SPIN_TWIN);
    let before = run_posterior(tmp.path(), "spin.toml", "before", &[]);
    let candidates = before["posterior"]["candidates"].as_array().unwrap();
    assert_eq!(candidates.len(), 3, "{candidates:?}");
    let top = &candidates[0];
    let name = top["name"].as_str().unwrap();
    let tolerance = top["tolerance"].as_f64().unwrap();
    // The same twin with the top candidate as a target of its own (its value made by the
    // twin, to the candidate's tolerance).
    let with = SPIN_TWIN.replacen(
        "[[candidate]]",
        &format!("[[target]]\nmetric = \"{name}\"\ntolerance = {tolerance}\n\n[[candidate]]"),
        1,
    );
    let pos = with
        .find(&format!("[[candidate]]\nmetric = \"{name}\""))
        .unwrap();
    let end = with[pos + 1..]
        .find("[[candidate]]")
        .map_or(with.len(), |e| pos + 1 + e);
    let with = format!("{}{}", &with[..pos], &with[end..]);
    write(
        &tmp.path().join("with.toml"),
        &with.replace("name = \"spin\"", "name = \"with\""),
    );
    let after = run_posterior(tmp.path(), "with.toml", "after", &[]);
    let loose: Vec<&str> = before["posterior"]["loose"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(!loose.is_empty(), "the period alone leaves something loose");
    let mut shrank = 0;
    for path in loose {
        let predicted = top["predicted_sd_ratio"][path].as_f64().unwrap();
        let sd_before = posterior_of(&before, path)["sd"].as_f64().unwrap();
        let sd_after = posterior_of(&after, path)["sd"].as_f64().unwrap();
        let actual = sd_after / sd_before;
        // As predicted, within a factor of 1.5 (the prediction reweights today's draws;
        // the real posterior is sampled anew on refitted surrogates).
        assert!(
            (actual / predicted).ln().abs() < 1.5f64.ln(),
            "{path}: sd shrank by {actual}, predicted {predicted}"
        );
        if predicted < 0.8 {
            assert!(
                actual < 0.8,
                "{path}: predicted to shrink ({predicted}), did not ({actual})"
            );
            shrank += 1;
        }
    }
    assert!(
        shrank > 0,
        "the top candidate was predicted to narrow some loose parameter"
    );
}
