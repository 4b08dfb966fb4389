//! `sweep view DIR` without a browser: the page is the same bytes for the same folder, its
//! run values are the table's doubles exactly, the trajectories it runs again (when the study
//! kept none) are the ones the study stored, a study whose files changed is not run again,
//! a bigger study shows a seeded sample, and a folder without a finished study is refused.
//! What the page does in a browser: `tests/view_browser.rs`.

mod common;

use base64::Engine;
use common::{describe, read, sweep, workspace_with};
use polars::prelude::*;
use serde_json::Value;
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
