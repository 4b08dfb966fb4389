//! Aerodynamic coefficient tables: body-axis tangential C_T (along b3) and normal C_N
//! (across it, positive pushing the canopy downwind), as the report's Figures 2a and 2b give
//! them, and optionally the moment coefficient C_m of Appendix C eq. 8 as a table of its
//! own; each against angle of attack, and optionally also Mach number.
//!
//! File format (CSV, `#` comments): columns `alpha_deg, ct, cn`, optionally `cm`, optionally
//! `mach`. Without `mach` the rows are one curve with strictly increasing alpha. With `mach`
//! the rows are blocks of one Mach number each, Mach strictly increasing from block to block,
//! every block with the same alpha breakpoints; lookups are bilinear and clamped at the ends
//! of both axes (the JSBSim convention). The report's program had no Mach term, so a table
//! without `mach` is the default reading.
//!
//! C_D and C_L follow from the report's Figure 2 conversion, C_N = C_D sin a + C_L cos a,
//! C_T = C_D cos a - C_L sin a.

use crate::error::InputError;
use crate::files::CsvFile;
use crate::table::{Table1D, Table2D, TableError};
use crate::units::RAD_PER_DEG;
use std::path::Path;

/// Coefficients as read, before scaling: one row per (Mach, alpha) point.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroData {
    /// Angle of attack of each row (deg).
    pub alpha_deg: Vec<f64>,
    /// Mach number of each row, when the table has a `mach` column.
    pub mach: Option<Vec<f64>>,
    /// C_T of each row.
    pub ct: Vec<f64>,
    /// C_N of each row.
    pub cn: Vec<f64>,
    /// C_m of each row, when the table has a `cm` column.
    pub cm: Option<Vec<f64>>,
}

/// Largest |coefficient| accepted: a parachute's are of order 1, so a larger value is a
/// typing error (a percentage, a missing decimal point).
pub const MAX_COEFFICIENT: f64 = 10.0;

impl AeroData {
    /// Reads and parses the aerodynamic table CSV at `path`.
    pub fn read(path: &Path) -> Result<AeroData, InputError> {
        AeroData::from_csv(path, &crate::files::read_input(path)?)
    }

    /// Parses an aerodynamic table CSV (`text` is the file at `path`).
    pub fn from_csv(path: &Path, text: &str) -> Result<AeroData, InputError> {
        let csv = CsvFile::parse(path, text)?;
        let index = csv.require(&["alpha_deg", "ct", "cn"], &["cm", "mach"])?;
        let optional = |name: &str| -> Result<Option<Vec<f64>>, InputError> {
            csv.column(name).map(|i| csv.numbers(i, name)).transpose()
        };
        Ok(AeroData {
            alpha_deg: csv.numbers(index[0], "alpha_deg")?,
            ct: csv.numbers(index[1], "ct")?,
            cn: csv.numbers(index[2], "cn")?,
            cm: optional("cm")?,
            mach: optional("mach")?,
        })
    }

    /// Every problem with the table's numbers and shape, each prefixed by `origin` (the key
    /// or file it came from), in the file's degrees and rows.
    pub fn problems(&self, origin: &str) -> Vec<String> {
        let mut problems = Vec::new();
        let alpha = &self.alpha_deg;
        if let Some(bad) = alpha.iter().find(|v| !(0.0..=180.0).contains(*v)) {
            problems.push(format!(
                "{origin}: alpha_deg must lie in [0, 180] deg, found {bad}"
            ));
        }
        let mut columns = vec![("ct", &self.ct), ("cn", &self.cn)];
        if let Some(cm) = &self.cm {
            columns.push(("cm", cm));
        }
        for (name, values) in &columns {
            if values.len() != alpha.len() {
                problems.push(format!(
                    "{origin}: alpha_deg and {name} differ in length ({} and {} values)",
                    alpha.len(),
                    values.len()
                ));
            }
            if let Some(bad) = values
                .iter()
                .find(|v| !(v.is_finite() && v.abs() <= MAX_COEFFICIENT))
            {
                problems.push(format!(
                    "{origin}: {name} values must be finite with |value| <= {MAX_COEFFICIENT}, found {bad}"
                ));
            }
        }
        match &self.mach {
            None => problems.extend(increasing_alpha(alpha, 0, origin)),
            Some(mach) => problems.extend(self.grid_problems(mach, origin)),
        }
        problems
    }

    /// The shape of a Mach table: blocks of one Mach each, increasing, same alphas.
    fn grid_problems(&self, mach: &[f64], origin: &str) -> Vec<String> {
        if let Some(bad) = mach.iter().find(|m| !(m.is_finite() && **m >= 0.0)) {
            return vec![format!(
                "{origin}: mach must be a finite number >= 0, found {bad}"
            )];
        }
        let blocks = mach_blocks(mach);
        // Interleaved rows (mach 0.5, 1.0, 0.5, 1.0, ...) make one-row blocks: say so, not
        // that the table has too few rows.
        for (j, b) in blocks.iter().enumerate() {
            if let Some(a) = blocks[..j].iter().find(|a| mach[a.start] == mach[b.start]) {
                return vec![format!(
                    "{origin}: mach {} appears in two separate blocks (rows {} and {}); list the rows of one Mach number together, a block per Mach, Mach increasing from block to block",
                    mach[b.start],
                    a.start + 2,
                    b.start + 2
                )];
            }
        }
        if let Some(b) = blocks.iter().find(|b| b.len() < 2) {
            return vec![format!(
                "{origin}: the block of mach {} (row {}) has {} row; every mach block needs at least 2 rows of alpha_deg, ct, cn",
                mach[b.start],
                b.start + 2,
                b.len()
            )];
        }
        let first = &self.alpha_deg[blocks[0].clone()];
        let mut problems = increasing_alpha(first, blocks[0].start, origin);
        for pair in blocks.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if !(mach[b.start] > mach[a.start]) {
                problems.push(format!(
                    "{origin}: mach must increase from block to block; row {} (mach {}) follows mach {}",
                    b.start + 2,
                    mach[b.start],
                    mach[a.start]
                ));
            }
            if self.alpha_deg[b.clone()] != *first {
                problems.push(format!(
                    "{origin}: every mach block needs the same alpha_deg breakpoints as the first (mach {}); the block of mach {} starting at row {} differs",
                    mach[0],
                    mach[b.start],
                    b.start + 2
                ));
            }
        }
        problems
    }
}

/// Consecutive row ranges of equal Mach.
fn mach_blocks(mach: &[f64]) -> Vec<std::ops::Range<usize>> {
    let mut blocks = Vec::new();
    let mut start = 0;
    for i in 1..=mach.len() {
        if i == mach.len() || mach[i] != mach[start] {
            blocks.push(start..i);
            start = i;
        }
    }
    blocks
}

/// At least two rows and strictly increasing alpha; rows are numbered as in the file
/// (header = row 1), `offset` rows into it.
fn increasing_alpha(alpha: &[f64], offset: usize, origin: &str) -> Vec<String> {
    if alpha.len() < 2 {
        return vec![format!(
            "{origin}: expected at least 2 rows of alpha_deg, ct, cn, found {}",
            alpha.len()
        )];
    }
    match alpha.windows(2).position(|w| !(w[1] > w[0])) {
        Some(i) => vec![format!(
            "{origin}: alpha_deg must increase strictly down the table; row {} ({} deg) does not exceed row {} ({} deg)",
            offset + i + 2,
            alpha[i + 1],
            offset + i + 1,
            alpha[i]
        )],
        None => Vec::new(),
    }
}

/// One coefficient against alpha (radians), and optionally Mach.
#[derive(Debug, Clone, PartialEq)]
pub enum Coefficient {
    /// c(alpha).
    Alpha(Table1D),
    /// c(alpha, Mach).
    AlphaMach(Table2D),
}

impl Coefficient {
    /// The coefficient at `alpha_rad` and Mach number `mach`.
    #[inline]
    pub fn eval(&self, alpha_rad: f64, mach: f64) -> f64 {
        match self {
            Coefficient::Alpha(t) => t.eval(alpha_rad),
            Coefficient::AlphaMach(t) => t.eval(alpha_rad, mach),
        }
    }
}

/// The runtime tables (alpha in radians), with the file's multipliers applied.
#[derive(Debug, Clone, PartialEq)]
pub struct AeroTables {
    /// C_T.
    pub ct: Coefficient,
    /// C_N.
    pub cn: Coefficient,
    /// C_m of its own, when the table gives one.
    pub cm: Option<Coefficient>,
    /// Multiplier on C_m: on the `cm` table when there is one, else on C_N (the thin-shell
    /// reading C_m = C_N, the normal force acting at the centre of pressure).
    pub moment_scale: f64,
    /// Whether any coefficient depends on Mach (the run then needs the speed of sound).
    pub mach_dependent: bool,
}

impl AeroTables {
    /// Builds the tables from `data` with the multipliers of C_T, C_N and C_m; `data` must
    /// have passed [`AeroData::problems`].
    pub fn build(
        data: &AeroData,
        ct_scale: f64,
        cn_scale: f64,
        cm_scale: f64,
    ) -> Result<AeroTables, TableError> {
        let scaled = |v: &[f64], k: f64| v.iter().map(|x| x * k).collect::<Vec<f64>>();
        let alpha_rad: Vec<f64> = data.alpha_deg.iter().map(|d| d * RAD_PER_DEG).collect();
        let make = |values: Vec<f64>| -> Result<Coefficient, TableError> {
            match &data.mach {
                None => Table1D::new(alpha_rad.clone(), values).map(Coefficient::Alpha),
                Some(mach) => {
                    let blocks = mach_blocks(mach);
                    let alphas = alpha_rad[blocks[0].clone()].to_vec();
                    let machs = blocks.iter().map(|b| mach[b.start]).collect();
                    Table2D::new(alphas, machs, values).map(Coefficient::AlphaMach)
                }
            }
        };
        Ok(AeroTables {
            ct: make(scaled(&data.ct, ct_scale))?,
            cn: make(scaled(&data.cn, cn_scale))?,
            cm: data.cm.as_ref().map(|cm| make(cm.clone())).transpose()?,
            moment_scale: cm_scale,
            mach_dependent: data.mach.is_some(),
        })
    }

    /// (C_T, C_N) at angle of attack `alpha_rad` and Mach number `mach`.
    #[inline]
    pub fn coefficients(&self, alpha_rad: f64, mach: f64) -> (f64, f64) {
        (self.ct.eval(alpha_rad, mach), self.cn.eval(alpha_rad, mach))
    }

    /// The moment coefficient C_m of eq. 8, given C_N at the same point.
    #[inline]
    pub fn moment_coefficient(&self, alpha_rad: f64, mach: f64, cn: f64) -> f64 {
        match &self.cm {
            Some(cm) => self.moment_scale * cm.eval(alpha_rad, mach),
            None => self.moment_scale * cn,
        }
    }

    /// Drag and lift coefficients (C_D, C_L) at `alpha_rad` (Figure 2's conversion, inverted).
    pub fn drag_lift(&self, alpha_rad: f64, mach: f64) -> (f64, f64) {
        let (ct, cn) = self.coefficients(alpha_rad, mach);
        let (s, c) = alpha_rad.sin_cos();
        (cn * s + ct * c, cn * c - ct * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tables(data: &AeroData) -> AeroTables {
        assert!(data.problems("t").is_empty(), "{:?}", data.problems("t"));
        AeroTables::build(data, 1.0, 1.0, 1.0).unwrap()
    }

    #[test]
    fn drag_lift_inverts_the_reports_conversion() {
        // Figure 2a/2b: C_N = C_D sin a + C_L cos a, C_T = C_D cos a - C_L sin a.
        let t = tables(&AeroData {
            alpha_deg: vec![0.0, 60.0],
            mach: None,
            ct: vec![1.2, 1.2],
            cn: vec![0.3, 0.3],
            cm: None,
        });
        let a: f64 = 0.4;
        let (cd, cl) = t.drag_lift(a, 0.5);
        let cn = cd * a.sin() + cl * a.cos();
        let ct = cd * a.cos() - cl * a.sin();
        assert!((cn - 0.3).abs() < 1e-14 && (ct - 1.2).abs() < 1e-14);
    }

    #[test]
    fn a_moment_table_of_its_own_replaces_the_normal_force_reading() {
        let mut data = AeroData {
            alpha_deg: vec![0.0, 90.0],
            mach: None,
            ct: vec![1.0, 0.0],
            cn: vec![0.0, 0.6],
            cm: None,
        };
        let a = 45.0 * RAD_PER_DEG;
        let t = AeroTables::build(&data, 1.0, 2.0, 0.5).unwrap();
        let (_, cn) = t.coefficients(a, 0.0);
        assert!((cn - 0.6).abs() < 1e-12); // 0.3 at 45 deg, times cn_scale 2
        assert!((t.moment_coefficient(a, 0.0, cn) - 0.3).abs() < 1e-12);
        data.cm = Some(vec![0.1, -0.1]);
        let t = AeroTables::build(&data, 1.0, 2.0, 0.5).unwrap();
        assert!(t.moment_coefficient(a, 0.0, cn).abs() < 1e-12);
        let at0 = t.moment_coefficient(0.0, 0.0, 0.0);
        assert!((at0 - 0.05).abs() < 1e-12, "{at0}");
    }

    #[test]
    fn a_mach_table_is_bilinear_and_clamped() {
        let data = AeroData {
            alpha_deg: vec![0.0, 90.0, 0.0, 90.0],
            mach: Some(vec![0.5, 0.5, 1.5, 1.5]),
            ct: vec![1.4, 0.0, 0.7, 0.0],
            cn: vec![0.0, 0.6, 0.0, 0.3],
            cm: None,
        };
        let t = tables(&data);
        assert!(t.mach_dependent);
        assert!((t.coefficients(0.0, 1.0).0 - 1.05).abs() < 1e-12);
        assert!((t.coefficients(0.0, 0.1).0 - 1.4).abs() < 1e-12);
        assert!((t.coefficients(0.0, 3.0).0 - 0.7).abs() < 1e-12);
        let half = 45.0 * RAD_PER_DEG;
        assert!((t.coefficients(half, 1.0).1 - 0.225).abs() < 1e-12);
    }

    #[test]
    fn badly_shaped_mach_tables_are_named() {
        let data = AeroData {
            alpha_deg: vec![0.0, 90.0, 0.0, 80.0],
            mach: Some(vec![0.5, 0.5, 0.4, 0.4]),
            ct: vec![1.0; 4],
            cn: vec![0.0; 4],
            cm: None,
        };
        let p = data.problems("f.csv").join("\n");
        assert!(p.contains("mach must increase"), "{p}");
        assert!(p.contains("same alpha_deg breakpoints"), "{p}");
    }

    /// Rows of two Mach numbers interleaved made one-row blocks, reported as "found 1" row
    /// of a table of four.
    #[test]
    fn interleaved_mach_rows_are_named_as_such() {
        let interleaved = |mach: Vec<f64>, alpha: Vec<f64>| AeroData {
            ct: vec![1.0; mach.len()],
            cn: vec![0.0; mach.len()],
            alpha_deg: alpha,
            mach: Some(mach),
            cm: None,
        };
        for (mach, alpha, rows) in [
            (
                vec![0.5, 1.0, 0.5, 1.0],
                vec![0.0, 0.0, 90.0, 90.0],
                "rows 2 and 4",
            ),
            (
                vec![0.5, 0.5, 1.0, 1.0, 0.5, 0.5],
                vec![0.0, 90.0, 0.0, 90.0, 0.0, 90.0],
                "rows 2 and 6",
            ),
            (vec![1.0, 0.5, 1.0], vec![0.0, 0.0, 90.0], "rows 2 and 4"),
        ] {
            let p = interleaved(mach, alpha).problems("f.csv").join("\n");
            assert!(p.contains("appears in two separate blocks"), "{p}");
            assert!(p.contains(rows), "{p}");
            assert!(!p.contains("found 1"), "{p}");
        }
        // A block of one row in a table that is not interleaved: that block is named.
        let p = interleaved(vec![0.5, 0.5, 1.0], vec![0.0, 90.0, 0.0])
            .problems("f.csv")
            .join("\n");
        assert!(p.contains("the block of mach 1 (row 4) has 1 row"), "{p}");
    }

    /// Every CSV column the table does not read is refused, with the nearest valid name:
    /// a misspelt moment column ran as if there were none.
    #[test]
    fn unknown_and_duplicate_columns_are_refused() {
        let path = Path::new("t.csv");
        for (header, named, nearest) in [
            ("alpha_deg,ct,cn,C_m", "\"C_m\" (column 4)", Some("cm")),
            ("alpha_deg,ct,cn,CM", "\"CM\" (column 4)", Some("cm")),
            ("alpha_deg,ct,cn,cmm", "\"cmm\" (column 4)", Some("cm")),
            ("Mach,alpha_deg,ct,cn", "\"Mach\" (column 1)", Some("mach")),
            ("alpha_deg,ct,cn,", "column 4 has no name", None),
        ] {
            let text = format!("# a table\n{header}\n0,1.3,0,0\n90,0,0.5,0\n");
            let e = AeroData::from_csv(path, &text).unwrap_err().to_string();
            assert!(e.starts_with("t.csv: line 2: "), "{e}");
            assert!(e.contains(named), "{e}");
            match nearest {
                Some(n) => assert!(
                    e.contains(&format!("the nearest valid name is {n:?}")),
                    "{e}"
                ),
                None => assert!(!e.contains("nearest"), "{e}"),
            }
            assert!(
                e.contains("expected columns alpha_deg, ct, cn (and optionally cm, mach)"),
                "{e}"
            );
        }
        let e = AeroData::from_csv(path, "alpha_deg,ct,cn,ct\n0,1,0,2\n90,0,1,0\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(
                "t.csv: line 1: column \"ct\" appears twice in the header (columns 2 and 4)"
            ),
            "{e}"
        );
    }
}
