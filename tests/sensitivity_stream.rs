//! The sensitivity indices a study writes (computed from its runs table in passes, in bounded
//! memory) have the point estimates of the in-memory reference estimators to the bit, on the
//! shipped sobol and morris studies; they are the same whether the table is one file or a
//! partitioned dataset, and `sweep report` reads either layout to the same report.

mod common;
use common::*;
use design::sensitivity::{morris_indices, sobol_indices, sobol_indices_second_order};
use polars::prelude::*;
use std::path::Path;
use sweep::plan::Plan;
use sweep::study::Study;

/// A metric column of a runs table, NaN where null.
fn outputs(runs: &DataFrame, metric: &str) -> Vec<f64> {
    runs.column(metric)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

/// The blocks of `block` rows whose outputs are all finite (what the study keeps).
fn kept_blocks(y: &[f64], block: usize) -> Vec<usize> {
    y.chunks(block)
        .enumerate()
        .filter(|(_, b)| b.len() == block && b.iter().all(|v| v.is_finite()))
        .map(|(i, _)| i)
        .collect()
}

fn sensitivity_column(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

/// Runs `study_file` and checks every metric's point estimates against the reference.
fn check_shipped(study_file: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_shipped(tmp.path(), study_file, "out");
    let study = Study::load(&study(study_file)).unwrap();
    let plan = Plan::new(&study).unwrap();
    let runs = read(&dir.join("runs.parquet"));
    let written = read(&dir.join("sensitivity.parquet"));
    let d = study.parameters.len();
    let sobol = study.sampler.name() == "sobol";
    let block = if sobol { d + 2 } else { d + 1 };
    let (conf, resamples) = (study.section.conf_level, study.section.num_resamples);
    let names = if sobol {
        ["S1", "ST", "S1", "ST"]
    } else {
        ["mu", "mu_star", "sigma", "mu"]
    };
    let columns: Vec<Vec<f64>> = names
        .iter()
        .map(|n| sensitivity_column(&written, n))
        .collect();
    let mut checked = 0;
    for (m, metric) in study.metrics.iter().enumerate() {
        let y = outputs(&runs, &metric.name());
        let kept = kept_blocks(&y, block);
        let y_kept: Vec<f64> = kept
            .iter()
            .flat_map(|&b| y[b * block..(b + 1) * block].to_vec())
            .collect();
        let reference: Vec<[f64; 3]> = if sobol {
            match sobol_indices(&y_kept, d, conf, resamples, 1) {
                Ok(v) => v.iter().map(|i| [i.s1, i.st, f64::NAN]).collect(),
                Err(_) => continue,
            }
        } else {
            let x_kept: Vec<Vec<f64>> = kept
                .iter()
                .flat_map(|&b| {
                    (b * block..(b + 1) * block).map(|k| plan.unit_row(k as u64).unwrap())
                })
                .collect();
            match morris_indices(
                &x_kept,
                &y_kept,
                d,
                kept.len(),
                study.levels,
                conf,
                resamples,
                1,
            ) {
                Ok(v) => v.iter().map(|i| [i.mu, i.mu_star, i.sigma]).collect(),
                Err(_) => continue,
            }
        };
        for (p, want) in reference.iter().enumerate() {
            let row = m * d + p;
            for (c, w) in want.iter().enumerate().take(if sobol { 2 } else { 3 }) {
                let got = columns[c][row];
                assert!(
                    got.to_bits() == w.to_bits() || (got.is_nan() && w.is_nan()),
                    "{study_file}: {} {} {}: written {got}, reference {w}",
                    metric.name(),
                    study.parameters[p].path,
                    names[c]
                );
            }
        }
        checked += 1;
    }
    assert!(checked > 0, "{study_file}: no metric had indices");
}

#[test]
fn ishigami_sobol_indices_equal_the_in_memory_estimator() {
    check_shipped("ishigami-sobol.toml");
}

#[test]
fn coning_sobol_indices_equal_the_in_memory_estimator() {
    check_shipped("coning-sobol.toml");
}

#[test]
fn coning_morris_indices_equal_the_in_memory_estimator() {
    check_shipped("coning-morris.toml");
}

/// A second-order Saltelli study (N (2d + 2) Ishigami runs): its sensitivity.parquet has the
/// parameter rows, then the pair rows, and every S1, ST and S2 equals the in-memory estimator's
/// to the bit; its pair rows have null S1 to ST_conf and its parameter rows null S2.
#[test]
fn second_order_indices_equal_the_in_memory_estimator() {
    let tmp = tempfile::tempdir().unwrap();
    let text = format!(
        "[study]\nname = \"s2\"\nsampler = \"sobol\"\nsamples = 256\nseed = 3\nsecond_order = true\n\n{}",
        ishigami_case!()
    );
    write(&tmp.path().join("s2.toml"), &text);
    let o = sweep(tmp.path(), &["s2.toml", "--out", "out", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    let runs = read(&tmp.path().join("out/runs.parquet"));
    let table = read(&tmp.path().join("out/sensitivity.parquet"));
    let names: Vec<String> = table
        .get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect();
    assert_eq!(
        names,
        [
            "metric",
            "parameter",
            "parameter_2",
            "S1",
            "S1_conf",
            "ST",
            "ST_conf",
            "S2",
            "S2_conf"
        ]
    );
    assert_eq!(table.height(), 3 + 3);
    let reference = sobol_indices_second_order(&outputs(&runs, "y"), 3, 0.95, 100, 1).unwrap();
    let [s1, st, s2] = ["S1", "ST", "S2"].map(|n| {
        table
            .column(n)
            .unwrap()
            .f64()
            .unwrap()
            .iter()
            .collect::<Vec<_>>()
    });
    let second: Vec<Option<&str>> = table
        .column("parameter_2")
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .collect();
    for (i, index) in reference.first.iter().enumerate() {
        assert_eq!(s1[i].map(f64::to_bits), Some(index.s1.to_bits()));
        assert_eq!(st[i].map(f64::to_bits), Some(index.st.to_bits()));
        assert_eq!((s2[i], second[i]), (None, None));
    }
    for (k, pair) in reference.pairs.iter().enumerate() {
        let row = 3 + k;
        assert_eq!(
            s2[row].map(f64::to_bits),
            Some(pair.s2.to_bits()),
            "{pair:?}"
        );
        assert_eq!(s1[row], None);
        assert_eq!(second[row], Some(["x2", "x3", "x3"][k]));
    }
}

/// The shipped polynomial chaos study: S1, ST within 0.01 of Ishigami's analytic values and
/// S13 within 0.02 (the goal of docs/performance.md), its columns, its LOO error, and the
/// leave-one-out table beside it.
#[test]
fn ishigami_pce_study_meets_the_analytic_indices() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_shipped(tmp.path(), "ishigami-pce.toml", "out");
    let table = read(&dir.join("sensitivity.parquet"));
    let names: Vec<String> = table
        .get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect();
    assert_eq!(
        names,
        [
            "metric",
            "parameter",
            "parameter_2",
            "S1",
            "S1_conf",
            "ST",
            "ST_conf",
            "S2",
            "S2_conf",
            "method",
            "loo_error"
        ]
    );
    let [s1, st, s2] = ["S1", "ST", "S2"].map(|n| {
        table
            .column(n)
            .unwrap()
            .f64()
            .unwrap()
            .iter()
            .collect::<Vec<_>>()
    });
    let exact = design::ishigami::analytic_indices(7.0, 0.1);
    for (i, (a1, at)) in exact.iter().enumerate() {
        assert!(
            (s1[i].unwrap() - a1).abs() < 0.01,
            "S1_{} {:?}",
            i + 1,
            s1[i]
        );
        assert!(
            (st[i].unwrap() - at).abs() < 0.01,
            "ST_{} {:?}",
            i + 1,
            st[i]
        );
    }
    let s13 = exact[2].1 - exact[2].0;
    assert!((s2[4].unwrap() - s13).abs() < 0.02, "S13 {:?}", s2[4]);
    assert!(column_f64(&table, "loo_error").iter().all(|e| *e < 1e-3));
    let loo = read(&dir.join("pce.parquet"));
    assert_eq!(loo.height(), 200);
    let predicted = column_f64(&loo, "loo_y");
    let simulated = column_f64(&loo, "y");
    assert_eq!(predicted.len(), 200);
    let worst = predicted
        .iter()
        .zip(&simulated)
        .map(|(p, s)| (p - s).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.1, "{worst}");
}

/// The shipped Ishigami study's intervals hold the analytic indices (as the in-memory
/// bootstrap's did), and a dataset layout gives the same sensitivity table, byte for byte.
#[test]
fn ishigami_intervals_hold_the_analytic_indices_in_either_layout() {
    let tmp = tempfile::tempdir().unwrap();
    let file = run_shipped(tmp.path(), "ishigami-sobol.toml", "file");
    let o = sweep(
        tmp.path(),
        &[
            study("ishigami-sobol.toml").to_str().unwrap(),
            "--out",
            "dataset",
            "--quiet",
            "--layout",
            "dataset",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    let dataset = tmp.path().join("dataset");
    assert!(dataset.join("runs/part-00000.parquet").is_file());
    assert!(!dataset.join("runs.parquet").exists());
    assert_eq!(
        std::fs::read(file.join("sensitivity.parquet")).unwrap(),
        std::fs::read(dataset.join("sensitivity.parquet")).unwrap()
    );
    let df = read(&file.join("sensitivity.parquet"));
    let exact = design::ishigami::analytic_indices(7.0, 0.1);
    let [s1, s1_conf, st, st_conf] =
        ["S1", "S1_conf", "ST", "ST_conf"].map(|n| sensitivity_column(&df, n));
    for (i, (a1, at)) in exact.iter().enumerate() {
        assert!(s1_conf[i] > 0.0 && s1_conf[i] < 0.05, "{s1_conf:?}");
        assert!(
            (s1[i] - a1).abs() <= s1_conf[i],
            "x{} S1 {} vs {a1}",
            i + 1,
            s1[i]
        );
        assert!(
            (st[i] - at).abs() <= st_conf[i],
            "x{} ST {} vs {at}",
            i + 1,
            st[i]
        );
    }
    let manifest = std::fs::read_to_string(dataset.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"layout\": \"dataset\""), "{manifest}");
    assert!(manifest.contains("\"runs/\""), "{manifest}");
    // The report reads the dataset too.
    let o = sweep(tmp.path(), &["report", "dataset", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    assert!(Path::new(&dataset.join("report/report.md")).is_file());
}

/// A campaign report (every run's trajectory, the correlation table) from datasets equals
/// the one from single files: the report reads trajectories and runs in either layout.
#[test]
fn a_campaign_report_reads_datasets_like_files() {
    let tmp = tempfile::tempdir().unwrap();
    let file = run_shipped(tmp.path(), "report-point-mass.toml", "file");
    let o = sweep(
        tmp.path(),
        &[
            study("report-point-mass.toml").to_str().unwrap(),
            "--out",
            "dataset",
            "--quiet",
            "--layout",
            "dataset",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    let dataset = tmp.path().join("dataset");
    assert!(dataset.join("trajectories/part-00000.parquet").is_file());
    for dir in ["file", "dataset"] {
        let o = sweep(tmp.path(), &["report", dir, "--quiet"]);
        assert_eq!(o.status.code(), Some(0), "{dir}: {}", describe(&o));
    }
    assert!(
        std::fs::read(file.join("report/correlation.parquet")).unwrap()
            == std::fs::read(dataset.join("report/correlation.parquet")).unwrap(),
        "the correlation table differs between layouts"
    );
    // The same report, but for the folder's name in its table of studies.
    let text = |dir: &Path| {
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        std::fs::read_to_string(dir.join("report/report.md"))
            .unwrap()
            .replace(&format!("| `{name}` |"), "| `DIR` |")
    };
    assert!(
        text(&file) == text(&dataset),
        "report.md differs between layouts"
    );
}
