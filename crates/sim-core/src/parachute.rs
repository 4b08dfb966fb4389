//! A parachute-payload system as data: geometry, weights, mass properties, aerodynamic
//! tables and the damping and Magnus coefficients of the report's Appendix C.
//!
//! Files (`studies/parachutes/*.toml`) deserialize into [`ParachuteConfig`]; `build()` checks
//! every number, converts degrees to radians once, and yields the runtime [`Parachute`].
//! The aerodynamic tables and their file format are those of [`crate::aero`].

use crate::aero::{AeroData, AeroTables, MAX_COEFFICIENT};
use crate::inputs::InputFiles;
use crate::units::G0_FPS2;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// How the Magnus moment depends on spin (Appendix C, eq. 7: M_mt = C_mf q Y_m S).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MagnusModel {
    /// Eq. 7 as printed, applied in the sense of the spin about b3 and zero for a canopy that
    /// does not spin [assumption: the printed formula has no spin rate, yet the report's
    /// non-spinning hemisphere did not cone].
    #[default]
    SpinSign,
    /// Eq. 7 scaled by the spin ratio w3 (D/2) / |V_r|, so the moment grows with the spin
    /// rate as Magnus forces on spinning bodies do [assumption, an alternative reading].
    SpinRatio,
    /// Eq. 7 scaled by w3 / `magnus_reference_spin_rad_s`: proportional to the spin rate
    /// itself, as Section II ties the Magnus force to "the cross velocity combined with the
    /// parachute spin" and the helix to the spin rate [assumption, a third reading].
    SpinRate,
}

/// One documented assumption that fills a gap of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assumption {
    /// The key (or keys) the assumption gives a value to.
    pub key: String,
    /// "R" stated in the report, "L" from the literature, "E" an engineering estimate.
    pub tag: String,
    /// Where the value comes from.
    pub source: String,
    /// What is assumed and why.
    #[serde(default)]
    pub note: String,
}

/// Aerodynamic coefficients against angle of attack: inline, or in a CSV file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroConfig {
    /// CSV file with columns `alpha_deg,ct,cn`, relative to the parachute file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<PathBuf>,
    /// Angle-of-attack breakpoints (deg), 0 to 180.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_deg: Option<Vec<f64>>,
    /// Tangential-force coefficient C_T at each breakpoint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ct: Option<Vec<f64>>,
    /// Normal-force coefficient C_N at each breakpoint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cn: Option<Vec<f64>>,
    /// Moment coefficient C_m of its own at each breakpoint (Appendix C eq. 8); without it
    /// C_m = cm_scale C_N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cm: Option<Vec<f64>>,
    /// Multiplier on the whole C_T table (a calibration knob; 1 = the table as given).
    #[serde(default = "unit_scale")]
    pub ct_scale: f64,
    /// Multiplier on the whole C_N table: it scales the restoring slope about trim without
    /// moving the trim angle (a calibration knob; 1 = the table as given).
    #[serde(default = "unit_scale")]
    pub cn_scale: f64,
    /// Multiplier on the moment coefficient: C_m = cm_scale C_N without a `cm` table (1 is
    /// the thin-shell reading, the normal force acting at the centre of pressure y above the
    /// CG), C_m = cm_scale cm with one; the aerodynamic moment about the CG is q S y C_m
    /// (Appendix C eq. 8). The report lists C_m as its own coefficient, so this is a
    /// calibration knob.
    #[serde(default = "unit_scale")]
    pub cm_scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

/// Mass properties about the system's centre of gravity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassConfig {
    /// Moment of inertia about b1 and b2 (slug ft^2).
    pub transverse_inertia_slug_ft2: f64,
    /// Moment of inertia about b3, the symmetry axis (slug ft^2).
    pub axial_inertia_slug_ft2: f64,
    /// Distance y from the CG to the canopy's centre of pressure, along +b3 (ft).
    pub cp_to_cg_ft: f64,
    /// Height of the CG above the store (ft); informational.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cg_above_store_ft: Option<f64>,
}

/// Relative slack of the triangle inequality of the moments of inertia: a flat disc sits on
/// the bound itself (I_axial = 2 I_transverse), and decimal values of it in a file must not
/// be refused for their last bit.
const INERTIA_BOUND_SLACK: f64 = 1e-12;

impl MassConfig {
    /// The bound every rigid body's principal moments obey: each at most the sum of the
    /// other two (I1 + I2 - I3 = 2 sum(m z^2) >= 0 about the principal axes; equality for a
    /// plane lamina). With two equal transverse moments the only bound that can fail is
    /// I_axial <= 2 I_transverse. Checked only when both moments are positive and finite
    /// (otherwise that is the problem reported).
    pub fn inertia_problems(&self, prefix: &str) -> Vec<String> {
        let (it, ia) = (
            self.transverse_inertia_slug_ft2,
            self.axial_inertia_slug_ft2,
        );
        let valid = |v: f64| v.is_finite() && v > 0.0;
        if valid(it) && valid(ia) && ia > 2.0 * it * (1.0 + INERTIA_BOUND_SLACK) {
            vec![format!(
                "{prefix}.mass.axial_inertia_slug_ft2: {ia} slug ft^2 is more than twice the transverse inertia (2 x {it} = {} slug ft^2); no rigid body has it: an axisymmetric body's axial moment is at most the sum of the two transverse ones (a flat disc has exactly twice)",
                2.0 * it
            )]
        } else {
            Vec::new()
        }
    }
}

/// A parachute file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParachuteConfig {
    /// Short name, used in tables.
    pub name: String,
    /// What this parachute is.
    #[serde(default)]
    pub description: String,
    /// Flying (reference) diameter D (ft); S = pi D^2 / 4.
    pub reference_diameter_ft: f64,
    /// Suspension line length (ft); informational.
    pub line_length_ft: f64,
    /// Number of suspension lines; informational.
    pub line_count: u32,
    /// Total system weight (lbf); mass = weight / g0.
    pub total_weight_lbf: f64,
    /// Store (payload) weight (lbf); informational.
    pub store_weight_lbf: f64,
    /// Nominal drag coefficient on S, used by the point-mass model.
    pub nominal_drag_coefficient: f64,
    /// Angle of attack (deg) at which the canopy trims; informational.
    #[serde(default)]
    pub stable_alpha_deg: f64,
    /// Mass properties.
    pub mass: MassConfig,
    /// Viscous damping coefficient C_md (ft^3): M_d = -C_md mu w, about every axis unless
    /// the transverse or spin coefficient below is given.
    pub damping_coefficient_ft3: f64,
    /// C_md about b1 and b2 (ft^3), when it differs from `damping_coefficient_ft3`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transverse_damping_coefficient_ft3: Option<f64>,
    /// C_md about b3, the spin axis (ft^3), when it differs from `damping_coefficient_ft3`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_damping_coefficient_ft3: Option<f64>,
    /// Aerodynamic pitch-damping derivative C_mq (per radian): a moment
    /// q S D (w_t D / 2 |V_r|) C_mq on the transverse body rates w_t, the form of the
    /// parachute-dynamics literature; negative damps. 0 (none) by default.
    #[serde(default)]
    pub pitch_damping_coefficient: f64,
    /// Spin-driving torque coefficient C_l0 (dimensionless): a moment C_l0 q S D about b3
    /// from an asymmetric canopy (vent vanes, skewed gores). 0 (none) by default.
    #[serde(default)]
    pub spin_torque_coefficient: f64,
    /// Magnus coefficient C_mf (dimensionless): M_mt = C_mf q Y_m S.
    pub magnus_coefficient: f64,
    /// Magnus lever arm Y_m (ft).
    pub magnus_arm_ft: f64,
    /// How the Magnus moment depends on spin.
    #[serde(default)]
    pub magnus_model: MagnusModel,
    /// The spin rate at which the `spin-rate` Magnus law gives C_mf q Y_m S (rad/s).
    #[serde(default = "unit_scale")]
    pub magnus_reference_spin_rad_s: f64,
    /// Aerodynamic tables.
    pub aero: AeroConfig,
    /// Every assumption that fills a gap of the report.
    #[serde(default, rename = "assumption", skip_serializing_if = "Vec::is_empty")]
    pub assumptions: Vec<Assumption>,
}

/// The runtime parachute: everything in ft, slug, s, lbf, rad.
#[derive(Debug, Clone, PartialEq)]
pub struct Parachute {
    /// Name from the file.
    pub name: String,
    /// Reference diameter D (ft).
    pub reference_diameter_ft: f64,
    /// Reference area S = pi D^2 / 4 (ft^2).
    pub reference_area_ft2: f64,
    /// Total weight W (lbf).
    pub weight_lbf: f64,
    /// Mass m = W / g0 (slug).
    pub mass_slug: f64,
    /// Transverse moment of inertia (slug ft^2).
    pub transverse_inertia_slug_ft2: f64,
    /// Axial moment of inertia (slug ft^2).
    pub axial_inertia_slug_ft2: f64,
    /// Distance y from CG to canopy centre of pressure along b3 (ft).
    pub cp_to_cg_ft: f64,
    /// Nominal drag coefficient (point-mass model).
    pub nominal_drag_coefficient: f64,
    /// C_md about b1 and b2 (ft^3).
    pub transverse_damping_ft3: f64,
    /// C_md about b3 (ft^3).
    pub spin_damping_ft3: f64,
    /// C_mq (per rad; negative damps).
    pub pitch_damping_coefficient: f64,
    /// C_l0, the spin-driving torque coefficient.
    pub spin_torque_coefficient: f64,
    /// C_mf.
    pub magnus_coefficient: f64,
    /// Y_m (ft).
    pub magnus_arm_ft: f64,
    /// Spin dependence of the Magnus moment.
    pub magnus_model: MagnusModel,
    /// Reference spin of the `spin-rate` Magnus law (rad/s).
    pub magnus_reference_spin_rad_s: f64,
    /// Aerodynamic tables (alpha in radians).
    pub aero: AeroTables,
}

impl ParachuteConfig {
    /// Every problem with the numbers, each naming its key under `prefix`.
    pub fn problems(&self, prefix: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut positive = |key: &str, v: f64, unit: &str| {
            if !(v.is_finite() && v > 0.0) {
                out.push(format!(
                    "{prefix}.{key}: expected a positive finite number ({unit}), got {v}"
                ));
            }
        };
        positive("reference_diameter_ft", self.reference_diameter_ft, "ft");
        positive("line_length_ft", self.line_length_ft, "ft");
        positive("total_weight_lbf", self.total_weight_lbf, "lbf");
        positive("store_weight_lbf", self.store_weight_lbf, "lbf");
        positive(
            "nominal_drag_coefficient",
            self.nominal_drag_coefficient,
            "dimensionless",
        );
        positive(
            "mass.transverse_inertia_slug_ft2",
            self.mass.transverse_inertia_slug_ft2,
            "slug ft^2",
        );
        positive(
            "mass.axial_inertia_slug_ft2",
            self.mass.axial_inertia_slug_ft2,
            "slug ft^2",
        );
        positive(
            "magnus_reference_spin_rad_s",
            self.magnus_reference_spin_rad_s,
            "rad/s",
        );
        let mut non_negative = |key: &str, v: f64, unit: &str| {
            if !(v.is_finite() && v >= 0.0) {
                out.push(format!(
                    "{prefix}.{key}: expected a finite number >= 0 ({unit}), got {v}"
                ));
            }
        };
        non_negative("mass.cp_to_cg_ft", self.mass.cp_to_cg_ft, "ft");
        non_negative(
            "damping_coefficient_ft3",
            self.damping_coefficient_ft3,
            "ft^3",
        );
        if let Some(v) = self.transverse_damping_coefficient_ft3 {
            non_negative("transverse_damping_coefficient_ft3", v, "ft^3");
        }
        if let Some(v) = self.spin_damping_coefficient_ft3 {
            non_negative("spin_damping_coefficient_ft3", v, "ft^3");
        }
        non_negative("magnus_arm_ft", self.magnus_arm_ft, "ft");
        for (key, v) in [
            ("magnus_coefficient", self.magnus_coefficient),
            ("pitch_damping_coefficient", self.pitch_damping_coefficient),
            ("spin_torque_coefficient", self.spin_torque_coefficient),
        ] {
            if !v.is_finite() {
                out.push(format!("{prefix}.{key}: expected a finite number, got {v}"));
            }
        }
        out.extend(self.mass.inertia_problems(prefix));
        if self.store_weight_lbf > self.total_weight_lbf {
            out.push(format!(
                "{prefix}.store_weight_lbf: the store ({} lbf) cannot outweigh the whole system (total_weight_lbf = {} lbf)",
                self.store_weight_lbf, self.total_weight_lbf
            ));
        }
        out
    }

    /// Builds the runtime parachute; relative table paths resolve against `base_dir`, and
    /// table files come from `files`.
    pub fn build(
        &self,
        base_dir: &Path,
        prefix: &str,
        files: &InputFiles,
    ) -> Result<Parachute, Vec<String>> {
        let mut problems = self.problems(prefix);
        let aero = match self.aero_tables(base_dir, prefix, files) {
            Ok(t) => Some(t),
            Err(mut e) => {
                problems.append(&mut e);
                None
            }
        };
        if !problems.is_empty() {
            return Err(problems);
        }
        let d = self.reference_diameter_ft;
        Ok(Parachute {
            name: self.name.clone(),
            reference_diameter_ft: d,
            reference_area_ft2: std::f64::consts::PI * d * d / 4.0,
            weight_lbf: self.total_weight_lbf,
            mass_slug: self.total_weight_lbf / G0_FPS2,
            transverse_inertia_slug_ft2: self.mass.transverse_inertia_slug_ft2,
            axial_inertia_slug_ft2: self.mass.axial_inertia_slug_ft2,
            cp_to_cg_ft: self.mass.cp_to_cg_ft,
            nominal_drag_coefficient: self.nominal_drag_coefficient,
            transverse_damping_ft3: self
                .transverse_damping_coefficient_ft3
                .unwrap_or(self.damping_coefficient_ft3),
            spin_damping_ft3: self
                .spin_damping_coefficient_ft3
                .unwrap_or(self.damping_coefficient_ft3),
            pitch_damping_coefficient: self.pitch_damping_coefficient,
            spin_torque_coefficient: self.spin_torque_coefficient,
            magnus_coefficient: self.magnus_coefficient,
            magnus_arm_ft: self.magnus_arm_ft,
            magnus_model: self.magnus_model,
            magnus_reference_spin_rad_s: self.magnus_reference_spin_rad_s,
            aero: aero.expect("no problems means the tables built"),
        })
    }

    /// The aerodynamic data as given (a file, or inline arrays) and where it came from.
    fn aero_data(
        &self,
        base_dir: &Path,
        key: &str,
        files: &InputFiles,
    ) -> Result<(std::sync::Arc<AeroData>, String), Vec<String>> {
        let a = &self.aero;
        let inline = (a.alpha_deg.is_some(), a.ct.is_some(), a.cn.is_some());
        match (&a.table, inline) {
            (Some(file), (false, false, false)) if a.cm.is_none() => {
                let path = if file.is_absolute() {
                    file.clone()
                } else {
                    base_dir.join(file)
                };
                let data = files
                    .get_or_parse(&path, AeroData::from_csv)
                    .map_err(|e| vec![format!("{key}.table: {e}")])?;
                Ok((data, format!("{key}.table ({})", path.display())))
            }
            (None, (true, true, true)) => Ok((
                std::sync::Arc::new(AeroData {
                    alpha_deg: a.alpha_deg.clone().unwrap_or_default(),
                    mach: None,
                    ct: a.ct.clone().unwrap_or_default(),
                    cn: a.cn.clone().unwrap_or_default(),
                    cm: a.cm.clone(),
                }),
                key.to_string(),
            )),
            (Some(_), _) => Err(vec![format!(
                "{key}: give either `table` (a CSV file, whose optional `cm` column is the moment table) or the inline arrays `alpha_deg`, `ct`, `cn` (and optionally `cm`), not both"
            )]),
            (None, _) => Err(vec![format!(
                "{key}: expected `table = \"file.csv\"` or all three inline arrays `alpha_deg`, `ct`, `cn`"
            )]),
        }
    }

    fn aero_tables(
        &self,
        base_dir: &Path,
        prefix: &str,
        files: &InputFiles,
    ) -> Result<AeroTables, Vec<String>> {
        let key = format!("{prefix}.aero");
        let a = &self.aero;
        let (data, origin) = self.aero_data(base_dir, &key, files)?;
        let mut problems = Vec::new();
        for (name, scale) in [
            ("ct_scale", a.ct_scale),
            ("cn_scale", a.cn_scale),
            ("cm_scale", a.cm_scale),
        ] {
            if !(scale.is_finite() && scale >= 0.0) {
                problems.push(format!(
                    "{key}.{name}: expected a finite multiplier >= 0, got {scale}"
                ));
            }
        }
        // Checked here, in the file's degrees and rows, once for every coefficient; the
        // tables themselves would name radians and "entries".
        problems.extend(data.problems(&origin));
        // A multiplier may not push a coefficient past what any parachute has.
        for (name, values, scale) in [("ct", &data.ct, a.ct_scale), ("cn", &data.cn, a.cn_scale)] {
            if let Some(bad) = values
                .iter()
                .map(|v| v * scale)
                .find(|v| v.is_finite() && v.abs() > MAX_COEFFICIENT)
            {
                problems.push(format!(
                    "{origin}: {name} values must be finite with |value| <= {MAX_COEFFICIENT}, found {bad} (after {name}_scale = {scale})"
                ));
            }
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        AeroTables::build(&data, a.ct_scale, a.cn_scale, a.cm_scale)
            .map_err(|e| vec![format!("{origin}: {e}")])
    }
}
