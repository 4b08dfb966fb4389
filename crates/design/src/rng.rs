//! The one seeded random generator behind every design and bootstrap in this crate.
//!
//! Reproducibility is a requirement: the same inputs and seed must give bit-identical designs on
//! any machine, thread count and (within semver) dependency version. So:
//!
//! * the generator is `rand_pcg::Pcg64` (O'Neill's PCG XSL-RR 128/64), whose output stream the
//!   Rand project documents as portable and tests against reference vectors, seeded through
//!   `SeedableRng::seed_from_u64`, which `rand_core` documents as value-stable;
//! * only the raw `next_u64` stream is used. Floats, bounded integers and shuffles are derived
//!   here by fixed formulas instead of `rand`'s `Distribution`s, whose exact algorithms may
//!   change in a minor `rand` release;
//! * every draw happens sequentially, in an order documented by each design;
//! * a design that must give run k without generating runs 0..k (Monte Carlo points, Morris
//!   trajectories, the Poisson bootstrap's weights) draws from a stream of its own, keyed by the
//!   study seed, a per-use domain constant and the index k ([`DesignRng::for_stream`]), so a
//!   shard computes its own runs only and nothing depends on the shard split.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Seeded generator with portable derived draws (see the module documentation).
pub struct DesignRng {
    inner: Pcg64,
}

/// SplitMix64's output function (Steele, Lea & Flood 2014, "Fast splittable pseudorandom
/// number generators", OOPSLA): a bijection on `u64` with full avalanche, used to derive seeds.
pub fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The seed of stream `index` in `domain` of a design seeded with `seed`.
///
/// For fixed `seed` and `domain` it is a bijection of `index` (`splitmix64` of a XOR with a
/// constant), so two indices never share a stream; the domain constant keeps the streams of
/// different uses (Monte Carlo points, Morris trajectories, bootstrap weights) apart.
pub fn stream_seed(seed: u64, domain: u64, index: u64) -> u64 {
    splitmix64(splitmix64(seed ^ domain) ^ index)
}

/// Domain of the Monte Carlo points: stream k gives the coordinates of run k.
pub const MONTE_CARLO_DOMAIN: u64 = 0x4D43_5F50_4F49_4E54; // "MC_POINT"
/// Domain of the Morris trajectories: stream t gives trajectory t.
pub const MORRIS_DOMAIN: u64 = 0x4D4F_5252_4953_5452; // "MORRISTR"
/// Domain of the Poisson bootstrap weights: stream b gives block b's weights.
pub const BOOTSTRAP_DOMAIN: u64 = 0x504F_4953_534F_4E57; // "POISSONW"

impl DesignRng {
    /// A generator whose whole stream is fixed by `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            inner: Pcg64::seed_from_u64(seed),
        }
    }

    /// The generator of stream `index` of `domain` (see [`stream_seed`]): the draws of run,
    /// trajectory or block `index` alone, whatever else is generated.
    pub fn for_stream(seed: u64, domain: u64, index: u64) -> Self {
        Self::new(stream_seed(seed, domain, index))
    }

    /// The next raw 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// A uniform float in [0, 1): the top 53 bits of one output times 2^-53, so every value is
    /// an exact multiple of 2^-53 and 1.0 can never occur (the usual "53-bit" conversion, e.g.
    /// Vigna's recommendation for xoshiro outputs).
    pub fn unit_f64(&mut self) -> f64 {
        const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
        (self.next_u64() >> 11) as f64 * SCALE
    }

    /// A fair coin: the top bit of one output.
    pub fn coin(&mut self) -> bool {
        self.next_u64() >> 63 == 1
    }

    /// A uniform integer in [0, bound), unbiased, by Lemire's multiply-and-reject method
    /// (D. Lemire, "Fast random integer generation in an interval", ACM TOMACS 29(1), 2019).
    /// `bound` must be at least 1; callers guarantee it.
    pub fn below(&mut self, bound: u64) -> u64 {
        debug_assert!(bound > 0, "below() needs a positive bound");
        let bound = bound.max(1);
        let mut product = u128::from(self.next_u64()) * u128::from(bound);
        let mut low = product as u64;
        if low < bound {
            // 2^64 mod bound: the number of low values that would bias the result.
            let threshold = bound.wrapping_neg() % bound;
            while low < threshold {
                product = u128::from(self.next_u64()) * u128::from(bound);
                low = product as u64;
            }
        }
        (product >> 64) as u64
    }

    /// A uniform index in [0, bound) for `usize` bounds (`bound >= 1`).
    pub fn below_usize(&mut self, bound: usize) -> usize {
        // usize is at most 64 bits on every supported target, so both casts are lossless.
        self.below(bound as u64) as usize
    }

    /// Uniform random permutation in place by the Fisher-Yates (Durstenfeld) shuffle, drawing
    /// one index per position from the last down to the second.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for last in (1..items.len()).rev() {
            let other = self.below_usize(last + 1);
            items.swap(last, other);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pins the generator stream: if `rand_pcg` or `rand_core` ever changed the values behind
    /// `Pcg64::seed_from_u64`, every stored design would silently change, so this must fail.
    /// The reference values were recorded from rand_pcg 0.10.3 / rand_core 0.10.1.
    #[test]
    fn stream_is_pinned() {
        let mut rng = DesignRng::new(42);
        let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
        assert_eq!(first, PINNED_SEED_42);
    }
    /// Pins the derived streams the same way: a change of `stream_seed` would move every
    /// Monte Carlo, Morris and bootstrap value of every study.
    #[test]
    fn derived_streams_are_pinned_and_distinct() {
        let first = |domain, index| DesignRng::for_stream(42, domain, index).next_u64();
        assert_eq!(
            [
                first(MONTE_CARLO_DOMAIN, 0),
                first(MONTE_CARLO_DOMAIN, 1),
                first(MORRIS_DOMAIN, 0),
                first(BOOTSTRAP_DOMAIN, 0),
            ],
            PINNED_STREAMS_SEED_42
        );
        let mut seen: Vec<u64> = (0..10_000)
            .map(|k| stream_seed(7, MONTE_CARLO_DOMAIN, k))
            .collect();
        seen.sort_unstable();
        seen.dedup();
        assert_eq!(seen.len(), 10_000);
        assert_eq!(
            splitmix64(0),
            0xE220_A839_7B1D_CDAF,
            "SplitMix64 reference output for 0"
        );
    }
    const PINNED_STREAMS_SEED_42: [u64; 4] = [
        2013139584533931083,
        209543802877525366,
        13394562605594161303,
        17800792165310485925,
    ];

    const PINNED_SEED_42: [u64; 3] = [
        4178418447715145737,
        4410739922618931473,
        14034899209665866285,
    ];

    #[test]
    fn unit_f64_is_in_half_open_interval() {
        let mut rng = DesignRng::new(7);
        for _ in 0..10_000 {
            let u = rng.unit_f64();
            assert!((0.0..1.0).contains(&u));
        }
    }

    #[test]
    fn below_is_in_range_and_hits_every_value() {
        let mut rng = DesignRng::new(3);
        let mut seen = [0usize; 7];
        for _ in 0..7_000 {
            let k = rng.below(7) as usize;
            assert!(k < 7);
            seen[k] += 1;
        }
        // Each value expected 1000 times; 800 is > 6 standard deviations (sd ~ 29) away.
        assert!(seen.iter().all(|&count| count > 800), "{seen:?}");
        assert_eq!(rng.below(1), 0);
    }

    #[test]
    fn shuffle_is_a_permutation() {
        let mut rng = DesignRng::new(11);
        let mut items: Vec<usize> = (0..100).collect();
        rng.shuffle(&mut items);
        assert_ne!(items, (0..100).collect::<Vec<_>>());
        items.sort_unstable();
        assert_eq!(items, (0..100).collect::<Vec<_>>());
    }
}
