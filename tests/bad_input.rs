//! A catalogue of broken study, calibration (`fit`), parachute and table files, and of
//! impossible command lines. Each must exit with code 2, say which file and which
//! key path (or line and column) is wrong and what was expected, never panic, and leave no
//! output folder behind; `sweep validate` / `fit validate` must refuse the same files the
//! same way. `catalogue_size_is_at_least_forty` keeps the catalogue from shrinking.
//! `SHOW_MESSAGES=1 cargo test --test bad_input -- --nocapture` prints every message.

mod common;
use common::*;
use std::path::Path;
use std::process::{Command, Output};

/// Which binary reads the broken input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tool {
    Sweep,
    Fit,
}

/// One broken input: files to write (relative to a fresh folder, which already holds the
/// shipped parachutes, `s.toml` = [`GOOD_CASE`], `f.toml` = [`GOOD_FIT`] and
/// `wind.csv` = [`GOOD_WIND`]), the file to run, extra command-line arguments, and fragments
/// the error message must contain.
struct Case {
    name: &'static str,
    tool: Tool,
    files: Vec<(&'static str, Vec<u8>)>,
    input: &'static str,
    args: Vec<&'static str>,
    /// Whether `validate` must refuse it too (not for command-line cases: it takes no
    /// `--out` and no run options).
    validate: bool,
    expect: Vec<&'static str>,
}

impl Case {
    /// A broken study `s.toml` for `sweep`.
    fn study(name: &'static str, text: impl Into<Vec<u8>>, expect: Vec<&'static str>) -> Case {
        Case {
            name,
            tool: Tool::Sweep,
            files: vec![("s.toml", text.into())],
            input: "s.toml",
            args: Vec::new(),
            validate: true,
            expect,
        }
    }

    /// The good study with one broken side file (parachute, table).
    fn side(
        name: &'static str,
        path: &'static str,
        text: impl Into<Vec<u8>>,
        expect: Vec<&'static str>,
    ) -> Case {
        Case {
            name,
            tool: Tool::Sweep,
            files: vec![(path, text.into())],
            input: "s.toml",
            args: Vec::new(),
            validate: true,
            expect,
        }
    }

    /// A broken calibration `f.toml` for `fit`.
    fn fit(name: &'static str, text: String, expect: Vec<&'static str>) -> Case {
        Case {
            name,
            tool: Tool::Fit,
            files: vec![("f.toml", text.into_bytes())],
            input: "f.toml",
            args: Vec::new(),
            validate: true,
            expect,
        }
    }

    /// The good study with impossible command-line arguments.
    fn args(name: &'static str, args: Vec<&'static str>, expect: Vec<&'static str>) -> Case {
        Case {
            name,
            tool: Tool::Sweep,
            files: Vec::new(),
            input: "s.toml",
            args,
            validate: false,
            expect,
        }
    }

    fn with(mut self, path: &'static str, text: String) -> Case {
        self.files.push((path, text.into_bytes()));
        self
    }
}

const GOOD_CASE: &str = concat!(
    r#"
[study]
name = "bad"

"#,
    point_mass_case!()
);

/// A calibration that validates (and would run: one point-mass coefficient, one target).
const GOOD_FIT: &str = concat!(
    r#"
[fit]
name = "badfit"
solver = "nelder-mead"
max_evaluations = 5

"#,
    point_mass_case!(),
    r#"
[[parameter]]
path = "parachute.nominal_drag_coefficient"
initial = 1.2
bounds = [0.5, 2.0]

[[target]]
metric = "t_end_s"
value = 300.0
tolerance = 1.0
"#
);

/// A wind table that loads.
const GOOD_WIND: &str =
    "# test wind\naltitude_ft,east_fps,north_fps\n140000,0,0\n200000,50,-10\n250000,0,0\n";

fn study_with(extra: &str) -> String {
    format!("{GOOD_CASE}\n{extra}")
}

fn replaced(from: &str, to: &str) -> String {
    assert!(
        GOOD_CASE.contains(from),
        "test bug: {from:?} not in the good case"
    );
    GOOD_CASE.replace(from, to)
}

fn fit_with(from: &str, to: &str) -> String {
    assert!(
        GOOD_FIT.contains(from),
        "test bug: {from:?} not in the good fit"
    );
    GOOD_FIT.replacen(from, to, 1)
}

/// The good study with the wind read from `wind.csv`.
fn table_wind_study() -> String {
    replaced(
        "wind = { profile = \"triangle\", amplitude_fps = 100.0, period_ft = 20000.0, top_ft = 240000.0, bottom_ft = 150000.0 }",
        "wind = { profile = \"table\", file = \"wind.csv\" }",
    )
}

fn dgb_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(root().join("studies/parachutes/dgb.toml")).unwrap();
    assert!(text.contains(from), "test bug: {from:?} not in dgb.toml");
    text.replacen(from, to, 1)
}

fn table_with(from: &str, to: &str) -> String {
    let text =
        std::fs::read_to_string(root().join("studies/parachutes/tables/dgb-aero.csv")).unwrap();
    assert!(
        text.contains(from),
        "test bug: {from:?} not in dgb-aero.csv"
    );
    text.replacen(from, to, 1)
}

/// The shipped hemisphere parachute with `from` replaced by `to`.
fn hemisphere_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(root().join("studies/parachutes/hemisphere.toml")).unwrap();
    assert!(
        text.contains(from),
        "test bug: {from:?} not in hemisphere.toml"
    );
    text.replacen(from, to, 1)
}

/// A list study over the whole parachute file and the aerodynamic table (file-valued
/// parameters), with `rows` appended.
fn file_list(settings: &str, rows: &str) -> String {
    sampled(
        "list",
        settings,
        &format!("[[parameter]]\npath = \"parachute\"\n[[parameter]]\npath = \"parachute.aero.table\"\n{rows}"),
    )
}

/// A study with sampler `sampler` (and `settings` lines in [study]) and `params` appended.
fn sampled(sampler: &str, settings: &str, params: &str) -> String {
    study_with(params).replace(
        "name = \"bad\"",
        &format!("name = \"bad\"\nsampler = \"{sampler}\"\n{settings}"),
    )
}

fn catalogue() -> Vec<Case> {
    let grid = |param: &str| sampled("grid", "", &format!("[[parameter]]\n{param}\n"));
    let amplitude = "[[parameter]]\npath = \"wind.amplitude_fps\"\nrange = [1.0, 2.0]";
    vec![
        // ---- study files: TOML syntax, unknown keys, wrong types ----
        Case::study(
            "toml syntax error",
            GOOD_CASE.replace("[case]", "[case"),
            vec!["s.toml", "line", "column", "expected"],
        ),
        Case::study(
            "duplicate key",
            replaced("name = \"bad\"", "name = \"bad\"\nname = \"again\""),
            vec!["s.toml", "line 4", "duplicate key"],
        ),
        Case::study(
            "unterminated string",
            replaced("model = \"point-mass\"", "model = \"point-mass"),
            vec!["s.toml", "line", "column"],
        ),
        Case::study(
            "not utf-8",
            b"[study]\nname = \"bad\xff\"\n".to_vec(),
            vec!["s.toml", "invalid UTF-8 at line 2, column 12", "expected UTF-8"],
        ),
        Case::side(
            "parachute not utf-8",
            "parachutes/dgb.toml",
            dgb_with("name = \"dgb\"", "name = \"dgb~\"").replace('~', "\u{0}").into_bytes().into_iter().map(|b| if b == 0 { 0xff } else { b }).collect::<Vec<u8>>(),
            vec!["dgb.toml", "invalid UTF-8 at line 4, column 12"],
        ),
        Case::study(
            "empty study file",
            String::new(),
            vec!["s.toml", "missing field `study`"],
        ),
        Case::study(
            "unknown key in study",
            replaced("name = \"bad\"", "name = \"bad\"\nsampels = 10"),
            vec!["s.toml", "line", "sampels", "expected one of"],
        ),
        Case::study(
            "unknown top-level table",
            study_with("[studdy]\nname = \"x\""),
            vec!["s.toml", "line", "studdy", "expected one of"],
        ),
        Case::study(
            "unknown key in case",
            replaced("stop = {", "stopp = 1\nstop = {"),
            vec!["s.toml", "stopp", "expected one of"],
        ),
        Case::study(
            "unknown key in release",
            replaced(
                "velocity = \"terminal\"",
                "velocity = \"terminal\", spin = 1.0",
            ),
            vec!["s.toml", "case.release", "spin", "expected one of"],
        ),
        Case::study(
            "unknown key in atmosphere",
            replaced(
                "atmosphere = { model = \"us1962\" }",
                "atmosphere = { model = \"us1962\", density = 1.0 }",
            ),
            vec!["s.toml", "case.atmosphere.density", "expected constant_density_above_ft"],
        ),
        Case::study(
            "wrong type",
            replaced("amplitude_fps = 100.0", "amplitude_fps = \"fast\""),
            vec!["s.toml", "case.wind", "amplitude_fps", "expected f64"],
        ),
        Case::study(
            "wrong type of study seed",
            replaced("name = \"bad\"", "name = \"bad\"\nseed = \"lucky\""),
            vec!["s.toml", "line", "seed", "expected u64"],
        ),
        Case::study(
            "negative step budget",
            replaced("stop = { altitude_ft = 150000.0 }", "stop = { altitude_ft = 150000.0, max_steps = -5 }"),
            vec!["s.toml", "case.stop.max_steps", "expected u64"],
        ),
        Case::study(
            "unknown model",
            replaced("model = \"point-mass\"", "model = \"point-massive\""),
            vec!["s.toml", "case.model", "rigid-body"],
        ),
        Case::study(
            "unknown wind profile",
            replaced("profile = \"triangle\"", "profile = \"sawtooth\""),
            vec!["s.toml", "case.wind", "triangle"],
        ),
        Case::study(
            "unknown integrator",
            replaced("stop = {", "integrator = { method = \"euler\" }\nstop = {"),
            vec!["s.toml", "case.integrator.method", "dopri5"],
        ),
        Case::study(
            "missing release",
            replaced("release = { altitude_ft = 240000.0, velocity = \"terminal\" }\n", ""),
            vec!["s.toml", "missing field `release`"],
        ),
        Case::study(
            "bad study name",
            replaced("name = \"bad\"", "name = \"../escape\""),
            vec!["s.toml", "study.name", "expected a folder name"],
        ),
        // ---- study files: NaN, inf, negative and impossible physical values ----
        Case::study(
            "release below stop",
            replaced("altitude_ft = 240000.0", "altitude_ft = 100000.0"),
            vec!["s.toml", "case.release.altitude_ft", "above the stop"],
        ),
        Case::study(
            "nan output interval",
            study_with("").replace("stop = {", "output = { interval_s = nan }\nstop = {"),
            vec!["s.toml", "case.output.interval_s", "expected a positive interval"],
        ),
        Case::study(
            "nan release altitude",
            replaced("altitude_ft = 240000.0", "altitude_ft = nan"),
            vec!["s.toml", "case.release.altitude_ft", "expected a finite number"],
        ),
        Case::study(
            "infinite wind amplitude",
            replaced("amplitude_fps = 100.0", "amplitude_fps = inf"),
            vec!["s.toml", "case.wind.amplitude_fps", "expected a finite number"],
        ),
        Case::study(
            "negative wind period",
            replaced("period_ft = 20000.0", "period_ft = -20000.0"),
            vec!["s.toml", "case.wind.period_ft", "expected a positive"],
        ),
        Case::study(
            "wind period too short for its band",
            replaced("period_ft = 20000.0", "period_ft = 1e-6"),
            vec!["s.toml", "case.wind.period_ft", "half-periods", "expected at most"],
        ),
        Case::study(
            "wind band upside down",
            replaced("bottom_ft = 150000.0", "bottom_ft = 250000.0"),
            vec!["s.toml", "case.wind.top_ft/bottom_ft", "top_ft > bottom_ft"],
        ),
        Case::study(
            "negative time limit",
            replaced("stop = { altitude_ft = 150000.0 }", "stop = { altitude_ft = 150000.0, max_time_s = -1.0 }"),
            vec!["s.toml", "case.stop.max_time_s", "expected a positive time"],
        ),
        Case::study(
            "zero step budget",
            replaced("stop = { altitude_ft = 150000.0 }", "stop = { altitude_ft = 150000.0, max_steps = 0 }"),
            vec!["s.toml", "case.stop.max_steps", "expected at least 1"],
        ),
        Case::study(
            "tilt beyond 180 degrees",
            replaced("velocity = \"terminal\"", "velocity = \"terminal\", tilt_deg = 200.0"),
            vec!["s.toml", "case.release.tilt_deg", "[0, 180)"],
        ),
        Case::study(
            "given velocity without its vector",
            replaced("velocity = \"terminal\"", "velocity = \"given\""),
            vec!["s.toml", "case.release.velocity_fps", "required"],
        ),
        Case::study(
            "terminal velocity with a vector (conflicting options)",
            replaced("velocity = \"terminal\"", "velocity = \"terminal\", velocity_fps = [0.0, 0.0, -100.0]"),
            vec!["s.toml", "case.release.velocity_fps", "only allowed with velocity = \"given\""],
        ),
        Case::study(
            "negative constant density",
            replaced(
                "atmosphere = { model = \"us1962\" }",
                "atmosphere = { model = \"constant\", density_slug_ft3 = -1e-5 }",
            ),
            vec!["s.toml", "case.atmosphere.density_slug_ft3", "expected a positive density"],
        ),
        Case::study(
            "nan constant-density altitude",
            replaced(
                "atmosphere = { model = \"us1962\" }",
                "atmosphere = { model = \"us1962\", constant_density_above_ft = nan }",
            ),
            vec!["s.toml", "case.atmosphere.constant_density_above_ft", "expected an altitude"],
        ),
        Case::study(
            "release above the atmosphere's range",
            replaced("altitude_ft = 240000.0", "altitude_ft = 400000.0")
                .replace("top_ft = 240000.0", "top_ft = 400000.0"),
            vec!["s.toml", "case.release.altitude_ft", "above the atmosphere model's range"],
        ),
        Case::study(
            "zero integrator tolerance",
            replaced("stop = {", "integrator = { rtol = 0.0 }\nstop = {"),
            vec!["s.toml", "case.integrator.rtol", "expected a positive number"],
        ),
        // ---- parachute files ----
        Case::study(
            "missing parachute file",
            replaced("parachutes/dgb.toml", "parachutes/nope.toml"),
            vec!["nope.toml", "cannot read"],
        ),
        Case::side(
            "parachute is a directory",
            "parachutes/dgb.toml/x",
            String::new(),
            vec!["dgb.toml", "cannot read", "directory"],
        ),
        Case::side(
            "parachute toml syntax error",
            "parachutes/dgb.toml",
            dgb_with("line_count = 18", "line_count = = 18"),
            vec!["dgb.toml", "line 8", "column"],
        ),
        Case::side(
            "unknown key in parachute",
            "parachutes/dgb.toml",
            dgb_with("line_count = 18", "line_count = 18\nline_colour = 3"),
            vec!["dgb.toml", "line", "line_colour", "expected one of"],
        ),
        Case::side(
            "parachute value of wrong type",
            "parachutes/dgb.toml",
            dgb_with("line_count = 18", "line_count = \"many\""),
            vec!["dgb.toml", "line 8", "expected u32"],
        ),
        Case::side(
            "parachute missing a required key",
            "parachutes/dgb.toml",
            dgb_with("reference_diameter_ft = 12.5        # [R]\n", ""),
            vec!["dgb.toml", "missing field `reference_diameter_ft`"],
        ),
        Case::side(
            "negative diameter",
            "parachutes/dgb.toml",
            dgb_with(
                "reference_diameter_ft = 12.5",
                "reference_diameter_ft = -12.5",
            ),
            vec!["s.toml", "case.parachute.reference_diameter_ft", "-12.5", "expected a positive"],
        ),
        Case::side(
            "nan magnus coefficient",
            "parachutes/dgb.toml",
            dgb_with("magnus_coefficient = 0.005", "magnus_coefficient = nan"),
            vec!["s.toml", "case.parachute.magnus_coefficient", "expected a finite number"],
        ),
        Case::side(
            "infinite inertia",
            "parachutes/dgb.toml",
            dgb_with("transverse_inertia_slug_ft2 = 23.7", "transverse_inertia_slug_ft2 = inf"),
            vec!["s.toml", "case.parachute.mass.transverse_inertia_slug_ft2", "expected a positive finite"],
        ),
        Case::side(
            "negative damping",
            "parachutes/dgb.toml",
            dgb_with("damping_coefficient_ft3 = 1.0e4", "damping_coefficient_ft3 = -1.0e4"),
            vec!["s.toml", "case.parachute.damping_coefficient_ft3", ">= 0"],
        ),
        Case::side(
            "store heavier than the system",
            "parachutes/dgb.toml",
            dgb_with("store_weight_lbf = 5.0", "store_weight_lbf = 9.0"),
            vec!["s.toml", "case.parachute.store_weight_lbf", "cannot outweigh"],
        ),
        // A rigid body's principal moments obey I_axial <= 2 I_transverse (Landau &
        // Lifshitz, Mechanics, section 32): 100 beside 36.5 slug ft^2 was accepted.
        Case::side(
            "axial inertia no rigid body has",
            "parachutes/dgb.toml",
            dgb_with("axial_inertia_slug_ft2 = 2.4", "axial_inertia_slug_ft2 = 100.0"),
            vec!["s.toml", "case.parachute.mass.axial_inertia_slug_ft2", "more than twice the transverse inertia", "47.4"],
        ),
        Case::side(
            "axial inertia just past a flat disc's",
            "parachutes/dgb.toml",
            dgb_with("axial_inertia_slug_ft2 = 2.4", "axial_inertia_slug_ft2 = 47.41"),
            vec!["s.toml", "case.parachute.mass.axial_inertia_slug_ft2", "a flat disc has exactly twice"],
        ),
        Case::study(
            "hemisphere with the inertias of no rigid body",
            replaced("parachutes/dgb.toml", "parachutes/odd.toml"),
            vec!["s.toml", "case.parachute.mass.axial_inertia_slug_ft2", "100 slug ft^2", "2 x 36.5 = 73"],
        )
        .with("parachutes/odd.toml", hemisphere_with("axial_inertia_slug_ft2 = 1.9", "axial_inertia_slug_ft2 = 100.0")),
        Case::side(
            "aero table and inline arrays (conflicting options)",
            "parachutes/dgb.toml",
            dgb_with(
                "table = \"tables/dgb-aero.csv\"",
                "table = \"tables/dgb-aero.csv\"\nalpha_deg = [0.0, 10.0]\nct = [1.3, 1.3]\ncn = [0.0, 0.16]",
            ),
            vec!["s.toml", "case.parachute.aero", "not both"],
        ),
        Case::side(
            "inline aero arrays of different lengths",
            "parachutes/dgb.toml",
            dgb_with(
                "table = \"tables/dgb-aero.csv\"",
                "alpha_deg = [0.0, 10.0, 20.0]\nct = [1.3, 1.3]\ncn = [0.0, 0.16, 0.3]",
            ),
            vec!["s.toml", "case.parachute.aero", "differ in length"],
        ),
        // ---- aerodynamic and wind tables (CSV) ----
        Case::side(
            "non-increasing aero table",
            "parachutes/tables/dgb-aero.csv",
            table_with("10,1.31,0.160", "4,1.31,0.160"),
            vec!["dgb-aero.csv", "case.parachute.aero", "increase"],
        ),
        Case::side(
            "non-numeric aero table",
            "parachutes/tables/dgb-aero.csv",
            table_with("10,1.31,0.160", "10,big,0.160"),
            vec!["dgb-aero.csv", "line", "ct", "expected a number"],
        ),
        Case::side(
            "aero table out of range",
            "parachutes/tables/dgb-aero.csv",
            table_with("180,-0.29,0", "190,-0.29,0"),
            vec!["dgb-aero.csv", "[0, 180]"],
        ),
        Case::side(
            "aero coefficient too large",
            "parachutes/tables/dgb-aero.csv",
            table_with("10,1.31,0.160", "10,131,0.160"),
            vec!["dgb-aero.csv", "ct values", "|value| <= 10"],
        ),
        Case::side(
            "empty aero table",
            "parachutes/tables/dgb-aero.csv",
            "alpha_deg,ct,cn\n",
            vec!["dgb-aero.csv", "at least 2"],
        ),
        Case::side(
            "aero table without its header",
            "parachutes/tables/dgb-aero.csv",
            "alpha,c_t,c_n\n0,1.34,0\n180,-0.3,0\n",
            vec!["dgb-aero.csv", "expected a header with columns alpha_deg, ct, cn"],
        ),
        Case::side(
            "aero table with a misspelt moment column",
            "parachutes/tables/dgb-aero.csv",
            "alpha_deg,ct,cn,C_m\n0,1.34,0,0\n90,0.5,0.5,-0.1\n180,-0.3,0,0\n",
            vec!["dgb-aero.csv", "line 1", "column \"C_m\" (column 4)", "nearest valid name is \"cm\""],
        ),
        Case::side(
            "aero table with an upper-case moment column",
            "parachutes/tables/dgb-aero.csv",
            "# moment column in capitals\nalpha_deg,ct,cn,CM\n0,1.34,0,0\n90,0.5,0.5,-0.1\n180,-0.3,0,0\n",
            vec!["dgb-aero.csv", "line 2", "\"CM\"", "nearest valid name is \"cm\"", "optionally cm, mach"],
        ),
        Case::side(
            "aero table with a column named twice",
            "parachutes/tables/dgb-aero.csv",
            "alpha_deg,ct,cn,ct\n0,1.34,0,1.2\n90,0.5,0.5,0.4\n180,-0.3,0,-0.3\n",
            vec!["dgb-aero.csv", "line 1", "column \"ct\" appears twice", "columns 2 and 4"],
        ),
        Case::side(
            "aero table with a nameless column",
            "parachutes/tables/dgb-aero.csv",
            "alpha_deg,ct,cn,\n0,1.34,0,\n90,0.5,0.5,\n180,-0.3,0,\n",
            vec!["dgb-aero.csv", "column 4 has no name"],
        ),
        // Mach 0.5 and 1.0 rows alternating: "found 1 row" of a 4-row file before.
        Case::side(
            "mach table with interleaved blocks",
            "parachutes/tables/dgb-aero.csv",
            "mach,alpha_deg,ct,cn\n0.5,0,1.34,0\n1.0,0,1.3,0\n0.5,180,-0.3,0\n1.0,180,-0.3,0\n",
            vec!["dgb-aero.csv", "mach 0.5 appears in two separate blocks (rows 2 and 4)", "a block per Mach"],
        ),
        Case::side(
            "ragged aero table",
            "parachutes/tables/dgb-aero.csv",
            table_with("10,1.31,0.160", "10,1.31"),
            vec!["dgb-aero.csv", "line", "fields"],
        ),
        Case::side(
            "missing aero table",
            "parachutes/dgb.toml",
            dgb_with("tables/dgb-aero.csv", "tables/absent.csv"),
            vec!["case.parachute.aero.table", "absent.csv", "cannot read"],
        ),
        Case::side(
            "aero table is a directory",
            "parachutes/tables/dir.csv/x",
            String::new(),
            vec!["case.parachute.aero.table", "dir.csv"],
        )
        .with("parachutes/dgb.toml", dgb_with("tables/dgb-aero.csv", "tables/dir.csv")),
        Case::study(
            "missing wind table",
            table_wind_study().replace("wind.csv", "absent.csv"),
            vec!["s.toml", "case.wind.file", "absent.csv", "cannot read"],
        ),
        Case::study(
            "rows file is a directory",
            sampled("list", "rows_file = \"rows\"", "[[parameter]]\npath = \"wind.amplitude_fps\""),
            vec!["s.toml", "rows", "directory"],
        )
        .with("rows/x", String::new()),
        Case::study(
            "wind table is a directory",
            table_wind_study().replace("wind.csv", "winds"),
            vec!["s.toml", "case.wind.file", "winds"],
        )
        .with("winds/x", String::new()),
        Case::study(
            "empty wind table",
            table_wind_study(),
            vec!["wind.csv", "no rows"],
        )
        .with("wind.csv", "altitude_ft,east_fps,north_fps\n".into()),
        Case::study(
            "non-monotonic wind table",
            table_wind_study(),
            vec!["wind.csv", "altitude_ft must increase", "row 3"],
        )
        .with("wind.csv", GOOD_WIND.replace("250000", "190000")),
        Case::study(
            "non-numeric wind table",
            table_wind_study(),
            vec!["wind.csv", "line 4", "east_fps", "expected a number"],
        )
        .with("wind.csv", GOOD_WIND.replace("200000,50", "200000,fifty")),
        Case::study(
            "nan in wind table",
            table_wind_study(),
            vec!["wind.csv", "row 2", "non-finite"],
        )
        .with("wind.csv", GOOD_WIND.replace("200000,50", "200000,NaN")),
        Case::study(
            "wind table without its header",
            table_wind_study(),
            vec!["wind.csv", "expected a header with columns altitude_ft, east_fps, north_fps"],
        )
        .with("wind.csv", "h,e,n\n0,0,0\n".into()),
        Case::study(
            "wind table with an unknown column",
            table_wind_study(),
            vec!["wind.csv", "line 2", "\"up\" (column 4)", "nearest valid name is \"up_fps\""],
        )
        .with("wind.csv", GOOD_WIND.replace("north_fps\n140000,0,0\n200000,50,-10\n250000,0,0", "north_fps,up\n140000,0,0,0\n200000,50,-10,1\n250000,0,0,0")),
        Case::study(
            "wind table with a column named twice",
            table_wind_study(),
            vec!["wind.csv", "column \"east_fps\" appears twice"],
        )
        .with("wind.csv", GOOD_WIND.replace("north_fps\n140000,0,0\n200000,50,-10\n250000,0,0", "east_fps\n140000,0,0,0\n200000,50,-10,1\n250000,0,0,0")),
        // ---- parameters and samplers ----
        Case::study(
            "unknown parameter path",
            grid("path = \"release.spin_rate\"\nvalues = [0.0, 1.0]"),
            vec!["s.toml", "parameter[0].path", "release.spin_rate_rad_s"],
        ),
        Case::study(
            "parameter path names a table",
            grid("path = \"release\"\nvalues = [1.0]"),
            vec!["s.toml", "parameter[0].path", "cannot be swept", "expected a number or string"],
        ),
        Case::study(
            "parameter given twice",
            grid("path = \"wind.amplitude_fps\"\nvalues = [1.0]\n[[parameter]]\npath = \"wind.amplitude_fps\"\nvalues = [2.0]"),
            vec!["s.toml", "parameter[1].path", "given twice"],
        ),
        Case::study(
            "parameter value of wrong type",
            grid("path = \"wind.amplitude_fps\"\nvalues = [\"high\"]"),
            vec!["s.toml", "parameter[0].values[0]", "expected a finite number"],
        ),
        Case::study(
            "nan parameter value",
            grid("path = \"wind.amplitude_fps\"\nvalues = [nan]"),
            vec!["s.toml", "parameter[0].values[0]", "expected a finite number"],
        ),
        Case::study(
            "empty range",
            grid("path = \"wind.amplitude_fps\"\nrange = [100.0, 100.0]\nsteps = 3"),
            vec!["s.toml", "parameter[0].range", "empty", "expected [low, high]"],
        ),
        Case::study(
            "values and range (conflicting options)",
            grid("path = \"wind.amplitude_fps\"\nvalues = [1.0]\nrange = [1.0, 2.0]"),
            vec!["s.toml", "parameter[0]", "give exactly one of"],
        ),
        Case::study(
            "grid range without steps",
            grid("path = \"wind.amplitude_fps\"\nrange = [1.0, 2.0]"),
            vec!["s.toml", "parameter[0]", "a grid needs `values` or a `range` with `steps`"],
        ),
        Case::study(
            "zero grid steps",
            grid("path = \"wind.amplitude_fps\"\nrange = [1.0, 2.0]\nsteps = 0"),
            vec!["s.toml", "parameter[0].steps", "expected at least 1"],
        ),
        Case::study(
            "loguniform through zero",
            sampled("lhs", "samples = 8", "[[parameter]]\npath = \"wind.amplitude_fps\"\nrange = [0.0, 2.0]\ndistribution = \"loguniform\""),
            vec!["s.toml", "parameter[0]"],
        ),
        Case::study(
            "normal with negative std",
            sampled("random", "samples = 8", "[[parameter]]\npath = \"wind.amplitude_fps\"\ndistribution = \"normal\"\nmean = 100.0\nstd = -1.0"),
            vec!["s.toml", "parameter[0]"],
        ),
        Case::study(
            "missing parachute of a swept list",
            grid("path = \"parachute\"\nvalues = [\"parachutes/dgb.toml\", \"parachutes/gone.toml\"]"),
            vec!["s.toml", "parameter[0].values[1]", "gone.toml", "does not exist"],
        ),
        Case::study(
            "unknown sampler",
            study_with("[[parameter]]\npath = \"wind.amplitude_fps\"\nvalues = [1.0]")
                .replace("name = \"bad\"", "name = \"bad\"\nsampler = \"halton\""),
            vec!["s.toml", "sampler", "lhs"],
        ),
        Case::study(
            "parameters without a sampler",
            study_with(amplitude),
            vec!["s.toml", "study.sampler", "choose a sampler"],
        ),
        Case::study(
            "random sampler without samples",
            sampled("random", "", amplitude),
            vec!["s.toml", "study.samples", "needs `samples` >= 1"],
        ),
        Case::study(
            "samples on a grid (conflicting options)",
            sampled("grid", "samples = 10", "[[parameter]]\npath = \"wind.amplitude_fps\"\nvalues = [1.0]"),
            vec!["s.toml", "study.samples", "not used by sampler \"grid\""],
        ),
        Case::study(
            "sobol needs a power of two",
            sampled("sobol", "samples = 100", amplitude),
            vec!["s.toml", "study.samples", "power of two", "128"],
        ),
        Case::study(
            "more samples than memory",
            sampled("lhs", "samples = 1000000000000", amplitude),
            vec!["s.toml", "study.samples", "expected at most"],
        ),
        Case::study(
            "sobol samples that overflow the run count",
            sampled("sobol", "samples = 4611686018427387904", amplitude),
            vec!["s.toml", "study.samples", "expected at most"],
        ),
        Case::study(
            "morris with odd levels",
            sampled("morris", "samples = 4\nlevels = 5", amplitude),
            vec!["s.toml", "study.levels", "even number of levels"],
        ),
        Case::study(
            "levels without morris",
            sampled("lhs", "samples = 4\nlevels = 4", amplitude),
            vec!["s.toml", "study.levels", "only used by sampler \"morris\""],
        ),
        Case::study(
            "one bootstrap resample",
            sampled("sobol", "samples = 8\nnum_resamples = 1", amplitude),
            vec!["s.toml", "study.num_resamples", "expected 2 to"],
        ),
        Case::study(
            "second order without sobol",
            sampled("lhs", "samples = 40\nsecond_order = true", amplitude),
            vec!["s.toml", "study.second_order", "only used by sampler \"sobol\"", "\"lhs\""],
        ),
        Case::study(
            "second order with one parameter",
            sampled("sobol", "samples = 8\nsecond_order = true", amplitude),
            vec!["s.toml", "study.second_order", "pairs of parameters", "has 1"],
        ),
        Case::study(
            "second order with pce",
            sampled("lhs", "samples = 40\nsensitivity = \"pce\"\nsecond_order = true", amplitude),
            vec!["s.toml", "study.second_order", "always gives S2"],
        ),
        Case::study(
            "pce with a grid",
            sampled(
                "grid",
                "sensitivity = \"pce\"",
                "[[parameter]]\npath = \"wind.amplitude_fps\"\nvalues = [1.0, 2.0]",
            ),
            vec!["s.toml", "study.sensitivity", "\"lhs\" or \"random\"", "not \"grid\""],
        ),
        Case::study(
            "pce with sobol",
            sampled("sobol", "samples = 8\nsensitivity = \"pce\"", amplitude),
            vec!["s.toml", "study.sensitivity", "remove `sensitivity`"],
        ),
        Case::study(
            "unknown sensitivity method",
            sampled("lhs", "samples = 40\nsensitivity = \"kriging\"", amplitude),
            vec!["s.toml", "sensitivity", "pce"],
        ),
        Case::study(
            "pce with too few runs",
            sampled("random", "samples = 3\nsensitivity = \"pce\"", amplitude),
            vec!["s.toml", "study.samples", "at least 2 (d + 1) = 4 runs", "got 3"],
        ),
        Case::study(
            "pce with too many runs",
            sampled("lhs", "samples = 50000\nsensitivity = \"pce\"", amplitude),
            vec!["s.toml", "study.samples", "at most 20000 runs", "\"sobol\""],
        ),
        Case::study(
            "max_loo_error without pce",
            sampled("lhs", "samples = 40\nmax_loo_error = 0.1", amplitude),
            vec!["s.toml", "study.max_loo_error", "only used with sensitivity = \"pce\""],
        ),
        Case::study(
            "max_loo_error out of range",
            sampled("lhs", "samples = 40\nsensitivity = \"pce\"\nmax_loo_error = 5.0", amplitude),
            vec!["s.toml", "study.max_loo_error", "(0, 1]", "got 5"],
        ),
        Case::study(
            "pce degree out of range",
            sampled("lhs", "samples = 40\nsensitivity = \"pce\"\npce_max_degree = 0", amplitude),
            vec!["s.toml", "study.pce_max_degree", "1 to 30"],
        ),
        Case::study(
            "confidence level of one",
            sampled("sobol", "samples = 8\nconf_level = 1.0", amplitude),
            vec!["s.toml", "study.conf_level", "expected a probability in (0, 1)"],
        ),
        Case::study(
            "list without rows",
            sampled("list", "", "[[parameter]]\npath = \"wind.amplitude_fps\""),
            vec!["s.toml", "study.sampler", "needs [[row]] tables or study.rows_file"],
        ),
        Case::study(
            "list row with an unknown path",
            sampled("list", "", "[[parameter]]\npath = \"wind.amplitude_fps\"\n[[row]]\n\"wind.amplitude\" = 1.0"),
            vec!["s.toml", "row[0]", "wind.amplitude", "not one of the [[parameter]] paths"],
        ),
        Case::study(
            "missing rows file",
            sampled("list", "rows_file = \"rows.csv\"", "[[parameter]]\npath = \"wind.amplitude_fps\""),
            vec!["s.toml", "study.rows_file", "rows.csv", "cannot read"],
        ),
        Case::study(
            "non-numeric rows file",
            sampled("list", "rows_file = \"rows.csv\"", "[[parameter]]\npath = \"wind.amplitude_fps\""),
            vec!["s.toml", "rows.csv line 3", "wind.amplitude_fps", "expects a number"],
        )
        .with("rows.csv", "wind.amplitude_fps\n50.0\nfast\n".into()),
        Case::study(
            "rows file with an unknown column",
            sampled("list", "rows_file = \"rows.csv\"", "[[parameter]]\npath = \"wind.amplitude_fps\""),
            vec!["s.toml", "study.rows_file", "rows.csv line 1", "\"wind.amplitude\" (column 1)", "nearest valid name is \"wind.amplitude_fps\""],
        )
        .with("rows.csv", "wind.amplitude\n50.0\n".into()),
        Case::study(
            "rows file with a column named twice",
            sampled("list", "rows_file = \"rows.csv\"", "[[parameter]]\npath = \"wind.amplitude_fps\""),
            vec!["s.toml", "study.rows_file", "rows.csv", "line 1", "\"wind.amplitude_fps\" appears twice"],
        )
        .with("rows.csv", "wind.amplitude_fps,wind.amplitude_fps\n50.0,60.0\n".into()),
        // File-valued parameters in a list: each row's files are read and checked as a
        // grid's values are (a missing one passed validate before).
        Case::study(
            "list row naming a missing parachute",
            file_list("", "[[row]]\nparachute = \"parachutes/dgb.toml\"\n\"parachute.aero.table\" = \"parachutes/tables/dgb-aero.csv\"\n[[row]]\nparachute = \"parachutes/gone.toml\"\n\"parachute.aero.table\" = \"parachutes/tables/dgb-aero.csv\""),
            vec!["s.toml", "row[1]", "gone.toml", "does not exist"],
        ),
        Case::study(
            "list row naming a broken parachute",
            file_list("", "[[row]]\nparachute = \"parachutes/broken.toml\"\n\"parachute.aero.table\" = \"parachutes/tables/dgb-aero.csv\""),
            vec!["s.toml", "row[0]", "broken.toml", "line"],
        )
        .with("parachutes/broken.toml", dgb_with("[mass]", "[mass")),
        Case::study(
            "rows file naming a missing aero table",
            file_list("rows_file = \"rows.csv\"", ""),
            vec!["s.toml", "rows.csv line 3", "absent.csv", "does not exist"],
        )
        .with("rows.csv", "parachute,parachute.aero.table\nparachutes/dgb.toml,parachutes/tables/dgb-aero.csv\nparachutes/dgb.toml,parachutes/tables/absent.csv\n".into()),
        Case::study(
            "rows file naming a broken aero table",
            file_list("rows_file = \"rows.csv\"", ""),
            vec!["s.toml", "rows.csv line 2", "bad-aero.csv", "expected a number"],
        )
        .with("rows.csv", "parachute,parachute.aero.table\nparachutes/dgb.toml,parachutes/tables/bad-aero.csv\n".into())
        .with("parachutes/tables/bad-aero.csv", table_with("10,1.31,0.160", "10,big,0.160")),
        Case::study(
            "unknown metric",
            GOOD_CASE.replace(
                "name = \"bad\"",
                "name = \"bad\"\nmetrics = [\"max_error\"]",
            ),
            vec!["s.toml", "study.metrics[0]", "max_err_fps"],
        ),
        Case::study(
            "no metrics",
            GOOD_CASE.replace("name = \"bad\"", "name = \"bad\"\nmetrics = []"),
            vec!["s.toml", "study.metrics", "list at least one metric"],
        ),
        Case::study(
            "metric listed twice",
            GOOD_CASE.replace(
                "name = \"bad\"",
                "name = \"bad\"\nmetrics = [\"t_end_s\", \"t_end_s\"]",
            ),
            vec!["s.toml", "study.metrics[1]", "listed twice"],
        ),
        Case::study(
            "window upside down",
            GOOD_CASE.replace(
                "name = \"bad\"",
                "name = \"bad\"\nwindow_ft = [240000.0, 150000.0]",
            ),
            vec!["s.toml", "study.window_ft", "low < high"],
        ),
        Case::study(
            "campaign report without trajectories",
            GOOD_CASE.replace("name = \"bad\"", "name = \"bad\"\nreport = \"campaign\""),
            vec!["s.toml", "study.report", "trajectories = true"],
        ),
        // ---- the study file itself, and the command line ----
        Case {
            name: "study is a directory",
            tool: Tool::Sweep,
            files: vec![("dir.toml/x", Vec::new())],
            input: "dir.toml",
            args: Vec::new(),
            validate: true,
            expect: vec!["dir.toml", "directory", "expected a study file"],
        },
        Case {
            name: "missing study file",
            tool: Tool::Sweep,
            files: vec![],
            input: "absent.toml",
            args: Vec::new(),
            validate: true,
            expect: vec!["absent.toml", "cannot read"],
        },
        Case::args(
            "output path is a file",
            vec![],
            vec!["out", "exists and is not a folder"],
        )
        .with("out", "a file, not a folder".into()),
        Case::args(
            "shard auto without a scheduler",
            vec!["--shard", "auto"],
            vec!["--shard auto", "SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"],
        ),
        Case::args("zero threads", vec!["--threads", "0"], vec!["--threads", "expected at least 1"]),
        Case::args(
            "ten thousand threads",
            vec!["--threads", "10000"],
            vec!["--threads 10000", "expected at most", "per core", "CPU-bound"],
        ),
        Case {
            name: "ten thousand threads for fit",
            tool: Tool::Fit,
            files: Vec::new(),
            input: "f.toml",
            args: vec!["--threads", "10000"],
            validate: false,
            expect: vec!["--threads 10000", "expected at most", "per core"],
        },
        Case {
            name: "zero threads for fit",
            tool: Tool::Fit,
            files: Vec::new(),
            input: "f.toml",
            args: vec!["--threads", "0"],
            validate: false,
            expect: vec!["--threads", "expected at least 1"],
        },
        Case::study(
            "study name of 300 characters",
            replaced("name = \"bad\"", &format!("name = \"{}\"", "n".repeat(300))),
            vec!["s.toml", "study.name", "a name of 300 characters; expected at most 128"],
        ),
        // --force and --resume into folders that are not the tools' (docs/reliability.md).
        Case::args(
            "force into a folder of a user's files",
            vec!["--force"],
            vec!["out", "--force", "not a chutesweep output", "refusing to delete it"],
        )
        .with("out/notes.txt", "mine".into()),
        Case::args(
            "force into a web app's folder",
            vec!["--force"],
            vec!["out", "--force", "not a chutesweep output"],
        )
        .with("out/manifest.json", "{\"name\": \"app\", \"start_url\": \"/\"}".into())
        .with("out/index.html", "<html></html>".into()),
        Case::args(
            "resume in a web app's folder",
            vec!["--resume"],
            vec!["out", "--resume", "no interrupted run"],
        )
        .with("out/manifest.json", "{\"name\": \"app\"}".into()),
        Case::args(
            "resume and force (conflicting options)",
            vec!["--resume", "--force"],
            vec!["--resume", "--force", "cannot be used with"],
        ),
        Case::args("shard beyond its count", vec!["--shard", "3/2"], vec!["--shard", "3/2"]),
        Case::args(
            "resume with nothing to resume",
            vec!["--resume"],
            vec!["--resume", "no interrupted run"],
        )
        .with("out/stray.txt", "not a study output".into()),
        // ---- calibration files (`fit`) ----
        Case::fit(
            "fit toml syntax error",
            GOOD_FIT.replace("[fit]", "[fit"),
            vec!["f.toml", "line 2", "column", "expected"],
        ),
        Case::fit(
            "unknown key in fit",
            fit_with("max_evaluations = 5", "max_evaluations = 5\nmax_iters = 5"),
            vec!["f.toml", "line", "max_iters", "expected one of"],
        ),
        Case::fit(
            "unknown solver",
            fit_with("solver = \"nelder-mead\"", "solver = \"simplex\""),
            vec!["f.toml", "line", "simplex", "particle-swarm"],
        ),
        Case::fit(
            "zero evaluation budget",
            fit_with("max_evaluations = 5", "max_evaluations = 0"),
            vec!["f.toml", "fit.max_evaluations", "expected at least 1"],
        ),
        Case::fit(
            "a swarm too large to hold",
            fit_with("solver = \"nelder-mead\"", "solver = \"particle-swarm\"\nparticles = 1000000000"),
            vec!["f.toml", "fit.particles", "1000000000 is more than 10000", "in memory"],
        ),
        Case::fit(
            "fit name of 300 characters",
            fit_with("name = \"badfit\"", &format!("name = \"{}\"", "f".repeat(300))),
            vec!["f.toml", "fit.name", "a name of 300 characters"],
        ),
        Case::fit(
            "fit case with the inertias of no rigid body",
            fit_with("parachutes/dgb.toml", "parachutes/odd.toml"),
            vec!["f.toml", "case.parachute.mass.axial_inertia_slug_ft2", "more than twice"],
        )
        .with("parachutes/odd.toml", dgb_with("axial_inertia_slug_ft2 = 2.4", "axial_inertia_slug_ft2 = 50.0")),
        Case::fit(
            "particles without a swarm (conflicting options)",
            fit_with("max_evaluations = 5", "max_evaluations = 5\nparticles = 10"),
            vec!["f.toml", "fit.particles", "particle-swarm"],
        ),
        Case::fit(
            "no parameters to tune",
            fit_with(
                "[[parameter]]\npath = \"parachute.nominal_drag_coefficient\"\ninitial = 1.2\nbounds = [0.5, 2.0]\n",
                "",
            ),
            vec!["f.toml", "missing field `parameter`"],
        ),
        Case::fit(
            "unknown tuned path",
            fit_with("path = \"parachute.nominal_drag_coefficient\"", "path = \"parachute.drag\""),
            vec!["f.toml", "parameter[0].path", "nominal_drag_coefficient"],
        ),
        Case::fit(
            "tuned path holds text",
            fit_with("path = \"parachute.nominal_drag_coefficient\"", "path = \"parachute.name\""),
            vec!["f.toml", "parameter[0].path", "only numbers can be tuned"],
        ),
        Case::fit(
            "nan bounds",
            fit_with("bounds = [0.5, 2.0]", "bounds = [nan, 2.0]"),
            vec!["f.toml", "parameter[0].bounds", "expected [low, high]"],
        ),
        Case::fit(
            "initial outside bounds",
            fit_with("initial = 1.2", "initial = 3.0"),
            vec!["f.toml", "parameter[0].initial", "outside bounds"],
        ),
        Case::fit(
            "zero tolerance",
            fit_with("tolerance = 1.0", "tolerance = 0.0"),
            vec!["f.toml", "target[0].tolerance", "expected a positive number"],
        ),
        Case::fit(
            "negative weight",
            fit_with("tolerance = 1.0", "tolerance = 1.0\nweight = -2.0"),
            vec!["f.toml", "target[0].weight", "expected a positive number"],
        ),
        Case::fit(
            "unknown target metric",
            fit_with("metric = \"t_end_s\"", "metric = \"t_end\""),
            vec!["f.toml", "target[0].metric", "t_end_s"],
        ),
        Case::fit(
            "profile target with a value",
            fit_with("metric = \"t_end_s\"", "metric = \"cd_eff\""),
            vec!["f.toml", "target[0]", "points = [[altitude_ft, value], ...]"],
        ),
        Case::fit(
            "profile target with a nan point",
            fit_with("metric = \"t_end_s\"\nvalue = 300.0", "metric = \"cd_eff\"\npoints = [[200000.0, nan]]"),
            vec!["f.toml", "target[0].points", "finite"],
        ),
        Case::fit(
            "target without a value",
            fit_with("value = 300.0\n", ""),
            vec!["f.toml", "target[0]", "needs `value = ...`"],
        ),
        Case::fit(
            "twin and target value (conflicting options)",
            fit_with("max_evaluations = 5", "max_evaluations = 5\ntwin = { \"parachute.nominal_drag_coefficient\" = 1.3 }"),
            vec!["f.toml", "target[0].value", "twin"],
        ),
        Case::fit(
            "twin missing a tuned parameter",
            fit_with("max_evaluations = 5", "max_evaluations = 5\ntwin = { \"parachute.magnus_coefficient\" = 0.01 }")
                .replace("value = 300.0\n", ""),
            vec!["f.toml", "fit.twin", "parachute.nominal_drag_coefficient"],
        ),
        Case::fit(
            "twin outside the bounds",
            fit_with("max_evaluations = 5", "max_evaluations = 5\ntwin = { \"parachute.nominal_drag_coefficient\" = 9.0 }")
                .replace("value = 300.0\n", ""),
            vec!["f.toml", "fit.twin.parachute.nominal_drag_coefficient", "outside"],
        ),
        Case::fit(
            "scenario with an unknown path",
            format!("{GOOD_FIT}\n[[scenario]]\n\"wind.amplitude\" = 50.0\n"),
            vec!["f.toml", "scenario[0]", "wind.amplitude_fps"],
        ),
        Case::fit(
            "scenario value of wrong type",
            format!("{GOOD_FIT}\n[[scenario]]\n\"wind.amplitude_fps\" = \"calm\"\n"),
            vec!["f.toml", "scenario[0].wind.amplitude_fps", "expected a float"],
        ),
        Case::fit(
            "scenario overriding a tuned parameter",
            format!("{GOOD_FIT}\n[[scenario]]\n\"parachute.nominal_drag_coefficient\" = 1.0\n"),
            vec!["f.toml", "scenario[0].parachute.nominal_drag_coefficient", "tuned parameter"],
        ),
        Case::fit(
            "fit window upside down",
            fit_with("max_evaluations = 5", "max_evaluations = 5\nwindow_ft = [2.0, 1.0]"),
            vec!["f.toml", "fit.window_ft", "low < high"],
        ),
        Case::fit(
            "fit case with a broken parachute",
            fit_with("parachutes/dgb.toml", "parachutes/broken.toml"),
            vec!["broken.toml", "line", "expected"],
        )
        .with("parachutes/broken.toml", dgb_with("[mass]", "[mass")),
        Case::fit(
            "fit case with a nan release",
            fit_with("altitude_ft = 240000.0", "altitude_ft = nan"),
            vec!["f.toml", "case.release.altitude_ft", "expected a finite number"],
        ),
        Case::fit(
            "fit case of the ishigami function",
            "[fit]\nname = \"i\"\nsolver = \"nelder-mead\"\n[case]\nmodel = \"ishigami\"\n[[parameter]]\npath = \"x1\"\ninitial = 0.0\nbounds = [-1.0, 1.0]\n[[target]]\nmetric = \"t_end_s\"\nvalue = 1.0\ntolerance = 0.1\n".into(),
            vec!["f.toml", "case.model", "calibration needs a simulation"],
        ),
        Case {
            name: "fit file is a directory",
            tool: Tool::Fit,
            files: vec![("cal.toml/x", Vec::new())],
            input: "cal.toml",
            args: Vec::new(),
            validate: true,
            expect: vec!["cal.toml", "directory", "expected a calibration file"],
        },
    ]
}

fn run_tool(tool: Tool, cwd: &Path, args: &[&str]) -> Output {
    let binary = match tool {
        Tool::Sweep => env!("CARGO_BIN_EXE_sweep"),
        Tool::Fit => env!("CARGO_BIN_EXE_fit"),
    };
    let mut command = Command::new(binary);
    // `--shard auto` reads these; a CI job inside a Slurm array must not change the cases.
    for var in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "JOB_COMPLETION_INDEX",
    ] {
        command.env_remove(var);
    }
    command
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("binary runs")
}

/// A fresh folder with the shipped parachutes and the good files.
fn workspace() -> tempfile::TempDir {
    workspace_with(&[
        ("s.toml", GOOD_CASE),
        ("f.toml", GOOD_FIT),
        ("wind.csv", GOOD_WIND),
    ])
}

/// What is wrong with how `o` handled a broken input.
fn problems(o: &Output, expect: &[&str], stray_output: bool) -> Vec<String> {
    let stderr = String::from_utf8_lossy(&o.stderr);
    let mut problems = Vec::new();
    if o.status.code() != Some(2) {
        problems.push(format!("exit {:?}, expected 2", o.status.code()));
    }
    for fragment in expect {
        if !stderr.contains(fragment) {
            problems.push(format!("message lacks {fragment:?}"));
        }
    }
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
        problems.push("panicked".into());
    }
    if stray_output {
        problems.push("left an output folder".into());
    }
    problems
}

#[test]
fn every_broken_input_is_caught_before_any_run() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for case in catalogue() {
        let tmp = workspace();
        for (path, text) in &case.files {
            let path = tmp.path().join(path);
            // A file that must become a folder ("a directory where a file is expected").
            for dir in path.ancestors().skip(1).take_while(|d| *d != tmp.path()) {
                if dir.is_file() {
                    std::fs::remove_file(dir).unwrap();
                }
            }
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, text).unwrap();
        }
        let out = tmp.path().join("out");
        // A folder the case itself put there (to be refused) is not a stray output.
        let out_before = out.exists();
        let mut args = vec![case.input, "--out", "out", "--quiet"];
        args.extend(&case.args);
        let o = run_tool(case.tool, tmp.path(), &args);
        let stray = out.exists() && (!out_before || out.join(".parts").exists());
        let mut found = problems(&o, &case.expect, stray);
        // `validate` checks the same file the same way.
        if case.validate {
            let v = run_tool(case.tool, tmp.path(), &["validate", case.input]);
            found.extend(
                problems(&v, &case.expect, false)
                    .into_iter()
                    .map(|p| format!("validate: {p}")),
            );
        }
        checked += 1;
        if std::env::var_os("SHOW_MESSAGES").is_some() {
            eprintln!(
                "=== {}\n{}",
                case.name,
                String::from_utf8_lossy(&o.stderr).trim()
            );
        }
        if !found.is_empty() {
            failures.push(format!(
                "{}: {}\n  stderr: {}",
                case.name,
                found.join("; "),
                String::from_utf8_lossy(&o.stderr).trim()
            ));
        }
    }
    eprintln!("{checked} broken inputs checked");
    assert!(
        failures.is_empty(),
        "{} of {checked} broken inputs mishandled:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn catalogue_size_is_at_least_forty() {
    let cases = catalogue();
    let fit = cases.iter().filter(|c| c.tool == Tool::Fit).count();
    assert!(cases.len() >= 40, "{} cases", cases.len());
    assert!(fit >= 10, "{fit} fit cases");
    let mut names: Vec<&str> = cases.iter().map(|c| c.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), cases.len(), "case names must be unique");
}

#[test]
fn the_good_files_of_the_catalogue_pass() {
    // Guards the catalogue itself: each broken file differs from files that work.
    let tmp = workspace();
    write(&tmp.path().join("t.toml"), &table_wind_study());
    let o = sweep(tmp.path(), &["s.toml", "--out", "out", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    let o = sweep(tmp.path(), &["t.toml", "--out", "out-table", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
    for file in ["s.toml", "t.toml"] {
        let o = sweep(tmp.path(), &["validate", file]);
        assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("1 planned run(s)"));
    }
    let o = run_tool(Tool::Fit, tmp.path(), &["validate", "f.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
}

/// A list study's rows may name parachute and table files of their own, as a grid's values
/// may: each row runs with its files ("not among the files read" failed every row whose file
/// differed from the case's), from `[[row]]` tables and from a rows file alike.
#[test]
fn list_rows_with_files_of_their_own_run() {
    let tmp = workspace();
    let rows = [
        ("parachutes/dgb.toml", "parachutes/tables/dgb-aero.csv"),
        (
            "parachutes/hemisphere.toml",
            "parachutes/tables/hemisphere-aero.csv",
        ),
        (
            "parachutes/dgb.toml",
            "parachutes/tables/hemisphere-aero-shallow-lobe.csv",
        ),
    ];
    let tables: String = rows
        .iter()
        .map(|(p, t)| format!("[[row]]\nparachute = \"{p}\"\n\"parachute.aero.table\" = \"{t}\"\n"))
        .collect();
    write(
        &tmp.path().join("rows.toml"),
        &file_list("", &tables).replace("point-mass", "rigid-body"),
    );
    let csv: String = rows.iter().map(|(p, t)| format!("{p},{t}\n")).collect();
    write(
        &tmp.path().join("rows.csv"),
        &format!("parachute,parachute.aero.table\n{csv}"),
    );
    write(
        &tmp.path().join("csv.toml"),
        &file_list("rows_file = \"rows.csv\"", "").replace("point-mass", "rigid-body"),
    );
    for (file, out) in [("rows.toml", "out-rows"), ("csv.toml", "out-csv")] {
        let o = sweep(tmp.path(), &["validate", file]);
        assert_eq!(o.status.code(), Some(0), "{}", describe(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("3 planned run(s)"));
        let o = sweep(tmp.path(), &[file, "--out", out, "--quiet"]);
        assert_eq!(o.status.code(), Some(0), "{file}: {}", describe(&o));
        let runs = read(&tmp.path().join(out).join("runs.parquet"));
        let status: Vec<Option<&str>> = runs
            .column("status")
            .unwrap()
            .str()
            .unwrap()
            .iter()
            .collect();
        assert_eq!(status, [Some("ok"); 3], "{file}");
        let t_end = column_f64(&runs, "t_end_s");
        // Three different systems: three different descents.
        assert!(
            t_end[0] != t_end[1] && t_end[0] != t_end[2],
            "{file}: {t_end:?}"
        );
    }
}
