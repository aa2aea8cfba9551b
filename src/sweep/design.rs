//! The design of experiments: which value every parameter takes in run i.
//!
//! - **Grid**: every combination of the parameters' values, in the order of
//!   nested loops over the parameters as the file lists them: the first
//!   parameter varies slowest, the last fastest. Run i is the mixed-radix
//!   number whose last digit indexes the last parameter.
//! - **Latin hypercube**: `samples` runs; each parameter's range is cut into
//!   `samples` equal strata (in log space under `spacing = "log"`), and each
//!   stratum holds exactly one run. Which run lands in which stratum is a
//!   pseudo-random permutation per parameter, where in the stratum a
//!   pseudo-random offset, both drawn from `seed` alone.
//!
//! Both are computed from the run index on demand: nothing grows with the
//! number of runs (a shard or a resumed sweep asks for its runs only). The
//! permutation is a keyed Feistel network on the next power of four above
//! `samples`, walked until it lands below `samples` (a bijection of
//! `0..samples`, so the strata are hit exactly once by construction).
//!
//! **Why it is written here**: a sampling crate draws a whole design at
//! once from its random-number generator; a sweep needs run i's values alone
//! from `(seed, i)`, the same on every machine, version of a dependency and
//! shard, for resumed and sharded sweeps to agree. The keyed permutation
//! above gives that in a few lines, with no random-number crate.

/// How a range's values are spaced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spacing {
    /// Evenly spaced.
    Linear,
    /// Evenly in log space (both ends > 0).
    Log,
}

impl Spacing {
    /// The spacing's name as written in the sweep file: `linear` or `log`.
    pub fn name(self) -> &'static str {
        match self {
            Spacing::Linear => "linear",
            Spacing::Log => "log",
        }
    }

    /// The value at the fraction `u` ∈ \[0, 1\] of the way from `from` to `to`.
    pub fn at(self, from: f64, to: f64, u: f64) -> f64 {
        let v = match self {
            Spacing::Linear => from + (to - from) * u,
            Spacing::Log => (from.ln() + (to.ln() - from.ln()) * u).exp(),
        };
        // round-off must not leave the range
        v.clamp(from.min(to), from.max(to))
    }
}

/// `x` rounded to 15 significant digits: a grid's interior values are the
/// decimals a reader expects (0.05, not the 0.05000000000000002 that
/// −0.1 + 0.75·0.2 gives), moved by at most 5e-16 of their size.
fn decimal(x: f64) -> f64 {
    format!("{x:.14e}").parse().unwrap_or(x)
}

/// `steps` values from `from` to `to` inclusive, both ends exact, the
/// others rounded to 15 significant digits.
pub fn range_values(from: f64, to: f64, steps: u64, spacing: Spacing) -> Vec<f64> {
    if steps == 1 {
        return vec![from];
    }
    let last = steps - 1;
    (0..steps)
        .map(|j| match j {
            0 => from,
            j if j == last => to,
            j => decimal(spacing.at(from, to, j as f64 / last as f64)),
        })
        .collect()
}

/// One parameter's range under a Latin hypercube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The range's first value.
    pub from: f64,
    /// The range's last value.
    pub to: f64,
    /// How the values between are spaced.
    pub spacing: Spacing,
}

/// Which values the runs take.
#[derive(Clone, Debug, PartialEq)]
pub enum Design {
    /// Per parameter, its values; every combination runs.
    Grid {
        /// Per parameter, its values in run order.
        values: Vec<Vec<f64>>,
    },
    /// Latin hypercube sampling: `samples` runs over the ranges, drawn
    /// reproducibly from `seed`.
    LatinHypercube {
        /// The number of runs.
        samples: u64,
        /// The random generator's seed.
        seed: u64,
        /// Per parameter, the range it is sampled in.
        ranges: Vec<Range>,
    },
}

impl Design {
    /// The number of runs (the product of the value counts for a grid; the
    /// caller bounds it, see `file.rs`).
    pub fn len(&self) -> u64 {
        match self {
            Design::Grid { values } => values.iter().map(|v| v.len() as u64).product(),
            Design::LatinHypercube { samples, .. } => *samples,
        }
    }

    /// Whether the design holds no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of parameters the design varies.
    pub fn parameters(&self) -> usize {
        match self {
            Design::Grid { values } => values.len(),
            Design::LatinHypercube { ranges, .. } => ranges.len(),
        }
    }

    /// The name used in files: `grid` or `latin_hypercube`.
    pub fn name(&self) -> &'static str {
        match self {
            Design::Grid { .. } => "grid",
            Design::LatinHypercube { .. } => "latin_hypercube",
        }
    }

    /// The parameters' values in run `index` (< [`len`](Self::len)).
    pub fn point(&self, index: u64) -> Vec<f64> {
        match self {
            Design::Grid { values } => {
                let mut rest = index;
                let mut point = vec![0.0; values.len()];
                for (p, vs) in values.iter().enumerate().rev() {
                    let n = vs.len() as u64;
                    point[p] = vs[(rest % n) as usize];
                    rest /= n;
                }
                point
            }
            Design::LatinHypercube {
                samples,
                seed,
                ranges,
            } => ranges
                .iter()
                .enumerate()
                .map(|(p, r)| {
                    r.spacing
                        .at(r.from, r.to, lhs_unit(*samples, *seed, p, index))
                })
                .collect(),
        }
    }
}

/// SplitMix64's output function: a bijective 64-bit mixer.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A key per (seed, parameter, purpose), so parameters draw independently.
fn key(seed: u64, parameter: usize, purpose: u64) -> u64 {
    mix(mix(mix(seed) ^ parameter as u64) ^ purpose)
}

const PERMUTATION: u64 = 1;
const OFFSET: u64 = 2;
/// Feistel rounds: 6 balanced rounds mix well beyond the 4 that make a
/// pseudo-random permutation in theory.
const ROUNDS: u64 = 6;

/// A pseudo-random bijection of `0..n`, keyed by `key`: a balanced Feistel
/// network on 2^(2h) ≥ n, applied again until the value falls below n
/// (cycle walking keeps it a bijection of `0..n`).
pub fn permute(n: u64, key: u64, x: u64) -> u64 {
    debug_assert!(x < n);
    if n <= 1 {
        return 0;
    }
    let bits = 64 - (n - 1).leading_zeros() as u64; // n − 1 fits in `bits`
    let half = bits.div_ceil(2).max(1);
    let mask = (1u64 << half) - 1;
    let mut v = x;
    loop {
        let (mut l, mut r) = (v >> half, v & mask);
        for round in 0..ROUNDS {
            let f = mix(r ^ mix(key ^ round)) & mask;
            (l, r) = (r, l ^ f);
        }
        v = (l << half) | r;
        if v < n {
            return v;
        }
    }
}

/// Where run `index` sits in parameter `p`'s unit interval: stratum
/// π_p(index) of `samples`, at a pseudo-random offset inside it; in
/// \[0, 1).
pub fn lhs_unit(samples: u64, seed: u64, p: usize, index: u64) -> f64 {
    let stratum = permute(samples, key(seed, p, PERMUTATION), index);
    let offset = (mix(key(seed, p, OFFSET) ^ index) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    ((stratum as f64 + offset) / samples as f64).min(1.0 - f64::EPSILON / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_runs_in_nested_loop_order_last_parameter_fastest() {
        let d = Design::Grid {
            values: vec![vec![1.0, 2.0], vec![10.0, 20.0, 30.0]],
        };
        assert_eq!(d.len(), 6);
        let points: Vec<Vec<f64>> = (0..6).map(|i| d.point(i)).collect();
        assert_eq!(
            points,
            vec![
                vec![1.0, 10.0],
                vec![1.0, 20.0],
                vec![1.0, 30.0],
                vec![2.0, 10.0],
                vec![2.0, 20.0],
                vec![2.0, 30.0],
            ]
        );
    }

    #[test]
    fn range_values_hit_both_ends_exactly() {
        assert_eq!(
            range_values(4.5, 6.5, 3, Spacing::Linear),
            vec![4.5, 5.5, 6.5]
        );
        let v = range_values(-0.1, 0.1, 5, Spacing::Linear);
        assert_eq!(
            v,
            vec![-0.1, -0.05, 0.0, 0.05, 0.1],
            "the decimals a reader expects"
        );
        let log = range_values(100.0, 10_000.0, 3, Spacing::Log);
        assert_eq!((log[0], log[2]), (100.0, 10_000.0));
        assert_eq!(log[1], 1000.0, "log midpoint");
    }

    #[test]
    fn permutation_is_a_bijection_for_every_size() {
        for n in [1u64, 2, 3, 5, 16, 17, 100, 1000, 4097] {
            let mut seen = vec![false; n as usize];
            for x in 0..n {
                let y = permute(n, 0xDEAD_BEEF, x);
                assert!(y < n, "n = {n}: {x} -> {y}");
                assert!(!seen[y as usize], "n = {n}: {y} hit twice");
                seen[y as usize] = true;
            }
        }
    }

    fn lhs(samples: u64, seed: u64) -> Design {
        Design::LatinHypercube {
            samples,
            seed,
            ranges: vec![
                Range {
                    from: 4.5,
                    to: 6.5,
                    spacing: Spacing::Linear,
                },
                Range {
                    from: 100.0,
                    to: 400.0,
                    spacing: Spacing::Log,
                },
                Range {
                    from: -0.1,
                    to: 0.1,
                    spacing: Spacing::Linear,
                },
            ],
        }
    }

    /// The stratum a value falls in, from the value alone.
    fn stratum(r: &Range, v: f64, n: u64) -> u64 {
        let u = match r.spacing {
            Spacing::Linear => (v - r.from) / (r.to - r.from),
            Spacing::Log => (v.ln() - r.from.ln()) / (r.to.ln() - r.from.ln()),
        };
        ((u * n as f64).floor() as u64).min(n - 1)
    }

    #[test]
    fn latin_hypercube_hits_every_stratum_of_every_parameter_exactly_once() {
        for (samples, seed) in [(1000u64, 0u64), (37, 5), (1, 0), (2, 9)] {
            let d = lhs(samples, seed);
            let Design::LatinHypercube { ranges, .. } = &d else {
                unreachable!()
            };
            for (p, r) in ranges.iter().enumerate() {
                let mut hits = vec![0u32; samples as usize];
                for i in 0..samples {
                    let v = d.point(i)[p];
                    assert!(
                        (r.from..=r.to).contains(&v),
                        "parameter {p}, run {i}: {v} outside [{}, {}]",
                        r.from,
                        r.to
                    );
                    hits[stratum(r, v, samples) as usize] += 1;
                }
                assert!(
                    hits.iter().all(|&h| h == 1),
                    "samples {samples}, seed {seed}, parameter {p}: strata hit {:?} times",
                    hits.iter().filter(|&&h| h != 1).count()
                );
            }
        }
    }

    #[test]
    fn latin_hypercube_depends_only_on_its_seed() {
        let (a, b, c) = (lhs(200, 7), lhs(200, 7), lhs(200, 8));
        let points = |d: &Design| (0..200).map(|i| d.point(i)).collect::<Vec<_>>();
        assert_eq!(points(&a), points(&b), "same seed, same design");
        let differ = points(&a)
            .iter()
            .zip(points(&c))
            .filter(|(x, y)| *x != y)
            .count();
        assert!(differ > 190, "another seed moves the runs: {differ} of 200");
        // regress: the values are pinned, so a change of the sampler (which
        // would change every seeded sweep's runs.csv) shows here
        let d = lhs(1000, 0);
        assert_eq!(
            d.point(0),
            vec![5.511781193214021, 137.4583958105029, -0.05535062045188235]
        );
        assert_eq!(
            d.point(999),
            vec![4.737047697375266, 117.99232916553592, 0.03487960066007653]
        );
    }

    #[test]
    fn latin_hypercube_parameters_are_not_correlated() {
        // independent permutations per parameter: the rank correlation of two
        // parameters over 2000 samples is within a few 1/√n of zero
        let d = lhs(2000, 3);
        let n = 2000.0;
        let (mut sxy, mut sx, mut sy, mut sxx, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in 0..2000 {
            let p = d.point(i);
            let (x, y) = (p[0], p[2]);
            sx += x;
            sy += y;
            sxy += x * y;
            sxx += x * x;
            syy += y * y;
        }
        let r = (sxy - sx * sy / n) / ((sxx - sx * sx / n) * (syy - sy * sy / n)).sqrt();
        assert!(r.abs() < 4.0 / n.sqrt(), "correlation {r}");
    }
}
