//! `sweep view DIR`, the page to review a study in a browser.
//!
//! Without a browser: the page is the same bytes for the same folder, its run values are the
//! table's doubles exactly, the trajectories it runs again (when the study kept none) are the
//! ones the study stored, a study whose files changed is not run again, a bigger study shows
//! a seeded sample, and a folder without a finished study is refused.
//!
//! In a real browser: Debian's headless Chromium without a GPU opens the page from disk,
//! offline, and a user's actions are played on it through the DevTools protocol
//! (`common/browser.rs`): a mouse drag along an axis of the parallel coordinates, then one
//! across another axis's missing band, a click on a run. What it must show is computed
//! independently from `runs.parquet` with polars, and the polars filter the page prints is
//! parsed and applied to the same table (the predicate semantics of polars: null is never
//! inside a range, `is_null()` selects it, the clauses are ANDed). These tests skip, saying
//! why, where no Chromium is installed (`.ci/run` installs it when it can).

#[path = "common/browser.rs"]
mod browser;
mod common;

use base64::Engine;
use browser::{Browser, Page};
use common::{describe, read, study, sweep, workspace_with};
use polars::prelude::*;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;

/// Four rigid-body hemisphere descents (two spin rates, two drag tables), trajectories kept.
const STUDY: &str = r#"
[study]
name = "view-small"
sampler = "grid"
trajectories = true
metrics = ["coning_period_s", "max_err_fps", "t_end_s"]
window_ft = [150000.0, 240000.0]

[case]
model = "rigid-body"
parachute = "parachutes/hemisphere.toml"
atmosphere = { model = "us1962", constant_density_above_ft = 240000.0 }
wind = { profile = "triangle", amplitude_fps = 100.0, period_ft = 20000.0, top_ft = 240000.0, bottom_ft = 150000.0 }
release = { altitude_ft = 300000.0, velocity = "terminal", tilt_deg = 10.0, spin_rate_rad_s = 1.0 }
stop = { altitude_ft = 150000.0 }

[[parameter]]
path = "release.spin_rate_rad_s"
values = [0.5, 1.0]

[[parameter]]
path = "parachute.aero.table"
values = ["parachutes/tables/hemisphere-aero.csv", "parachutes/tables/hemisphere-aero-shallow-lobe.csv"]
"#;

/// The JSON document the page embeds.
fn page_data(html: &Path) -> Value {
    let text = std::fs::read_to_string(html).unwrap();
    let start = "<script type=\"application/json\" id=\"chutesweep-data\">";
    let from = text.find(start).unwrap() + start.len();
    let to = from + text[from..].find("</script>").unwrap();
    serde_json::from_str(&text[from..to]).unwrap()
}

fn view(cwd: &Path, dir: &str) -> Vec<u8> {
    let out = sweep(cwd, &["view", dir]);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&out));
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(said.contains("view.html"), "{said}");
    std::fs::read(cwd.join(dir).join("view.html")).unwrap()
}

#[test]
fn the_page_holds_the_tables_values_and_the_same_descents_run_again() {
    let tmp = workspace_with(&[("small.toml", STUDY)]);
    let run = sweep(tmp.path(), &["small.toml", "--out", "small", "-q"]);
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    let first = view(tmp.path(), "small");
    assert_eq!(first, view(tmp.path(), "small"), "same folder, same bytes");
    let html = tmp.path().join("small/view.html");
    let leftovers: Vec<String> = std::fs::read_dir(tmp.path().join("small"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let data = page_data(&html);

    // Every shown value is the table's double, bit for bit (null travels as NaN).
    let runs = read(&tmp.path().join("small/runs.parquet"));
    for name in [
        "release.spin_rate_rad_s",
        "coning_period_s",
        "max_err_fps",
        "t_end_s",
    ] {
        let column = data["columns"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(column["values"].as_str().unwrap())
            .unwrap();
        let page: Vec<f64> = bytes
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let table = runs.column(name).unwrap().f64().unwrap();
        assert_eq!(page.len(), table.len());
        for (p, t) in page.iter().zip(table.iter()) {
            match t {
                Some(t) => assert_eq!(p.to_bits(), t.to_bits(), "{name}"),
                None => assert!(p.is_nan(), "{name}"),
            }
        }
    }
    let stored = &data["trajectories"];
    assert_eq!(stored["source"], "table");
    assert_eq!(stored["runs"].as_array().unwrap().len(), 4, "all four held");

    // Without the trajectories table the runs are run again: the same descents.
    std::fs::remove_file(tmp.path().join("small/trajectories.parquet")).unwrap();
    view(tmp.path(), "small");
    let again = page_data(&html);
    assert_eq!(again["trajectories"]["source"], "simulated");
    assert_eq!(
        again["trajectories"]["runs"], stored["runs"],
        "the runs again are the runs the study stored"
    );

    // A parachute file changed since the run: the page says so and runs nothing again.
    let parachute = tmp.path().join("parachutes/hemisphere.toml");
    let text = std::fs::read_to_string(&parachute).unwrap();
    std::fs::write(
        &parachute,
        text.replace("magnus_coefficient = 0.005", "magnus_coefficient = 0.006"),
    )
    .unwrap();
    view(tmp.path(), "small");
    let changed = page_data(&html);
    assert_eq!(changed["trajectories"]["source"], "none");
    assert!(changed["trajectories"]["runs"]
        .as_array()
        .unwrap()
        .is_empty());
    let note = changed["trajectories"]["note"].as_str().unwrap();
    assert!(note.contains("changed since it ran"), "{note}");
}

#[test]
fn a_study_of_more_runs_than_a_page_shows_gets_a_seeded_sample() {
    let study = concat!(
        "[study]\nname = \"view-big\"\nsampler = \"lhs\"\nsamples = 12000\nseed = 5\n\n",
        ishigami_case!()
    );
    let tmp = workspace_with(&[("big.toml", study)]);
    let run = sweep(tmp.path(), &["big.toml", "--out", "big", "-q"]);
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    let page = view(tmp.path(), "big");
    assert_eq!(page, view(tmp.path(), "big"), "the same sample every time");
    let data = page_data(&tmp.path().join("big/view.html"));
    assert_eq!(data["counts"]["runs"], 12_000);
    assert_eq!(data["counts"]["shown"], 10_000);
    let shown: Vec<u64> = data["run_id"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(shown.len(), 10_000);
    assert!(shown.windows(2).all(|w| w[0] < w[1]), "in table order");
    // The whole table's range, not the sample's, bounds the page's axes (and filters).
    let runs = read(&tmp.path().join("big/runs.parquet"));
    let y = runs.column("y").unwrap().f64().unwrap();
    let column = data["columns"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "y")
        .unwrap();
    assert_eq!(column["min"].as_f64(), y.min());
    assert_eq!(column["max"].as_f64(), y.max());
    assert_eq!(data["trajectories"]["source"], "none");
}

#[test]
fn a_folder_without_a_finished_study_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), &["view", "nothing-here"]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no such folder"));
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    let out = sweep(tmp.path(), &["view", "empty"]);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("manifest.json"));
    assert!(!tmp.path().join("empty/view.html").exists());
}

// ---- in a browser ------------------------------------------------------------------------

/// A rigid-body hemisphere grid of 264 runs with trajectories: gliding runs leave
/// coning_period_s undefined, and the 250 s time limit fails the slower descents (about
/// half), so every metric axis has a missing band.
const BROWSER_STUDY: &str = r#"
[study]
name = "view-browser"
sampler = "grid"
trajectories = true
metrics = ["coning_period_s", "coning_half_angle_deg", "cd_eff_mean", "max_err_fps", "t_end_s"]
window_ft = [150000.0, 240000.0]

[case]
model = "rigid-body"
parachute = "parachutes/hemisphere.toml"
atmosphere = { model = "us1962", constant_density_above_ft = 240000.0 }
wind = { profile = "triangle", amplitude_fps = 100.0, period_ft = 20000.0, top_ft = 240000.0, bottom_ft = 150000.0 }
release = { altitude_ft = 300000.0, velocity = "terminal", tilt_deg = 10.0, spin_rate_rad_s = 1.0 }
stop = { altitude_ft = 150000.0, max_time_s = 250.0 }

[[parameter]]
path = "release.spin_rate_rad_s"
values = [0.0, 0.5, 1.0, 2.0]

[[parameter]]
path = "parachute.damping_coefficient_ft3"
values = [0.0, 1.0e5, 1.0e6]

[[parameter]]
path = "parachute.magnus_coefficient"
range = [0.0, 0.02]
steps = 11

[[parameter]]
path = "parachute.aero.table"
values = ["parachutes/tables/hemisphere-aero.csv", "parachutes/tables/hemisphere-aero-shallow-lobe.csv"]
"#;

const SKIP: &str =
    "skipped: no Chromium (install Debian's `chromium`, or set CHROMIUM to a Chromium binary)";

/// The page opened and ready (its script has drawn every view).
fn open_view(b: &mut Browser, html: &Path) -> Page {
    let url = format!("file://{}", html.canonicalize().unwrap().display());
    let page = b.open(&url, 1400, 1600);
    let ready = b.eval(
        &page,
        "(async () => { for (let k = 0; k < 1200 && !window.chutesweepView; k++) await new Promise(r => setTimeout(r, 50)); return window.chutesweepView ? await window.chutesweepView.ready : 'no chutesweepView'; })()",
    );
    assert_eq!(ready, Value::Bool(true), "the page never got ready");
    page
}

/// Waits until the page has redrawn after a user action.
fn settle(b: &mut Browser, page: &Page) {
    let idle = b.eval(
        page,
        "(async () => { await new Promise(r => setTimeout(r, 100)); for (let k = 0; k < 1200 && !chutesweepView.idle(); k++) await new Promise(r => setTimeout(r, 50)); return chutesweepView.idle(); })()",
    );
    assert_eq!(idle, Value::Bool(true), "the page did not settle");
}

/// Drags along parallel axis `axis` from value `from` to value `to`, as a user would.
fn brush(b: &mut Browser, page: &Page, axis: usize, from: f64, to: f64) {
    let point = |b: &mut Browser, v: f64| {
        let p = b.eval(page, &format!("chutesweepView.axisPoint({axis}, {v})"));
        (p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap())
    };
    let (p, q) = (point(b, from), point(b, to));
    b.drag(page, p, q, 12);
    settle(b, page);
}

fn ids(v: &Value) -> BTreeSet<u64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not a list: {v}"))
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

/// The run_ids of the rows where `mask` holds.
fn run_ids_where(runs: &DataFrame, mask: &[bool]) -> BTreeSet<u64> {
    let mask = BooleanChunked::from_slice("mask".into(), mask);
    let picked = runs.filter(&mask).unwrap();
    picked
        .column("run_id")
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

fn floats(runs: &DataFrame, name: &str) -> Float64Chunked {
    runs.column(name)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .clone()
}

/// Null (and a false comparison) is outside: what `DataFrame.filter` does with a null.
fn truth(mask: BooleanChunked) -> Vec<bool> {
    mask.iter().map(|v| v == Some(true)).collect()
}

/// `pl.col("name")` at the start of `text`: the name and the rest.
fn column_at(text: &str) -> (String, &str) {
    let rest = text
        .strip_prefix("pl.col(")
        .unwrap_or_else(|| panic!("not a column: {text}"));
    // The name is a JSON string literal (the page writes it with JSON.stringify).
    let mut stream = serde_json::Deserializer::from_str(rest).into_iter::<String>();
    let name = stream.next().unwrap().unwrap();
    let rest = &rest[stream.byte_offset()..];
    (name, rest.strip_prefix(')').unwrap())
}

fn number(text: &str) -> f64 {
    text.trim()
        .parse()
        .unwrap_or_else(|_| panic!("not a number: {text:?}"))
}

/// One term of a clause of the page's filter, applied to `runs` with polars' kernels.
fn term(runs: &DataFrame, text: &str) -> Vec<bool> {
    let text = text.trim();
    if text == "pl.lit(False)" {
        return vec![false; runs.height()];
    }
    if let Some(inner) = text.strip_prefix('(').and_then(|t| t.strip_suffix(')')) {
        return term(runs, inner);
    }
    if let Some(rest) = text.strip_prefix('~') {
        let (name, tail) = column_at(rest);
        assert_eq!(tail, ".is_finite()", "{text}");
        return floats(runs, &name)
            .iter()
            .map(|v| v.is_some_and(|v| !v.is_finite()))
            .collect();
    }
    let (name, tail) = column_at(text);
    let column = runs.column(&name).unwrap();
    if tail == ".is_null()" {
        return column.is_null().iter().map(|v| v == Some(true)).collect();
    }
    if tail == ".is_not_null()" {
        return column
            .is_not_null()
            .iter()
            .map(|v| v == Some(true))
            .collect();
    }
    if let Some(args) = tail
        .strip_prefix(".is_between(")
        .and_then(|a| a.strip_suffix(')'))
    {
        let (lo, hi) = args.split_once(',').unwrap();
        let c = floats(runs, &name);
        let inside = c.gt_eq(number(lo)) & c.lt_eq(number(hi));
        return truth(inside);
    }
    if let Some(v) = tail.strip_prefix(" <= ") {
        return truth(floats(runs, &name).lt_eq(number(v)));
    }
    if let Some(v) = tail.strip_prefix(" >= ") {
        return truth(floats(runs, &name).gt_eq(number(v)));
    }
    if let Some(v) = tail.strip_prefix(" == ") {
        let wanted: String = serde_json::from_str(v).unwrap();
        return truth(column.str().unwrap().equal(wanted.as_str()));
    }
    if let Some(list) = tail
        .strip_prefix(".is_in(")
        .and_then(|a| a.strip_suffix(')'))
    {
        let wanted: Vec<String> = serde_json::from_str(list).unwrap();
        return column
            .str()
            .unwrap()
            .iter()
            .map(|v| v.is_some_and(|s| wanted.iter().any(|w| w == s)))
            .collect();
    }
    panic!("a term the test does not know: {text}");
}

/// Applies the page's polars snippet (`selected = runs.filter(clause, ...)`, each clause
/// terms joined by ` | `) to `runs`.
fn apply_filter(runs: &DataFrame, snippet: &str) -> BTreeSet<u64> {
    let body = snippet
        .split_once("selected = runs.filter(\n")
        .unwrap_or_else(|| panic!("no filter in:\n{snippet}"))
        .1;
    let body = body.rsplit_once("\n)").unwrap().0;
    let mut keep = vec![true; runs.height()];
    for line in body.lines() {
        let clause = line.trim().strip_suffix(',').unwrap();
        let mut any = vec![false; runs.height()];
        for t in clause.split(" | ") {
            for (a, b) in any.iter_mut().zip(term(runs, t)) {
                *a |= b;
            }
        }
        for (k, a) in keep.iter_mut().zip(any) {
            *k &= a;
        }
    }
    run_ids_where(runs, &keep)
}

/// Asserts the page said nothing wrong and fetched nothing but itself.
fn check_quiet_and_offline(b: &mut Browser, html: &Path) {
    b.drain();
    let page_url = format!("file://{}", html.canonicalize().unwrap().display());
    let mut problems = Vec::new();
    for e in b.events_of("Runtime.exceptionThrown") {
        problems.push(format!("exception: {}", e["params"]["exceptionDetails"]));
    }
    for e in b.events_of("Runtime.consoleAPICalled") {
        let kind = e["params"]["type"].as_str().unwrap_or("");
        if ["error", "assert", "warning"].contains(&kind) {
            problems.push(format!("console.{kind}: {}", e["params"]["args"]));
        }
    }
    for e in b.events_of("Log.entryAdded") {
        let level = e["params"]["entry"]["level"].as_str().unwrap_or("");
        if level == "error" || level == "warning" {
            problems.push(format!("log {level}: {}", e["params"]["entry"]["text"]));
        }
    }
    let requests: Vec<String> = b
        .events_of("Network.requestWillBeSent")
        .iter()
        .map(|e| {
            e["params"]["request"]["url"]
                .as_str()
                .unwrap_or("")
                .to_string()
        })
        .collect();
    for url in &requests {
        if *url != page_url {
            problems.push(format!("a request for {url}"));
        }
    }
    assert!(
        requests.contains(&page_url),
        "the page's own load was not seen: {requests:?}"
    );
    assert!(problems.is_empty(), "{problems:#?}");
}

/// A screenshot that shows something: a PNG of the page's width whose parallel coordinates
/// (the box `chart`, page pixels: x, y, width, height) are drawn. Measured on this study:
/// with every run's line, 17 % of the chart's pixels are off white, in some 2,200 colours;
/// the same chart emptied of its lines (axes and labels only), 2.4 % in 290.
fn check_not_blank(png_bytes: &[u8], chart: [f64; 4]) {
    let decoder = png::Decoder::new(png_bytes);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.width, 1400);
    let channels = info.color_type.samples();
    let width = info.width as usize;
    let [x0, y0, w, h] = chart.map(|v| v.round().max(0.0) as usize);
    assert!(
        y0 + h <= info.height as usize && x0 + w <= width,
        "{chart:?}"
    );
    let mut inked = 0usize;
    let mut colours = BTreeSet::new();
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let p = &buf[(y * width + x) * channels..][..3];
            if p.iter().any(|&c| c < 235) {
                inked += 1;
            }
            colours.insert((p[0] >> 3, p[1] >> 3, p[2] >> 3));
        }
    }
    let total = w * h;
    eprintln!(
        "parallel coordinates: {inked} of {total} pixels drawn, {} colours",
        colours.len()
    );
    assert!(
        inked * 10 > total,
        "only {inked} of {total} pixels are drawn"
    );
    assert!(colours.len() > 1000, "only {} colours", colours.len());
}

#[test]
fn brushing_an_axis_leaves_exactly_the_runs_in_its_range() {
    let Some(chromium) = browser::chromium() else {
        eprintln!("{SKIP}");
        return;
    };
    let tmp = workspace_with(&[("view.toml", BROWSER_STUDY)]);
    let run = sweep(tmp.path(), &["view.toml", "--out", "out", "-q"]);
    assert_eq!(
        run.status.code(),
        Some(1),
        "some runs fail: {}",
        describe(&run)
    );
    let made = sweep(tmp.path(), &["view", "out"]);
    assert_eq!(made.status.code(), Some(0), "{}", describe(&made));
    let html = tmp.path().join("out/view.html");
    let runs = read(&tmp.path().join("out/runs.parquet"));
    assert_eq!(runs.height(), 264);
    let failed = truth(
        runs.column("status")
            .unwrap()
            .str()
            .unwrap()
            .equal("failed"),
    );
    let coning = floats(&runs, "coning_period_s");
    assert!(
        failed.iter().any(|f| *f) && failed.iter().any(|f| !*f),
        "a mix of failures"
    );
    let gliding = coning
        .is_null()
        .iter()
        .zip(&failed)
        .filter(|(n, f)| *n == Some(true) && !**f)
        .count();
    assert!(
        gliding > 0,
        "some runs that succeeded leave coning_period_s undefined"
    );

    let mut b = Browser::launch(&chromium);
    let page = open_view(&mut b, &html);
    assert_eq!(
        b.eval(&page, "chutesweepView.runCount()").as_u64(),
        Some(264)
    );
    // One line per run, each through every axis (a missing value on its axis's band).
    assert_eq!(
        b.eval(&page, "chutesweepView.linesDrawn()").as_u64(),
        Some(264)
    );
    let axes = b.eval(&page, "chutesweepView.axes()");
    let axis = |name: &str| {
        axes.as_array()
            .unwrap()
            .iter()
            .find(|a| a["name"] == name)
            .unwrap_or_else(|| panic!("no axis {name}: {axes}"))
            .clone()
    };
    // Drawn: the screenshot of every run's line, before any brush.
    let chart = b.eval(
        &page,
        "(() => { const r = document.getElementById('parallel').getBoundingClientRect(); return [r.left + scrollX, r.top + scrollY, r.width, r.height]; })()",
    );
    let chart: Vec<f64> = chart
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    check_not_blank(
        &b.screenshot(&page),
        [chart[0], chart[1], chart[2], chart[3]],
    );
    let everyone: BTreeSet<u64> = (0..264).collect();
    assert_eq!(
        ids(&b.eval(&page, "chutesweepView.tableRunIds()")),
        everyone
    );

    // A drag on the spin axis from 0.4 to 1.2 rad/s holds the grid's 0.5 and 1.
    let spin = axis("release.spin_rate_rad_s");
    brush(
        &mut b,
        &page,
        spin["index"].as_u64().unwrap() as usize,
        0.4,
        1.2,
    );
    let brushes = b.eval(&page, "chutesweepView.brushes()");
    assert_eq!(brushes.as_array().unwrap().len(), 1, "{brushes}");
    let range = &brushes[0]["intervals"][0];
    let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    assert!(
        lo > 0.0 && lo <= 0.5 && (1.0..2.0).contains(&hi),
        "{brushes}"
    );
    let spin_values = floats(&runs, "release.spin_rate_rad_s");
    let expected = run_ids_where(&runs, &truth(spin_values.gt_eq(lo) & spin_values.lt_eq(hi)));
    assert_eq!(expected.len(), 132, "two of the four spin rates");
    assert_eq!(
        ids(&b.eval(&page, "chutesweepView.tableRunIds()")),
        expected
    );
    assert_eq!(
        ids(&b.eval(&page, "chutesweepView.echartsActiveRunIds()")),
        expected
    );
    let filter = b.eval(&page, "chutesweepView.filterText()");
    let filter = filter.as_str().unwrap();
    assert_eq!(apply_filter(&runs, filter), expected, "{filter}");

    // Then across coning_period_s from its missing band up into its values: the runs with
    // no coning period (failed or gliding) and the short periods, ANDed with the spin range.
    let period = axis("coning_period_s");
    let band = period["missingAt"]
        .as_f64()
        .expect("coning_period_s has a missing band");
    let present: Vec<f64> = coning.iter().flatten().collect();
    let (min, max) = present
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
    let top = min + 0.4 * (max - min);
    brush(
        &mut b,
        &page,
        period["index"].as_u64().unwrap() as usize,
        band - 0.02 * (max - min),
        top,
    );
    let brushes = b.eval(&page, "chutesweepView.brushes()");
    let second = brushes
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["name"] == "coning_period_s")
        .unwrap_or_else(|| panic!("{brushes}"));
    let (a, z) = (
        second["intervals"][0][0].as_f64().unwrap(),
        second["intervals"][0][1].as_f64().unwrap(),
    );
    assert!(
        a <= band && band <= z,
        "the band is inside the range: {brushes}"
    );
    let coning = floats(&runs, "coning_period_s");
    let in_range = truth(coning.gt_eq(a) & coning.lt_eq(z));
    let in_period: Vec<bool> = truth(coning.is_null())
        .iter()
        .zip(&in_range)
        .map(|(null, inside)| *null || *inside)
        .collect();
    let in_spin = truth(spin_values.gt_eq(lo) & spin_values.lt_eq(hi));
    let both: Vec<bool> = in_period
        .iter()
        .zip(&in_spin)
        .map(|(p, s)| *p && *s)
        .collect();
    let expected = run_ids_where(&runs, &both);
    let with_failures = expected.iter().any(|id| failed[*id as usize]);
    assert!(
        with_failures && expected.len() < 132,
        "{} runs",
        expected.len()
    );
    assert_eq!(
        ids(&b.eval(&page, "chutesweepView.tableRunIds()")),
        expected
    );
    assert_eq!(
        ids(&b.eval(&page, "chutesweepView.echartsActiveRunIds()")),
        expected
    );
    let filter = b.eval(&page, "chutesweepView.filterText()");
    let filter = filter.as_str().unwrap();
    assert!(
        filter.contains("pl.col(\"coning_period_s\").is_null()"),
        "{filter}"
    );
    assert_eq!(apply_filter(&runs, filter), expected, "{filter}");

    // One run up close: a click on the first row whose trajectory the page holds draws its
    // series (E1/E2, altitude, angle of attack, spin, the track from above).
    let shown = b.eval(
        &page,
        "(() => { const tr = [...document.querySelectorAll('#runs tbody tr')].find((r) => r.textContent.includes('•')); tr.click(); return Number(tr.dataset.run); })()",
    );
    let drawn = b.eval(
        &page,
        "['run-error', 'run-altitude', 'run-alpha', 'run-spin', 'run-helix'].map((id) => { const c = echarts.getInstanceByDom(document.getElementById(id)); return c ? c.getOption().series[0].data.length : 0; })",
    );
    let lengths: Vec<u64> = drawn
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert!(lengths.iter().all(|n| *n > 100), "{lengths:?}");
    let title = b.eval(&page, "document.getElementById('run-title').textContent");
    assert_eq!(
        title.as_str(),
        Some(format!("Run {} up close", shown).as_str())
    );
    // The copy button works without a console error (headless may refuse the clipboard:
    // the page then selects the text for the user to copy).
    b.eval(&page, "document.getElementById('copy-filter').click()");
    b.eval(&page, "new Promise((r) => setTimeout(r, 200))");
    let copied = b.eval(&page, "document.getElementById('copy-status').textContent");
    assert!(!copied.as_str().unwrap_or("").is_empty(), "{copied}");

    check_quiet_and_offline(&mut b, &html);
}

#[test]
fn sensitivity_and_campaign_pages_draw_without_a_fault() {
    let Some(chromium) = browser::chromium() else {
        eprintln!("{SKIP}");
        return;
    };
    let tmp = workspace_with(&[(
        "sobol.toml",
        concat!(
            "[study]\nname = \"view-sobol\"\nsampler = \"sobol\"\nsamples = 64\nseed = 3\nnum_resamples = 20\n\n",
            ishigami_case!()
        ),
    )]);
    let run = sweep(tmp.path(), &["sobol.toml", "--out", "sobol", "-q"]);
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    let campaign = study("report-point-mass.toml");
    let run = sweep(
        tmp.path(),
        &[campaign.to_str().unwrap(), "--out", "campaign", "-q"],
    );
    assert_eq!(run.status.code(), Some(0), "{}", describe(&run));
    for dir in ["sobol", "campaign"] {
        let made = sweep(tmp.path(), &["view", dir, "-q"]);
        assert_eq!(made.status.code(), Some(0), "{}", describe(&made));
    }
    let mut b = Browser::launch(&chromium);

    let html = tmp.path().join("sobol/view.html");
    let page = open_view(&mut b, &html);
    let bars = b.eval(
        &page,
        "(() => { const o = echarts.getInstanceByDom(document.getElementById('sensitivity')).getOption(); return [o.series.map((s) => s.name), o.xAxis[0].data]; })()",
    );
    assert_eq!(bars[0], serde_json::json!(["S1", "ST"]), "{bars}");
    assert_eq!(bars[1], serde_json::json!(["x1", "x2", "x3"]), "{bars}");
    let rows = b.eval(
        &page,
        "document.querySelectorAll('#sensitivity-table tbody tr').length",
    );
    let table = read(&tmp.path().join("sobol/sensitivity.parquet"));
    assert_eq!(
        rows.as_u64(),
        Some(table.height() as u64),
        "every row of sensitivity.parquet"
    );
    check_quiet_and_offline(&mut b, &html);

    let mut b = Browser::launch(&chromium);
    let html = tmp.path().join("campaign/view.html");
    let page = open_view(&mut b, &html);
    let groups = b.eval(
        &page,
        "[...document.querySelectorAll('#campaign .chart')].map((d) => { const o = echarts.getInstanceByDom(d).getOption(); return [o.title[0].text, o.series[1].data.length]; })",
    );
    let groups = groups.as_array().unwrap();
    assert_eq!(groups.len(), 2, "{groups:?}");
    assert!(
        groups[0][0].as_str().unwrap().starts_with("Fig. 14: dgb"),
        "{groups:?}"
    );
    assert!(
        groups[1][0]
            .as_str()
            .unwrap()
            .starts_with("Fig. 15: hemisphere"),
        "{groups:?}"
    );
    for g in groups {
        assert!(
            g[1].as_u64().unwrap() >= 40,
            "each run's steady-state points: {g}"
        );
    }
    check_quiet_and_offline(&mut b, &html);
}

/// Not a test: measures a page (`CHUTESWEEP_VIEW_PAGE=DIR/view.html`) in the browser: the
/// time to draw it and to redraw after brushes of the first axis (docs/review.md, "Size and
/// speed"). `cargo test --test view -- --ignored --nocapture measure`.
#[test]
#[ignore = "a measurement, run by hand"]
fn measure_a_page_in_the_browser() {
    let (Some(chromium), Some(html)) = (
        browser::chromium(),
        std::env::var_os("CHUTESWEEP_VIEW_PAGE"),
    ) else {
        eprintln!("give CHUTESWEEP_VIEW_PAGE=DIR/view.html, and install Chromium");
        return;
    };
    let html = std::path::PathBuf::from(html);
    let mut b = Browser::launch(&chromium);
    let started = std::time::Instant::now();
    let page = open_view(&mut b, &html);
    let drawn = started.elapsed();
    let runs = b.eval(&page, "chutesweepView.runCount()");
    let axes = b.eval(&page, "chutesweepView.axes()");
    eprintln!(
        "{}: {} bytes, {runs} runs, drawn {:.2} s after the load began",
        html.display(),
        std::fs::metadata(&html).unwrap().len(),
        drawn.as_secs_f64()
    );
    for (k, (from, to)) in [(0.2, 0.5), (0.5, 0.8), (0.1, 0.9)].into_iter().enumerate() {
        assert_eq!(axes[0]["kind"], "number", "the first axis is a number");
        let range = b.eval(
            &page,
            "(() => { const d = JSON.parse(document.getElementById('chutesweep-data').textContent).columns[0]; return [d.min, d.max]; })()",
        );
        let (min, max) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
        let started = std::time::Instant::now();
        brush(
            &mut b,
            &page,
            0,
            min + from * (max - min),
            min + to * (max - min),
        );
        eprintln!(
            "brush {}: {} runs selected, redrawn in {:.2} s (drag included)",
            k + 1,
            b.eval(&page, "chutesweepView.selectedRunIds().length"),
            started.elapsed().as_secs_f64()
        );
    }
    check_quiet_and_offline(&mut b, &html);
}
