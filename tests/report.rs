//! `sweep report`: the campaign reduction on the Appendix A point mass (whose theory says
//! the correlation slope is 1), a generic study's report, and folders that hold no finished
//! study (exit code 2).

mod common;

use common::{describe, read, study, sweep, write};
use std::path::Path;

/// The columns of `report/correlation.parquet`, in order (docs/reproduction.md).
const CORRELATION_COLUMNS: [&str; 9] = [
    "parachute",
    "model",
    "n_points",
    "slope",
    "slope_with_intercept",
    "intercept_ft",
    "standard_error_ft",
    "report_slope",
    "report_standard_error_ft",
];

/// How far the point mass's pooled slope may sit from Appendix A's 1. The theory assumes a
/// constant fall rate and a fully settled transient; at a steady-state point (3 or more local
/// time constants after an inflection) the transient left from a shear reversal is at most
/// 2 e^-3 = 10 % of the steady error, and the fall rate still decreasing through the denser
/// air biases k = g/Vz by a few percent either way. Per run the slope spans 0.94 to 1.04
/// (measured); pooled over the 25 fields these average out to within ~2 % (measured 1.020
/// for the DGB, 0.997 for the hemisphere), so 0.05 leaves a margin of more than 2 and still
/// fails a reduction that is off by one sample, a lag distance or the Appendix-B filter.
const POINT_MASS_SLOPE_TOLERANCE: f64 = 0.05;

/// A PNG file: its signature and IHDR size (width, height).
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is not a PNG",
        path.display()
    );
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    assert_eq!(&bytes[12..16], b"IHDR");
    (be(16), be(20))
}

/// Checks every figure: a real PNG of a readable size with drawn content (a blank page
/// compresses to a few kB; ours are 60 kB and up), and an SVG with text in it.
fn check_figures(report_dir: &Path, stems: &[&str]) {
    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    for stem in stems {
        let png = report_dir.join("figures").join(format!("{stem}.png"));
        let svg = report_dir.join("figures").join(format!("{stem}.svg"));
        assert!(png.is_file(), "missing {}", png.display());
        let (w, h) = png_size(&png);
        assert!(w >= 800 && h >= 600, "{stem}: {w} x {h}");
        let size = std::fs::metadata(&png).unwrap().len();
        assert!(size > 20_000, "{stem}.png is only {size} bytes");
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(
            text.contains("<svg") && text.contains("<text"),
            "{stem}.svg"
        );
        assert!(
            md.contains(&format!("](figures/{stem}.png)")),
            "report.md does not show {stem}.png"
        );
        assert!(
            md.contains(&format!("](figures/{stem}.svg)")),
            "report.md does not link {stem}.svg"
        );
    }
    // Every link of report.md resolves, and no temporary file is left behind.
    for link in md.split("](").skip(1) {
        let target = link.split(')').next().unwrap();
        assert!(
            report_dir.join(target).is_file(),
            "report.md links a missing {target}"
        );
    }
    for entry in std::fs::read_dir(report_dir.join("figures")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        // The folder's lock file stays for good (docs/reliability.md); nothing else hidden.
        assert!(
            !name.starts_with('.')
                || name == sweep::folder::LOCK_FILE
                || name == sweep::owned::MARKER,
            "left over: {name}"
        );
    }
}

fn strings(df: &polars::prelude::DataFrame, name: &str) -> Vec<String> {
    df.column(name)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap().to_string())
        .collect()
}

fn numbers(df: &polars::prelude::DataFrame, name: &str) -> Vec<f64> {
    use polars::prelude::*;
    df.column(name)
        .unwrap()
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

#[test]
fn report_point_mass_campaign_slopes_near_one() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("pm");
    let out_s = out.to_str().unwrap();
    let study_file = study("report-point-mass.toml");
    let run = sweep(
        tmp.path(),
        &[study_file.to_str().unwrap(), "--out", out_s, "-q"],
    );
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    let rep = sweep(tmp.path(), &["report", out_s]);
    assert_eq!(rep.status.code(), Some(0), "{}", describe(&rep));
    let report_dir = out.join("report");

    let df = read(&report_dir.join("correlation.parquet"));
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect();
    assert_eq!(names, CORRELATION_COLUMNS);
    assert_eq!(strings(&df, "parachute"), ["dgb", "hemisphere"]);
    assert_eq!(strings(&df, "model"), ["point-mass", "point-mass"]);
    let slopes = numbers(&df, "slope");
    let points = numbers(&df, "n_points");
    for (i, parachute) in ["dgb", "hemisphere"].iter().enumerate() {
        assert!(points[i] >= 40.0, "{parachute}: only {} points", points[i]);
        assert!(
            (slopes[i] - 1.0).abs() < POINT_MASS_SLOPE_TOLERANCE,
            "{parachute}: point-mass slope {} is not near 1 (Appendix A)",
            slopes[i]
        );
    }
    // The ordinary least-squares line agrees, and S is small against lag distances of
    // 500 to 4,000 ft (the scatter of the theory's own approximations).
    for s in numbers(&df, "slope_with_intercept") {
        assert!((s - 1.0).abs() < 0.1, "{s}");
    }
    for s in numbers(&df, "standard_error_ft") {
        assert!(s > 0.0 && s < 100.0, "{s}");
    }
    // The report's own numbers (Section III table) beside ours.
    assert_eq!(numbers(&df, "report_slope"), [1.00777, 0.94938]);
    assert_eq!(numbers(&df, "report_standard_error_ft"), [47.0, 161.0]);

    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    for needle in [
        "1.00777",
        "0.94938",
        "| dgb | point-mass | 60 |",
        "Fig. 14",
        "Fig. 16",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}");
    }
    check_figures(
        &report_dir,
        &[
            "fig04-fall-rate",
            "fig05-constant-q",
            "fig07-cd-ratio",
            "fig08-09-run-dgb-point-mass",
            "fig08-09-run-hemisphere-point-mass",
            "fig10-error",
            "fig11-wind-dgb-point-mass",
            "fig12-error-fields-hemisphere-point-mass",
            "fig13-steady-error-dgb-point-mass",
            "fig14-correlation-dgb",
            "fig15-correlation-hemisphere",
            "fig16-lag-distance",
        ],
    );

    // A second report replaces the first whole; nothing temporary is left in the folder.
    let again = sweep(tmp.path(), &["report", out_s, "-q"]);
    assert_eq!(again.status.code(), Some(0), "{}", describe(&again));
    assert!(again.stderr.is_empty());
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        // The folder's lock file stays for good (docs/reliability.md); nothing else hidden.
        assert!(
            !name.starts_with('.')
                || name == sweep::folder::LOCK_FILE
                || name == sweep::owned::MARKER,
            "left over: {name}"
        );
    }

    // A campaign report needs the trajectories.
    std::fs::remove_file(out.join("trajectories.parquet")).unwrap();
    let missing = sweep(tmp.path(), &["report", out_s]);
    assert_eq!(missing.status.code(), Some(2), "{}", describe(&missing));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("trajectories"));
    assert!(
        report_dir.join("report.md").is_file(),
        "the old report must survive"
    );
}

#[test]
fn report_of_generic_studies() {
    let tmp = tempfile::tempdir().unwrap();
    // Sobol indices: scatter of y against each input and a bar chart with intervals.
    write(
        &tmp.path().join("sobol.toml"),
        concat!(
            r#"
[study]
name = "ishigami-small"
sampler = "sobol"
samples = 64
seed = 3
num_resamples = 20

"#,
            ishigami_case!()
        ),
    );
    let run = sweep(tmp.path(), &["sobol.toml", "--out", "sobol", "-q"]);
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    let rep = sweep(tmp.path(), &["report", "sobol"]);
    assert_eq!(rep.status.code(), Some(0), "{}", describe(&rep));
    let dir = tmp.path().join("sobol/report");
    check_figures(
        &dir,
        &[
            "metric-y-vs-x1",
            "metric-y-vs-x2",
            "metric-y-vs-x3",
            "sensitivity-y",
        ],
    );
    assert!(!dir.join("correlation.parquet").exists());
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("## Sensitivity indices") && md.contains("| y | x1 |"),
        "{md}"
    );
    // The interactive page is written beside the report and linked from it.
    assert!(md.contains("](../view.html)"), "{md}");
    let page = std::fs::read_to_string(tmp.path().join("sobol/view.html")).unwrap();
    assert!(page.contains("id=\"chutesweep-data\"") && page.contains("\"S1_conf\""));

    // A grid: lines through the levels, one per level of the other factor.
    write(
        &tmp.path().join("grid.toml"),
        r#"
[study]
name = "ishigami-grid"
sampler = "grid"

[case]
model = "ishigami"

[[parameter]]
path = "x1"
range = [-3.0, 3.0]
steps = 7
[[parameter]]
path = "x2"
values = [0.0, 1.0, 2.0]
"#,
    );
    let run = sweep(tmp.path(), &["grid.toml", "--out", "grid", "-q"]);
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    let rep = sweep(tmp.path(), &["report", "grid", "-q"]);
    assert_eq!(rep.status.code(), Some(0), "{}", describe(&rep));
    let dir = tmp.path().join("grid/report");
    check_figures(&dir, &["metric-y-vs-x1", "metric-y-vs-x2"]);
    let svg = std::fs::read_to_string(dir.join("figures/metric-y-vs-x1.svg")).unwrap();
    assert!(svg.contains("x2 = 1"), "one line per level of x2, labelled");
}

#[test]
fn report_refuses_folders_without_a_finished_study() {
    let tmp = tempfile::tempdir().unwrap();
    let stderr = |out: &std::process::Output| String::from_utf8_lossy(&out.stderr).into_owned();
    // An empty folder, a folder that does not exist, an interrupted run.
    std::fs::create_dir_all(tmp.path().join("empty")).unwrap();
    let out = sweep(tmp.path(), &["report", "empty"]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    assert!(
        stderr(&out).contains("no manifest.json"),
        "{}",
        describe(&out)
    );
    assert!(!tmp.path().join("empty/report").exists());
    let out = sweep(tmp.path(), &["report", "nowhere"]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    std::fs::create_dir_all(tmp.path().join("running/.parts/runs")).unwrap();
    let out = sweep(tmp.path(), &["report", "running"]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    assert!(
        stderr(&out).contains("has not finished"),
        "{}",
        describe(&out)
    );
    // A manifest that is not one.
    write(&tmp.path().join("broken/manifest.json"), "{\"tool\": 1}");
    let out = sweep(tmp.path(), &["report", "broken"]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    // --with joins campaign folders only.
    write(
        &tmp.path().join("one.toml"),
        "[study]\nname = \"one\"\n[case]\nmodel = \"ishigami\"\n",
    );
    let run = sweep(tmp.path(), &["one.toml", "--out", "one", "-q"]);
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    let out = sweep(tmp.path(), &["report", "one", "--with", "one"]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    assert!(stderr(&out).contains("--with"), "{}", describe(&out));
    // A single run still reports (no figures to draw).
    let out = sweep(tmp.path(), &["report", "one", "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    // A campaign study must keep its trajectories and blow a sawtooth: checked at load.
    let text = std::fs::read_to_string(study("report-dgb.toml"))
        .unwrap()
        .replace("trajectories = true", "trajectories = false");
    let copy = tmp.path().join("campaign.toml");
    write(&copy, &text);
    common::copy_parachutes(tmp.path());
    let out = sweep(tmp.path(), &["validate", copy.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    assert!(stderr(&out).contains("study.report"), "{}", describe(&out));
}
