//! Which runs the page shows and whose trajectories it holds, when it cannot hold them all:
//! a seeded order of the runs, the same for the same study whatever the table's layout.
//!
//! Each run's rank is a hash of the study seed and its run_id (SplitMix64's finaliser, written
//! out here because the order must never change with a library's version: it decides which
//! runs a page shows). The first [`super::MAX_PAGE_RUNS`] runs of that order are the page's
//! sample, a uniform one; the first runs of the same order among those shown hold their
//! trajectories. A run's place does not depend on the other runs, so a bigger study's sample
//! contains the smaller one's runs that it shares.

/// The rank of `run_id` in the seeded order of a study with seed `seed`.
pub fn rank(seed: u64, run_id: u64) -> u64 {
    // SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
    // OOPSLA 2014): a bijection of 64-bit integers whose outputs pass BigCrush.
    let mut z = seed
        .wrapping_add(run_id.wrapping_mul(0x9e37_79b9_7f4a_7c15))
        .wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Indices into `run_ids` in the seeded order (ties, impossible for distinct run_ids, broken by run_id).
pub fn seeded_order(seed: u64, run_ids: &[u64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..run_ids.len()).collect();
    order.sort_by_key(|&i| (rank(seed, run_ids[i]), run_ids[i]));
    order
}

/// The rows the page shows: all of them up to `max`, else the first `max` of the seeded
/// order; in table order either way.
pub fn shown_rows(seed: u64, run_ids: &[u64], max: usize) -> Vec<usize> {
    if run_ids.len() <= max {
        return (0..run_ids.len()).collect();
    }
    let mut rows = seeded_order(seed, run_ids);
    rows.truncate(max);
    rows.sort_unstable();
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sample_is_fixed_by_the_seed_and_uniform() {
        let ids: Vec<u64> = (0..50_000).collect();
        let a = shown_rows(7, &ids, 10_000);
        assert_eq!(a, shown_rows(7, &ids, 10_000), "same seed, same sample");
        assert_ne!(
            a,
            shown_rows(8, &ids, 10_000),
            "another seed, another sample"
        );
        assert_eq!(a.len(), 10_000);
        assert!(a.windows(2).all(|w| w[0] < w[1]), "in table order");
        // Uniform: each fifth of the table holds a fifth of the sample, within 4 standard
        // deviations of the binomial (n = 10,000, p = 0.2: sd = 40).
        for fifth in 0..5 {
            let inside = a.iter().filter(|&&i| i / 10_000 == fifth).count() as f64;
            assert!((inside - 2_000.0).abs() < 160.0, "fifth {fifth}: {inside}");
        }
        // A smaller study's runs keep their places: the sample of the first 20,000 runs
        // is the part of a 40,000-run order that falls below 20,000.
        let order_small = seeded_order(7, &ids[..20_000]);
        let order_big: Vec<usize> = seeded_order(7, &ids[..40_000])
            .into_iter()
            .filter(|&i| i < 20_000)
            .collect();
        assert_eq!(order_small, order_big);
    }

    #[test]
    fn small_studies_are_shown_whole() {
        let ids: Vec<u64> = (0..300).collect();
        assert_eq!(shown_rows(1, &ids, 10_000), (0..300).collect::<Vec<_>>());
    }
}
