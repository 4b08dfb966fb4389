//! The mass properties of a parachute file must be those of a rigid body: principal moments
//! each at most the sum of the other two. Source: Landau & Lifshitz, *Mechanics* (3rd ed.),
//! §32: I1 + I2 - I3 = 2 sum(m z^2) >= 0, with equality for a plane lamina; its Problem 2
//! gives the principal moments of homogeneous bodies, used here as bodies that must pass.
//! With the two transverse moments equal, the bound is I_axial <= 2 I_transverse.

use sim_core::parachute::MassConfig;

fn mass(transverse: f64, axial: f64) -> MassConfig {
    MassConfig {
        transverse_inertia_slug_ft2: transverse,
        axial_inertia_slug_ft2: axial,
        cp_to_cg_ft: 1.0,
        cg_above_store_ft: None,
    }
}

fn refused(transverse: f64, axial: f64) -> Option<String> {
    mass(transverse, axial)
        .inertia_problems("case.parachute")
        .into_iter()
        .next()
}

#[test]
fn homogeneous_bodies_of_landau_lifshitz_pass_and_the_flat_disc_sits_on_the_bound() {
    let (m, r) = (0.25, 6.25); // slug, ft: a canopy's mass and radius
    for h_over_r in [0.0, 0.01, 0.1, 0.5, 1.0, 3.0, 30.0] {
        // Circular cylinder of radius R and height h: I1 = I2 = m (R^2 + h^2/3) / 4,
        // I3 = m R^2 / 2; h = 0 is the flat disc, exactly on the bound.
        let h = h_over_r * r;
        let transverse = m * (r * r + h * h / 3.0) / 4.0;
        let axial = m * r * r / 2.0;
        assert_eq!(
            refused(transverse, axial),
            None,
            "cylinder h/R = {h_over_r}"
        );
        // Circular cone of base radius R and height h, about its centre of mass:
        // I1 = I2 = 3 m (R^2 + h^2 / 4) / 20, I3 = 3 m R^2 / 10.
        let transverse = 3.0 * m * (r * r + h * h / 4.0) / 20.0;
        let axial = 3.0 * m * r * r / 10.0;
        assert_eq!(refused(transverse, axial), None, "cone h/R = {h_over_r}");
        // Ellipsoid of semi-axes R, R, c = h: I1 = I2 = m (R^2 + c^2) / 5, I3 = 2 m R^2 / 5.
        let transverse = m * (r * r + h * h) / 5.0;
        let axial = 2.0 * m * r * r / 5.0;
        assert_eq!(
            refused(transverse, axial),
            None,
            "ellipsoid c/R = {h_over_r}"
        );
    }
    // A thin rod: axial moment near zero, transverse m l^2 / 12.
    assert_eq!(refused(m * 100.0 / 12.0, 1e-9), None);
    // The shipped parachutes (docs/model.md, section 6).
    assert_eq!(refused(23.7, 2.4), None, "dgb");
    assert_eq!(refused(36.5, 1.9), None, "hemisphere");
}

#[test]
fn moments_no_rigid_body_has_are_refused_with_the_bound() {
    // The case that was accepted: axial 100 slug ft^2 beside a transverse 36.5.
    let m = refused(36.5, 100.0).expect("refused");
    assert!(
        m.starts_with("case.parachute.mass.axial_inertia_slug_ft2: 100 slug ft^2"),
        "{m}"
    );
    assert!(
        m.contains("more than twice the transverse inertia (2 x 36.5 = 73 slug ft^2)"),
        "{m}"
    );
    // Just past the flat disc, and far past it, and for a tiny body.
    for (transverse, axial) in [(1.0, 2.0 + 1e-9), (1.0, 2.5), (23.7, 47.41), (1e-6, 3e-6)] {
        assert!(refused(transverse, axial).is_some(), "{transverse} {axial}");
    }
    // Non-positive or non-finite moments are the positivity check's to report, once.
    for (transverse, axial) in [
        (0.0, 1.0),
        (-1.0, 1.0),
        (f64::NAN, 1.0),
        (1.0, f64::INFINITY),
    ] {
        assert_eq!(refused(transverse, axial), None, "{transverse} {axial}");
    }
}
