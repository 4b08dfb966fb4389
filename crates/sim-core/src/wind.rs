//! Wind profiles: horizontal (and optionally vertical) wind as a function of altitude.
//!
//! Frame: ground axes of the report's Appendix C, g1 east, g2 north, g3 up (ft/s).
//! Every profile is a small type behind one trait, [`WindProfile`]; [`Wind`] holds any of
//! them for the run (an enum, so the right-hand side pays no virtual call).
//!
//! Profiles that are piecewise linear in altitude report their kinks through
//! [`WindProfile::breakpoints_ft`]: the run ends an integration step exactly at each one, so
//! the adaptive integrator never straddles a discontinuity of the wind's slope.

use crate::error::InputError;
use crate::units::RAD_PER_DEG;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Wind velocity as a function of geometric altitude.
pub trait WindProfile: Send + Sync {
    /// Wind velocity in ground axes (ft/s) at altitude `altitude_ft`.
    fn velocity_fps(&self, altitude_ft: f64) -> Vector3<f64>;
    /// Wind shear d(velocity)/d(altitude) (1/s) at `altitude_ft`; one-sided (from below the
    /// altitude, i.e. the slope met by a falling body just after) at a kink.
    fn shear_per_s(&self, altitude_ft: f64) -> Vector3<f64>;
    /// Altitudes (ft) where the profile's slope jumps, highest first.
    fn breakpoints_ft(&self) -> Vec<f64> {
        Vec::new()
    }
    /// The horizontal unit vector the wind blows toward, for a profile that has one: it
    /// defines the along-wind error E1 and the cross-wind E2 (Section III). `None`: E1 is
    /// taken along east, the report's g1.
    fn direction(&self) -> Option<Vector3<f64>> {
        None
    }
}

/// A horizontal unit vector toward `azimuth_deg`, measured clockwise from north.
fn toward_azimuth(azimuth_deg: f64) -> Vector3<f64> {
    // The compass points exactly (sin of 90 deg in floating point leaves 6e-17 on the other
    // axis, which would put a spurious north component in an east wind).
    match azimuth_deg.rem_euclid(360.0) {
        0.0 => Vector3::new(0.0, 1.0, 0.0),
        90.0 => Vector3::new(1.0, 0.0, 0.0),
        180.0 => Vector3::new(0.0, -1.0, 0.0),
        270.0 => Vector3::new(-1.0, 0.0, 0.0),
        _ => {
            let a = azimuth_deg * RAD_PER_DEG;
            Vector3::new(a.sin(), a.cos(), 0.0)
        }
    }
}

/// No wind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calm;

impl WindProfile for Calm {
    fn velocity_fps(&self, _: f64) -> Vector3<f64> {
        Vector3::zeros()
    }
    fn shear_per_s(&self, _: f64) -> Vector3<f64> {
        Vector3::zeros()
    }
}

/// The same wind at every altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantWind {
    /// Wind velocity in ground axes (ft/s).
    pub velocity_fps: Vector3<f64>,
}

impl WindProfile for ConstantWind {
    fn velocity_fps(&self, _: f64) -> Vector3<f64> {
        self.velocity_fps
    }
    fn shear_per_s(&self, _: f64) -> Vector3<f64> {
        Vector3::zeros()
    }
}

/// Wind changing linearly with altitude, blowing toward one azimuth: the wind function of
/// the report's Appendix A, V_w = V_w0 + (dV_w/dz) z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantShear {
    /// Unit vector the wind blows toward.
    pub direction: Vector3<f64>,
    /// Wind speed at the reference altitude (ft/s, signed along `direction`).
    pub speed_at_reference_fps: f64,
    /// Reference altitude (ft).
    pub reference_altitude_ft: f64,
    /// d(speed)/d(altitude) (1/s).
    pub shear_per_s: f64,
}

impl WindProfile for ConstantShear {
    fn velocity_fps(&self, altitude_ft: f64) -> Vector3<f64> {
        let speed = self.speed_at_reference_fps
            + self.shear_per_s * (altitude_ft - self.reference_altitude_ft);
        self.direction * speed
    }
    fn shear_per_s(&self, _: f64) -> Vector3<f64> {
        self.direction * self.shear_per_s
    }
    fn direction(&self) -> Option<Vector3<f64>> {
        Some(self.direction)
    }
}

/// The report's "sawtooth" field (Section I, Figure 3; its reading in docs/model.md, section 2): zero wind at
/// `top_ft`, rising linearly to `amplitude_fps` over the half-period dh = period/2 below it,
/// back to zero over the next dh, and so on down to `bottom_ft`; zero outside the band.
/// The shear magnitude is amplitude/dh, which reproduces the report's quoted range of
/// 0.0015 to 0.08 1/s exactly. Zero wind at the top is an assumption \[E\]: the report's
/// Figure 3 (the phase) is lost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriangleWave {
    /// Unit vector the wind blows toward.
    pub direction: Vector3<f64>,
    /// Peak wind speed Vw (ft/s).
    pub amplitude_fps: f64,
    /// Full period 2 dh (ft).
    pub period_ft: f64,
    /// Top of the wind band (ft); the wind is zero there.
    pub top_ft: f64,
    /// Bottom of the wind band (ft).
    pub bottom_ft: f64,
}

impl TriangleWave {
    /// Half-period dh (ft).
    pub fn half_period_ft(&self) -> f64 {
        0.5 * self.period_ft
    }

    /// Signed speed along `direction` and its slope d(speed)/dh (1/s).
    fn speed_and_slope(&self, altitude_ft: f64) -> (f64, f64) {
        if altitude_ft > self.top_ft || altitude_ft < self.bottom_ft {
            return (0.0, 0.0);
        }
        let depth = (self.top_ft - altitude_ft) / self.period_ft;
        let phase = depth - depth.floor(); // fraction of a period below the last zero
        let slope = 2.0 * self.amplitude_fps / self.period_ft;
        if phase < 0.5 {
            // Falling through the rising half: speed grows as altitude drops.
            (self.amplitude_fps * 2.0 * phase, -slope)
        } else {
            (self.amplitude_fps * 2.0 * (1.0 - phase), slope)
        }
    }
}

impl WindProfile for TriangleWave {
    fn velocity_fps(&self, altitude_ft: f64) -> Vector3<f64> {
        self.direction * self.speed_and_slope(altitude_ft).0
    }
    fn shear_per_s(&self, altitude_ft: f64) -> Vector3<f64> {
        self.direction * self.speed_and_slope(altitude_ft).1
    }
    fn breakpoints_ft(&self) -> Vec<f64> {
        let half = self.half_period_ft();
        let mut points = Vec::new();
        let mut k = 0.0;
        loop {
            let h = self.top_ft - k * half;
            if h <= self.bottom_ft {
                break;
            }
            points.push(h);
            k += 1.0;
        }
        points.push(self.bottom_ft);
        points
    }
    fn direction(&self) -> Option<Vector3<f64>> {
        Some(self.direction)
    }
}

/// A sinusoidal shear field: zero wind at `top_ft`, `amplitude_fps sin(2 pi (top - h) /
/// period)` below it down to `bottom_ft`, zero outside. The smooth counterpart of the
/// report's sawtooth (same amplitude and period, peak shear 2 pi Vw / period instead of
/// 2 Vw / period), for asking what the kinks do to the error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineWave {
    /// Unit vector the wind blows toward.
    pub direction: Vector3<f64>,
    /// Peak wind speed (ft/s).
    pub amplitude_fps: f64,
    /// Period (ft).
    pub period_ft: f64,
    /// Top of the band (ft); the wind is zero there.
    pub top_ft: f64,
    /// Bottom of the band (ft).
    pub bottom_ft: f64,
}

impl SineWave {
    fn speed_and_slope(&self, altitude_ft: f64) -> (f64, f64) {
        if altitude_ft > self.top_ft || altitude_ft < self.bottom_ft {
            return (0.0, 0.0);
        }
        let k = 2.0 * std::f64::consts::PI / self.period_ft;
        let phase = k * (self.top_ft - altitude_ft);
        (
            self.amplitude_fps * phase.sin(),
            -self.amplitude_fps * k * phase.cos(),
        )
    }
}

impl WindProfile for SineWave {
    fn velocity_fps(&self, altitude_ft: f64) -> Vector3<f64> {
        self.direction * self.speed_and_slope(altitude_ft).0
    }
    fn shear_per_s(&self, altitude_ft: f64) -> Vector3<f64> {
        self.direction * self.speed_and_slope(altitude_ft).1
    }
    fn breakpoints_ft(&self) -> Vec<f64> {
        // Smooth inside the band; the slope jumps where the band starts and ends.
        vec![self.top_ft, self.bottom_ft]
    }
    fn direction(&self) -> Option<Vector3<f64>> {
        Some(self.direction)
    }
}

/// A measured or designed profile: east, north (and up) wind at tabulated altitudes,
/// interpolated linearly, held constant beyond the first and last rows.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedWind {
    altitude_ft: Vec<f64>,
    velocity_fps: Vec<Vector3<f64>>,
}

/// What is wrong with a wind table's rows (counted from 1, the header not counted).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WindTableError {
    /// Altitude and velocity columns of different lengths.
    #[error("altitude and velocity columns differ in length")]
    Lengths,
    /// No rows at all.
    #[error("the table has no rows; expected at least one")]
    NoRows,
    /// A row not above the one before it.
    #[error("altitude_ft must increase strictly down the table; row {row} ({altitude_ft}) is not above row {} ({previous_ft})", row - 1)]
    NotIncreasing {
        /// Which row.
        row: usize,
        /// Its altitude.
        altitude_ft: f64,
        /// The altitude of the row before.
        previous_ft: f64,
    },
    /// A row holding NaN or infinity.
    #[error("row {row} has a non-finite value")]
    NotFinite {
        /// Which row.
        row: usize,
    },
}

/// A tabulated profile with more rows than this is not split into integration segments at
/// every row (the integrator's error control handles the kinks instead).
const MAX_TABULATED_BREAKPOINTS: usize = 2_000;

impl TabulatedWind {
    /// Builds a profile from rows sorted by strictly increasing altitude.
    pub fn new(
        altitude_ft: Vec<f64>,
        velocity_fps: Vec<Vector3<f64>>,
    ) -> Result<Self, WindTableError> {
        if altitude_ft.len() != velocity_fps.len() {
            return Err(WindTableError::Lengths);
        }
        if altitude_ft.is_empty() {
            return Err(WindTableError::NoRows);
        }
        for (i, pair) in altitude_ft.windows(2).enumerate() {
            if !(pair[1] > pair[0]) {
                return Err(WindTableError::NotIncreasing {
                    row: i + 2,
                    altitude_ft: pair[1],
                    previous_ft: pair[0],
                });
            }
        }
        for (i, (h, v)) in altitude_ft.iter().zip(&velocity_fps).enumerate() {
            if !h.is_finite() || !v.iter().all(|c| c.is_finite()) {
                return Err(WindTableError::NotFinite { row: i + 1 });
            }
        }
        Ok(TabulatedWind {
            altitude_ft,
            velocity_fps,
        })
    }

    /// Reads and parses the wind table CSV at `path` (see [`TabulatedWind::from_csv`]).
    pub fn read(path: &Path) -> Result<Self, InputError> {
        TabulatedWind::from_csv(path, &crate::files::read_input(path)?)
    }

    /// Parses a CSV file (`text`, read from `path`) with a header
    /// `altitude_ft,east_fps,north_fps[,up_fps]`.
    pub fn from_csv(path: &Path, text: &str) -> Result<Self, InputError> {
        let csv = crate::files::CsvFile::parse(path, text)?;
        let index = csv.require(&["altitude_ft", "east_fps", "north_fps"], &["up_fps"])?;
        let up = csv.column("up_fps");
        let mut altitude = Vec::new();
        let mut velocity = Vec::new();
        for record in &csv.records {
            altitude.push(csv.number(record, index[0], "altitude_ft")?);
            let east = csv.number(record, index[1], "east_fps")?;
            let north = csv.number(record, index[2], "north_fps")?;
            let up = match up {
                Some(i) => csv.number(record, i, "up_fps")?,
                None => 0.0,
            };
            velocity.push(Vector3::new(east, north, up));
        }
        TabulatedWind::new(altitude, velocity).map_err(|e| InputError::whole(path, e.to_string()))
    }

    fn segment(&self, altitude_ft: f64) -> Option<usize> {
        let n = self.altitude_ft.len();
        if n < 2 || altitude_ft <= self.altitude_ft[0] || altitude_ft >= self.altitude_ft[n - 1] {
            return None;
        }
        Some(self.altitude_ft.partition_point(|&h| h <= altitude_ft) - 1)
    }
}

impl WindProfile for TabulatedWind {
    fn velocity_fps(&self, altitude_ft: f64) -> Vector3<f64> {
        match self.segment(altitude_ft) {
            Some(i) => {
                let (h0, h1) = (self.altitude_ft[i], self.altitude_ft[i + 1]);
                let f = (altitude_ft - h0) / (h1 - h0);
                self.velocity_fps[i] * (1.0 - f) + self.velocity_fps[i + 1] * f
            }
            None if altitude_ft <= self.altitude_ft[0] => self.velocity_fps[0],
            None => *self.velocity_fps.last().expect("non-empty"),
        }
    }
    fn shear_per_s(&self, altitude_ft: f64) -> Vector3<f64> {
        match self.segment(altitude_ft) {
            Some(i) => {
                (self.velocity_fps[i + 1] - self.velocity_fps[i])
                    / (self.altitude_ft[i + 1] - self.altitude_ft[i])
            }
            None => Vector3::zeros(),
        }
    }
    fn breakpoints_ft(&self) -> Vec<f64> {
        if self.altitude_ft.len() > MAX_TABULATED_BREAKPOINTS {
            return Vec::new();
        }
        self.altitude_ft.iter().rev().copied().collect()
    }
}

/// The wind of one run: any of the profiles.
#[derive(Debug, Clone, PartialEq)]
pub enum Wind {
    /// No wind.
    Calm(Calm),
    /// The same wind everywhere.
    Constant(ConstantWind),
    /// Linear in altitude.
    Shear(ConstantShear),
    /// The report's sawtooth.
    Triangle(TriangleWave),
    /// A sinusoidal field.
    Sine(SineWave),
    /// Read from a table (shared by every run of a study).
    Table(std::sync::Arc<TabulatedWind>),
}

impl WindProfile for Wind {
    #[inline]
    fn velocity_fps(&self, altitude_ft: f64) -> Vector3<f64> {
        match self {
            Wind::Calm(w) => w.velocity_fps(altitude_ft),
            Wind::Constant(w) => w.velocity_fps(altitude_ft),
            Wind::Shear(w) => w.velocity_fps(altitude_ft),
            Wind::Triangle(w) => w.velocity_fps(altitude_ft),
            Wind::Sine(w) => w.velocity_fps(altitude_ft),
            Wind::Table(w) => w.velocity_fps(altitude_ft),
        }
    }
    fn shear_per_s(&self, altitude_ft: f64) -> Vector3<f64> {
        match self {
            Wind::Calm(w) => w.shear_per_s(altitude_ft),
            Wind::Constant(w) => w.shear_per_s(altitude_ft),
            Wind::Shear(w) => w.shear_per_s(altitude_ft),
            Wind::Triangle(w) => w.shear_per_s(altitude_ft),
            Wind::Sine(w) => w.shear_per_s(altitude_ft),
            Wind::Table(w) => w.shear_per_s(altitude_ft),
        }
    }
    fn breakpoints_ft(&self) -> Vec<f64> {
        match self {
            Wind::Calm(w) => w.breakpoints_ft(),
            Wind::Constant(w) => w.breakpoints_ft(),
            Wind::Shear(w) => w.breakpoints_ft(),
            Wind::Triangle(w) => w.breakpoints_ft(),
            Wind::Sine(w) => w.breakpoints_ft(),
            Wind::Table(w) => w.breakpoints_ft(),
        }
    }
    fn direction(&self) -> Option<Vector3<f64>> {
        match self {
            Wind::Calm(w) => w.direction(),
            Wind::Constant(w) => w.direction(),
            Wind::Shear(w) => w.direction(),
            Wind::Triangle(w) => w.direction(),
            Wind::Sine(w) => w.direction(),
            Wind::Table(w) => w.direction(),
        }
    }
}

/// Most half-periods a triangle wave may have inside its band (each is a wind kink).
pub const MAX_TRIANGLE_KINKS: f64 = 100_000.0;

fn default_azimuth_deg() -> f64 {
    90.0
}

/// `profile = "constant"`: the same wind everywhere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantWindConfig {
    /// [east, north, up] (ft/s).
    pub velocity_fps: [f64; 3],
}

/// `profile = "shear"`: linear in altitude toward one azimuth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearWindConfig {
    /// d(speed)/d(altitude) (1/s).
    pub shear_per_s: f64,
    /// Altitude of `speed_at_reference_fps` (ft).
    #[serde(default)]
    pub reference_altitude_ft: f64,
    /// Speed at the reference altitude (ft/s).
    #[serde(default)]
    pub speed_at_reference_fps: f64,
    /// Direction the wind blows toward, clockwise from north (deg); 90 = east = g1.
    #[serde(default = "default_azimuth_deg")]
    pub azimuth_deg: f64,
}

/// `profile = "triangle"`: the report's sawtooth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriangleWindConfig {
    /// Peak wind speed Vw (ft/s).
    pub amplitude_fps: f64,
    /// Full period 2 dh (ft).
    pub period_ft: f64,
    /// Top of the band (ft), zero wind there.
    pub top_ft: f64,
    /// Bottom of the band (ft).
    pub bottom_ft: f64,
    /// Direction the wind blows toward, clockwise from north (deg); 90 = east = g1.
    #[serde(default = "default_azimuth_deg")]
    pub azimuth_deg: f64,
}

/// `profile = "sine"`: a sinusoidal field with the triangle's keys.
pub type SineWindConfig = TriangleWindConfig;

/// `profile = "table"`: read from a CSV file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableWindConfig {
    /// CSV with columns `altitude_ft,east_fps,north_fps[,up_fps]`, relative to the file that
    /// names it.
    pub file: PathBuf,
}

/// How a study describes the wind (the `wind` table of a case), selected by `profile`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "profile", rename_all = "lowercase")]
pub enum WindConfig {
    /// No wind.
    #[default]
    Calm,
    /// The same wind everywhere.
    Constant(ConstantWindConfig),
    /// Linear in altitude toward one azimuth.
    Shear(ShearWindConfig),
    /// The report's sawtooth.
    Triangle(TriangleWindConfig),
    /// A sinusoidal field.
    Sine(SineWindConfig),
    /// Read from a CSV file.
    Table(TableWindConfig),
}

impl WindConfig {
    /// The profile names a study may give.
    pub const PROFILES: [&'static str; 6] =
        ["calm", "constant", "shear", "triangle", "sine", "table"];

    /// Deserializes the fields of one profile on their own, so that an error names the
    /// field (serde reports errors inside an internally tagged enum without their path).
    pub fn diagnose(value: &toml::Value) -> Option<String> {
        let table = value.as_table()?;
        let profile = table.get("profile").and_then(|p| p.as_str())?;
        let mut rest = table.clone();
        rest.remove("profile");
        let rest = toml::Value::Table(rest);
        fn check<T: serde::de::DeserializeOwned>(v: toml::Value) -> Option<String> {
            serde_path_to_error::deserialize::<_, T>(v).err().map(|e| {
                let path = e.path().to_string();
                format!("{path}: {}", e.into_inner())
            })
        }
        match profile {
            "calm" => (!rest.as_table()?.is_empty()).then(|| {
                format!(
                    "profile \"calm\" takes no other keys, found {:?}",
                    rest.as_table()
                        .map(|t| t.keys().cloned().collect::<Vec<_>>())
                        .unwrap_or_default()
                )
            }),
            "constant" => check::<ConstantWindConfig>(rest),
            "shear" => check::<ShearWindConfig>(rest),
            "triangle" => check::<TriangleWindConfig>(rest),
            "sine" => check::<SineWindConfig>(rest),
            "table" => check::<TableWindConfig>(rest),
            _ => None,
        }
    }

    /// Checks the numbers, naming each bad key under `prefix`.
    pub fn problems(&self, prefix: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut finite = |key: &str, v: f64| {
            if !v.is_finite() {
                out.push(format!("{prefix}.{key}: expected a finite number, got {v}"));
            }
        };
        match self {
            WindConfig::Calm | WindConfig::Table(_) => {}
            WindConfig::Constant(c) => {
                for v in c.velocity_fps {
                    finite("velocity_fps", v);
                }
            }
            WindConfig::Shear(c) => {
                finite("shear_per_s", c.shear_per_s);
                finite("reference_altitude_ft", c.reference_altitude_ft);
                finite("speed_at_reference_fps", c.speed_at_reference_fps);
                finite("azimuth_deg", c.azimuth_deg);
            }
            WindConfig::Triangle(c) | WindConfig::Sine(c) => {
                finite("amplitude_fps", c.amplitude_fps);
                finite("azimuth_deg", c.azimuth_deg);
                if !(c.period_ft.is_finite() && c.period_ft > 0.0) {
                    out.push(format!(
                        "{prefix}.period_ft: expected a positive number of feet, got {}",
                        c.period_ft
                    ));
                }
                if !(c.top_ft.is_finite() && c.bottom_ft.is_finite() && c.top_ft > c.bottom_ft) {
                    out.push(format!(
                        "{prefix}.top_ft/bottom_ft: expected finite altitudes with top_ft > bottom_ft, got {} and {}",
                        c.top_ft, c.bottom_ft
                    ));
                } else if c.period_ft.is_finite() && c.period_ft > 0.0 {
                    // Every half-period is a kink the run stops at (breakpoints_ft lists them
                    // all): a period of a millimetre over the report's 90,000-ft band would
                    // allocate gigabytes before the first step. The report's
                    // densest field has 36 kinks.
                    let kinks = (c.top_ft - c.bottom_ft) / (0.5 * c.period_ft);
                    if kinks > MAX_TRIANGLE_KINKS {
                        let short = |x: f64| {
                            if x < 1e9 {
                                format!("{}", (x * 10.0).ceil() / 10.0)
                            } else {
                                format!("{x:.3e}")
                            }
                        };
                        out.push(format!(
                            "{prefix}.period_ft: {} ft makes {} half-periods between bottom_ft and top_ft; expected at most {MAX_TRIANGLE_KINKS:.0} (period_ft >= {} ft)",
                            c.period_ft,
                            short(kinks),
                            short(2.0 * (c.top_ft - c.bottom_ft) / MAX_TRIANGLE_KINKS)
                        ));
                    }
                }
            }
        }
        out
    }

    /// Builds the runtime profile; `base_dir` resolves a relative table path, and the
    /// table comes from `files`.
    pub fn build(
        &self,
        base_dir: &Path,
        files: &crate::inputs::InputFiles,
    ) -> Result<Wind, InputError> {
        Ok(match self {
            WindConfig::Calm => Wind::Calm(Calm),
            WindConfig::Constant(c) => Wind::Constant(ConstantWind {
                velocity_fps: Vector3::from(c.velocity_fps),
            }),
            WindConfig::Shear(c) => Wind::Shear(ConstantShear {
                direction: toward_azimuth(c.azimuth_deg),
                speed_at_reference_fps: c.speed_at_reference_fps,
                reference_altitude_ft: c.reference_altitude_ft,
                shear_per_s: c.shear_per_s,
            }),
            WindConfig::Triangle(c) => Wind::Triangle(TriangleWave {
                direction: toward_azimuth(c.azimuth_deg),
                amplitude_fps: c.amplitude_fps,
                period_ft: c.period_ft,
                top_ft: c.top_ft,
                bottom_ft: c.bottom_ft,
            }),
            WindConfig::Sine(c) => Wind::Sine(SineWave {
                direction: toward_azimuth(c.azimuth_deg),
                amplitude_fps: c.amplitude_fps,
                period_ft: c.period_ft,
                top_ft: c.top_ft,
                bottom_ft: c.bottom_ft,
            }),
            WindConfig::Table(c) => {
                let path = if c.file.is_absolute() {
                    c.file.clone()
                } else {
                    base_dir.join(&c.file)
                };
                Wind::Table(files.get_or_parse(&path, TabulatedWind::from_csv)?)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Source: the closed form A sin(2 pi (top - h) / P) and its derivative; zero outside.
    #[test]
    fn sine_wave_is_its_closed_form_with_kinks_only_at_the_band_edges() {
        let w = SineWave {
            direction: toward_azimuth(90.0),
            amplitude_fps: 100.0,
            period_ft: 20_000.0,
            top_ft: 240_000.0,
            bottom_ft: 150_000.0,
        };
        for h in [240_000.0, 235_000.0, 230_000.0, 221_234.5, 150_000.0] {
            let phase = 2.0 * std::f64::consts::PI * (240_000.0 - h) / 20_000.0;
            assert_relative_eq!(w.velocity_fps(h).x, 100.0 * phase.sin(), epsilon = 1e-9);
            let step = 0.01;
            let numeric = (w.velocity_fps(h + step).x - w.velocity_fps(h - step).x) / (2.0 * step);
            if h < 240_000.0 && h > 150_000.0 {
                assert_relative_eq!(w.shear_per_s(h).x, numeric, epsilon = 1e-6);
            }
        }
        assert_eq!(w.velocity_fps(250_000.0), Vector3::zeros());
        assert_eq!(w.velocity_fps(140_000.0), Vector3::zeros());
        assert_eq!(w.breakpoints_ft(), vec![240_000.0, 150_000.0]);
        // Its direction defines E1 and E2, as the triangle's does.
        assert_eq!(Wind::Sine(w).direction(), Some(toward_azimuth(90.0)));
    }

    fn report_field() -> TriangleWave {
        TriangleWave {
            direction: toward_azimuth(90.0),
            amplitude_fps: 100.0,
            period_ft: 20_000.0,
            top_ft: 240_000.0,
            bottom_ft: 150_000.0,
        }
    }

    #[test]
    fn triangle_wave_has_the_reports_shape() {
        let w = report_field();
        assert_eq!(w.velocity_fps(240_000.0).x, 0.0);
        assert_relative_eq!(w.velocity_fps(235_000.0).x, 50.0, epsilon = 1e-9);
        assert_relative_eq!(w.velocity_fps(230_000.0).x, 100.0, epsilon = 1e-9);
        assert_relative_eq!(w.velocity_fps(220_000.0).x, 0.0, epsilon = 1e-9);
        assert_eq!(w.velocity_fps(250_000.0).x, 0.0);
        assert_eq!(w.velocity_fps(140_000.0).x, 0.0);
        // Section I: shear = Vw / dh, 0.0015 to 0.08 1/s over the 25 fields.
        assert_relative_eq!(w.shear_per_s(235_000.0).x.abs(), 0.01, epsilon = 1e-12);
        let weakest = TriangleWave {
            amplitude_fps: 30.0,
            period_ft: 40_000.0,
            ..w
        };
        let strongest = TriangleWave {
            amplitude_fps: 200.0,
            period_ft: 5_000.0,
            ..w
        };
        assert_relative_eq!(
            weakest.shear_per_s(230_000.0).x.abs(),
            0.0015,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            strongest.shear_per_s(239_000.0).x.abs(),
            0.08,
            epsilon = 1e-12
        );
        let kinks = w.breakpoints_ft();
        assert_eq!(kinks.first(), Some(&240_000.0));
        assert_eq!(kinks.last(), Some(&150_000.0));
        assert_eq!(kinks.len(), 10);
    }

    #[test]
    fn azimuth_is_clockwise_from_north() {
        let north = toward_azimuth(0.0);
        let east = toward_azimuth(90.0);
        assert_relative_eq!(north, Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
        assert_relative_eq!(east, Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-15);
    }

    #[test]
    fn tabulated_wind_interpolates_and_holds_its_ends() {
        let w = TabulatedWind::new(
            vec![0.0, 1000.0, 3000.0],
            vec![
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(10.0, -10.0, 0.0),
                Vector3::new(30.0, 10.0, 0.0),
            ],
        )
        .unwrap();
        assert_relative_eq!(w.velocity_fps(500.0).x, 5.0);
        assert_relative_eq!(w.velocity_fps(2000.0).y, 0.0);
        assert_relative_eq!(w.velocity_fps(9000.0).x, 30.0);
        assert_relative_eq!(w.velocity_fps(-10.0).x, 0.0);
        assert_relative_eq!(w.shear_per_s(2000.0).x, 0.01);
        assert!(TabulatedWind::new(vec![0.0, 0.0], vec![Vector3::zeros(); 2]).is_err());
        assert!(TabulatedWind::new(vec![], vec![]).is_err());
    }

    /// A wind table's columns are checked as an aerodynamic table's: a misspelt vertical
    /// wind column ran as calm air, a duplicated one took the first.
    #[test]
    fn wind_table_columns_must_be_known_and_once_each() {
        let path = Path::new("w.csv");
        let rows = "0,1,2,3\n1000,1,2,3\n";
        for (header, named, nearest) in [
            (
                "altitude_ft,east_fps,north_fps,up_fsp",
                "\"up_fsp\"",
                "up_fps",
            ),
            (
                "altitude_ft,east_fps,north_fps,Up_fps",
                "\"Up_fps\"",
                "up_fps",
            ),
            (
                "altitude_ft,east_fps,north_fps,north",
                "\"north\"",
                "north_fps",
            ),
        ] {
            let e = TabulatedWind::from_csv(path, &format!("{header}\n{rows}"))
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("w.csv: line 1: column "), "{e}");
            assert!(e.contains(named), "{e}");
            assert!(
                e.contains(&format!("the nearest valid name is {nearest:?}")),
                "{e}"
            );
        }
        let e = TabulatedWind::from_csv(
            path,
            &format!("altitude_ft,east_fps,north_fps,east_fps\n{rows}"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("column \"east_fps\" appears twice"), "{e}");
        assert!(TabulatedWind::from_csv(
            path,
            &format!("altitude_ft,east_fps,north_fps,up_fps\n{rows}")
        )
        .is_ok());
    }
}
