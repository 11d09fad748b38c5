//! Small deterministic random numbers for the search: SplitMix64 and a Latin-hypercube sampler.
//!
//! SplitMix64 is the generator of Steele, Lea and Flood, "Fast splittable pseudorandom number
//! generators" (OOPSLA 2014), in the form of S. Vigna's public-domain reference `splitmix64.c`:
//! `state += 0x9E3779B97F4A7C15; z = state; z = (z ^ z>>30) * 0xBF58476D1CE4E5B9;
//! z = (z ^ z>>27) * 0x94D049BB133111EB; return z ^ z>>31`.
//! It is used because argmin's particle swarm can only be seeded with a `rand` generator, and
//! `rand` is not a dependency of this crate; every random choice of the search is drawn here.

/// SplitMix64 pseudo-random generator (64-bit state).
#[derive(Debug, Clone)]
pub(crate) struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose whole stream is fixed by `seed`.
    pub(crate) fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// Next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform integer in 0..n (n > 0), by the multiply-high method (bias below 2^-64 * n).
    pub(crate) fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }
}

/// Latin-hypercube sample of `n` points in the unit cube [0, 1)^dims: on every axis each of the
/// `n` strata [k/n, (k+1)/n) holds exactly one point (random position inside the stratum), so the
/// sample is also an `n`-point stratified scan along every single axis.
pub(crate) fn latin_hypercube(n: usize, dims: usize, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
    let mut points = vec![vec![0.0; dims]; n];
    for axis in 0..dims {
        // Fisher–Yates shuffle of the strata.
        let mut strata: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = rng.below(i + 1);
            strata.swap(i, j);
        }
        for (point, &stratum) in points.iter_mut().zip(&strata) {
            point[axis] = (stratum as f64 + rng.next_f64()) / n as f64;
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_reference_stream() {
        // Expected values: output of Vigna's reference splitmix64.c with the state initialised
        // to 0 (the first three outputs, as also used by the xoshiro authors to seed from 0).
        let mut rng = SplitMix64::new(0);
        assert_eq!(rng.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(rng.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(rng.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn unit_floats_and_integers_stay_in_range() {
        let mut rng = SplitMix64::new(42);
        for _ in 0..10_000 {
            let u = rng.next_f64();
            assert!((0.0..1.0).contains(&u));
            assert!(rng.below(7) < 7);
        }
    }

    #[test]
    fn latin_hypercube_has_one_point_per_stratum_on_every_axis() {
        // Definition of a Latin hypercube: the projection on each axis hits each stratum once.
        let mut rng = SplitMix64::new(7);
        let n = 13;
        let pts = latin_hypercube(n, 3, &mut rng);
        assert_eq!(pts.len(), n);
        for axis in 0..3 {
            let mut hit = vec![0usize; n];
            for p in &pts {
                assert!((0.0..1.0).contains(&p[axis]));
                hit[(p[axis] * n as f64).floor() as usize] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "axis {axis}: {hit:?}");
        }
    }
}
