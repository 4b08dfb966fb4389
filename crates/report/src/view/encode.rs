//! How the page's numbers travel inside its HTML: compact, and exact where exactness matters.
//!
//! - **Run values** (parameters and metrics) are the table's own doubles, little-endian, in
//!   base64 (10.7 characters a value; the JSON text of a random double takes 18 to 24): the page
//!   compares a brushed range with exactly the values `runs.parquet` holds, so the polars
//!   filter it prints selects exactly the runs it shows. Null is NaN.
//! - **Trajectories** are only drawn, so each column of a run is quantized to 12 bits
//!   between its own minimum and maximum (a step of 1/4094 of its range: 0.02 % of the
//!   plot's height) and two values are packed into three bytes, so a sample of eight
//!   columns costs 16 characters. Code 4095 is NaN.
//! - **JSON inside `<script>`**: `<` is written `\u003c`, so no string can close the element.

use base64::engine::general_purpose::STANDARD;
use base64::Engine;

/// The largest code of a quantized value; [`NAN_CODE`] marks NaN.
pub const TOP_CODE: u16 = 4094;
/// The code of a NaN sample.
pub const NAN_CODE: u16 = 4095;

/// Base64 of the values as little-endian doubles, null (and only null) as NaN.
pub fn f64_column(values: &[Option<f64>]) -> String {
    let mut bytes = Vec::with_capacity(values.len() * 8);
    for v in values {
        bytes.extend_from_slice(&v.unwrap_or(f64::NAN).to_le_bytes());
    }
    STANDARD.encode(bytes)
}

/// The smallest and largest finite value (None when there is none).
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |range, v| match range {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// The 12-bit code of `v` on [lo, hi]: 0 at lo, [`TOP_CODE`] at hi, [`NAN_CODE`] for a
/// non-finite value; every value of a constant column is 0.
pub fn quantize(v: f64, lo: f64, hi: f64) -> u16 {
    if !v.is_finite() {
        return NAN_CODE;
    }
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return 0;
    }
    let code = ((v - lo) / span * f64::from(TOP_CODE)).round();
    code.clamp(0.0, f64::from(TOP_CODE)) as u16
}

/// Base64 of 12-bit codes, two to three bytes (an odd count padded with [`NAN_CODE`]).
pub fn pack_12(codes: &[u16]) -> String {
    let mut bytes = Vec::with_capacity(codes.len().div_ceil(2) * 3);
    for pair in codes.chunks(2) {
        let a = pair[0] & 0xfff;
        let b = pair.get(1).copied().unwrap_or(NAN_CODE) & 0xfff;
        bytes.push((a >> 4) as u8);
        bytes.push((((a & 0xf) << 4) | (b >> 8)) as u8);
        bytes.push((b & 0xff) as u8);
    }
    STANDARD.encode(bytes)
}

/// `value` as JSON that can sit inside a `<script>` element.
pub fn script_json<T: serde::Serialize>(value: &T) -> serde_json::Result<String> {
    Ok(serde_json::to_string(value)?.replace('<', "\\u003c"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The page's decoder of [`pack_12`], written again here.
    fn unpack_12(text: &str, n: usize) -> Vec<u16> {
        let bytes = STANDARD.decode(text).unwrap();
        let mut out = Vec::new();
        for t in bytes.chunks(3) {
            out.push((u16::from(t[0]) << 4) | (u16::from(t[1]) >> 4));
            out.push((u16::from(t[1] & 0xf) << 8) | u16::from(t[2]));
        }
        out.truncate(n);
        out
    }

    #[test]
    fn run_values_travel_exactly() {
        let values = [
            Some(0.1),
            None,
            Some(-1.0e-300),
            Some(7.123456789012345),
            Some(f64::MAX),
        ];
        let bytes = STANDARD.decode(f64_column(&values)).unwrap();
        let back: Vec<f64> = bytes
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        for (v, b) in values.iter().zip(&back) {
            match v {
                Some(v) => assert_eq!(v.to_bits(), b.to_bits()),
                None => assert!(b.is_nan()),
            }
        }
    }

    #[test]
    fn quantized_samples_are_within_half_a_step() {
        let (lo, hi) = (-412.5, 1_873.25);
        let step = (hi - lo) / f64::from(TOP_CODE);
        let values: Vec<f64> = (0..=1000)
            .map(|i| lo + (hi - lo) * f64::from(i) / 1000.0)
            .collect();
        let mut codes: Vec<u16> = values.iter().map(|v| quantize(*v, lo, hi)).collect();
        codes.push(quantize(f64::NAN, lo, hi));
        let back = unpack_12(&pack_12(&codes), codes.len());
        assert_eq!(back, codes);
        assert_eq!(back[0], 0);
        assert_eq!(back[1000], TOP_CODE);
        assert_eq!(back[1001], NAN_CODE);
        for (v, c) in values.iter().zip(&back) {
            let decoded = lo + f64::from(*c) / f64::from(TOP_CODE) * (hi - lo);
            assert!((decoded - v).abs() <= 0.5 * step + 1e-9, "{v} -> {decoded}");
        }
        // A constant column is all zeros; an odd count still round-trips.
        assert_eq!(unpack_12(&pack_12(&[0, 5, 4094]), 3), [0, 5, 4094]);
        assert_eq!(quantize(3.0, 3.0, 3.0), 0);
    }

    #[test]
    fn json_cannot_close_its_script_element() {
        let text = script_json(&vec!["</script><script>alert(1)</script>"]).unwrap();
        assert!(!text.contains('<'), "{text}");
        let back: Vec<String> = serde_json::from_str(&text).unwrap();
        assert_eq!(back[0], "</script><script>alert(1)</script>");
    }

    #[test]
    fn ranges_ignore_what_is_not_finite() {
        assert_eq!(
            finite_range([f64::NAN, 2.0, -1.0, f64::INFINITY]),
            Some((-1.0, 2.0))
        );
        assert_eq!(finite_range([f64::NAN]), None);
    }
}
