//! A run whose state leaves the physical range fails with that reason instead of ending
//! "ok" with numbers that describe no descent: an altitude more than
//! `MAX_DEPTH_BELOW_STOP_FT` below the stop, a speed through the air more than
//! `MAX_SPEED_FACTOR` times the release's (docs/reliability.md, "What a failed run is").
//! Coarse fixed RK4 steps are the way real cases get there; good steps must stay untouched.

mod common;
use common::{run, spec};
use sim_core::run::{SimError, MAX_DEPTH_BELOW_STOP_FT, MAX_SPEED_FACTOR};
use sim_core::simulate;
use sim_core::trajectory::Column;

/// The report's reference field (100 ft/s, 2 dh = 20,000 ft), released at 300,000 ft.
fn case(model: &str, chute: &str, integrator: &str, release: &str) -> String {
    format!(
        r#"
model = "{model}"
parachute = "parachutes/{chute}.toml"
atmosphere = {{ model = "us1962", constant_density_above_ft = 240000.0 }}
wind = {{ profile = "triangle", amplitude_fps = 100.0, period_ft = 20000.0, top_ft = 240000.0, bottom_ft = 150000.0 }}
release = {{ altitude_ft = 300000.0, {release} }}
stop = {{ altitude_ft = 150000.0 }}
integrator = {integrator}
"#
    )
}

const TERMINAL: &str = "velocity = \"terminal\", tilt_deg = 10.0, spin_rate_rad_s = 1.0";

fn rk4(step_s: f64) -> String {
    format!("{{ method = \"rk4\", step_s = {step_s:?} }}")
}

/// The failure's message, asserting the run failed by leaving the physical range.
fn left_range(text: &str) -> String {
    match simulate(&spec(text)) {
        Err(e @ SimError::OutsidePhysicalRange { .. }) => e.to_string(),
        other => panic!("expected a run outside the physical range, got {other:?}\n{text}"),
    }
}

#[test]
fn the_hemisphere_at_a_100_s_rk4_step_is_a_failed_run_not_an_ok_one() {
    // Before the bound: status ok, motion steady, the stop "reached" at t = 100 s with
    // max_err_fps 1.9e220.
    let m = left_range(&case("rigid-body", "hemisphere", &rk4(100.0), TERMINAL));
    assert!(m.contains("left the physical range at t = 100.0 s"), "{m}");
    assert!(m.contains("speed through the air"), "{m}");
    assert!(
        m.contains(&format!(
            "more than {MAX_SPEED_FACTOR} times the release's (781.4 ft/s)"
        )),
        "{m}"
    );
    assert!(m.contains("case.integrator"), "{m}");
}

#[test]
fn coarse_steps_of_either_model_leave_by_speed_or_by_depth() {
    // Measured: the first bound each case crosses (both would follow a step later).
    for (model, chute, step, bound) in [
        ("rigid-body", "dgb", 5.0, "speed through the air"),
        ("rigid-body", "hemisphere", 30.0, "speed through the air"),
        ("point-mass", "dgb", 20.0, "speed through the air"),
        ("point-mass", "hemisphere", 10.0, "speed through the air"),
        (
            "point-mass",
            "dgb",
            30.0,
            "below the stop altitude (150000 ft)",
        ),
        (
            "point-mass",
            "hemisphere",
            100.0,
            "below the stop altitude (150000 ft)",
        ),
    ] {
        let m = left_range(&case(model, chute, &rk4(step), TERMINAL));
        assert!(m.contains(bound), "{model} {chute} RK4 {step} s: {m}");
        if bound.contains("below") {
            assert!(
                m.contains(&format!("more than {MAX_DEPTH_BELOW_STOP_FT} ft below")),
                "{m}"
            );
        }
    }
}

#[test]
fn runs_that_resolve_the_motion_are_untouched_by_the_bounds() {
    for (model, chute, integrator) in [
        ("rigid-body", "hemisphere", rk4(1.0)),
        ("rigid-body", "dgb", rk4(1.0)),
        ("point-mass", "dgb", rk4(10.0)),
        ("point-mass", "hemisphere", rk4(5.0)),
        (
            "rigid-body",
            "hemisphere",
            "{ method = \"dopri5\" }".to_string(),
        ),
        ("point-mass", "dgb", "{ method = \"dopri5\" }".to_string()),
    ] {
        let r = run(&spec(&case(model, chute, &integrator, TERMINAL)));
        assert!(
            (r.summary.h_end_ft - 150000.0).abs() < 1e-6,
            "{model} {chute} {integrator}: ended at {} ft",
            r.summary.h_end_ft
        );
    }
    // A release given at 5,000 ft/s (six times the DGB's terminal rate at 300,000 ft) is not
    // failed for its speed: the bound is ten times the faster of the two.
    let fast = "velocity = \"given\", velocity_fps = [0.0, 0.0, -5000.0]";
    let r = run(&spec(&case(
        "point-mass",
        "dgb",
        "{ method = \"dopri5\" }",
        fast,
    )));
    let fastest = r
        .trajectory
        .rows
        .iter()
        .map(|row| row[Column::VelFps])
        .fold(0.0f64, f64::max);
    assert!(fastest >= 4999.0, "{fastest}");
}
