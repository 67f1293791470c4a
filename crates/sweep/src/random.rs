//! The random numbers of `Random` axes.
//!
//! A seed must give the same samples on every machine and in every later
//! version of bondkit, or a sweep could not be resumed or sharded across
//! builds. So the generator is written here, not taken from a crate whose
//! streams may change between releases: SplitMix64 (Steele, Lea and Flood,
//! 2014), whose 64-bit outputs pass BigCrush, and Box–Muller for normal
//! samples.

use serde::{Deserialize, Serialize};

/// SplitMix64: a 64-bit state advanced by a constant, and mixed.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample of [0, 1): the top 53 bits as a fraction.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1_u64 << 53) as f64)
    }
}

/// The distribution a `Random` axis draws from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Distribution {
    /// Uniform on [low, high).
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// ln x uniform on [ln low, ln high): as many samples per decade.
    LogUniform {
        /// Lower end, positive.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// Normal with mean and standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, non-negative.
        std: f64,
    },
}

impl Distribution {
    /// Why the distribution cannot be sampled, or None.
    pub fn problem(&self) -> Option<String> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        match *self {
            Distribution::Uniform { low, high } if !(finite(&[low, high]) && low <= high) => Some(
                format!("Uniform needs finite low <= high, got low {low}, high {high}"),
            ),
            Distribution::LogUniform { low, high }
                if !(finite(&[low, high]) && 0.0 < low && low <= high) =>
            {
                Some(format!(
                    "LogUniform needs finite 0 < low <= high, got low {low}, high {high}"
                ))
            }
            Distribution::Normal { mean, std } if !(finite(&[mean, std]) && std >= 0.0) => Some(
                format!("Normal needs a finite mean and std >= 0, got mean {mean}, std {std}"),
            ),
            _ => None,
        }
    }

    /// `count` samples from the stream of `seed`.
    pub fn samples(&self, count: usize, seed: u64) -> Vec<f64> {
        let mut rng = SplitMix64::new(seed);
        (0..count)
            .map(|_| match *self {
                Distribution::Uniform { low, high } => low + (high - low) * rng.uniform(),
                Distribution::LogUniform { low, high } => {
                    (low.ln() + (high.ln() - low.ln()) * rng.uniform()).exp()
                }
                Distribution::Normal { mean, std } => {
                    // Box–Muller; 1 − u lies in (0, 1], so its logarithm is finite.
                    let radius = (-2.0 * (1.0 - rng.uniform()).ln()).sqrt();
                    let angle = std::f64::consts::TAU * rng.uniform();
                    mean + std * radius * angle.cos()
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::{Distribution, SplitMix64};

    #[test]
    fn the_stream_is_splitmix64() {
        // The published first output for seed 0, and the first outputs for seed
        // 1234567 of the reference C code (Vigna's splitmix64.c).
        assert_eq!(SplitMix64::new(0).next_u64(), 0xE220_A839_7B1D_CDAF);
        let mut rng = SplitMix64::new(1_234_567);
        let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
        assert_eq!(
            first,
            [
                6_457_827_717_110_365_317,
                3_203_168_211_198_807_973,
                9_817_491_932_198_370_423
            ]
        );
    }

    fn mean_and_std(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt())
    }

    #[test]
    fn samples_have_their_distributions_moments() {
        let n = 40_000;
        // Uniform on [2, 6): mean 4, std 4/√12; the standard error of the mean is
        // 1.15/200 = 0.006, so 0.03 is five of them.
        let u = Distribution::Uniform {
            low: 2.0,
            high: 6.0,
        }
        .samples(n, 7);
        let (m, s) = mean_and_std(&u);
        assert!((m - 4.0).abs() < 0.03 && (s - 4.0 / 12f64.sqrt()).abs() < 0.03);
        assert!(u.iter().all(|&x| (2.0..6.0).contains(&x)));
        let g = Distribution::Normal {
            mean: -1.0,
            std: 3.0,
        }
        .samples(n, 8);
        let (m, s) = mean_and_std(&g);
        assert!((m + 1.0).abs() < 0.08 && (s - 3.0).abs() < 0.08, "{m} {s}");
        // ln of a log-uniform sample on [1, e⁴) is uniform on [0, 4): mean 2.
        let l = Distribution::LogUniform {
            low: 1.0,
            high: 4f64.exp(),
        }
        .samples(n, 9);
        let logs: Vec<f64> = l.iter().map(|x| x.ln()).collect();
        assert!((mean_and_std(&logs).0 - 2.0).abs() < 0.03);
        // One seed, one stream; another seed, another.
        let again = Distribution::Uniform {
            low: 2.0,
            high: 6.0,
        }
        .samples(n, 7);
        assert_eq!(u, again);
        assert_ne!(
            u[..5],
            Distribution::Uniform {
                low: 2.0,
                high: 6.0
            }
            .samples(5, 8)[..]
        );
    }
}
