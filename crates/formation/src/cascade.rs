//! How a unidirectional link passes motion down a formation.
//!
//! Along a link, a follower of mass m with friction b_r moves as
//! m·ẍ = k·(x_p − x) + b·(ẋ_p − ẋ) − b_r·ẋ: it takes its partner's motion x_p
//! through
//!
//!   G(s) = (b·s + k) / (m·s² + (b + b_r)·s + k).
//!
//! Since the partner feels nothing back, a pyramid is a cascade of such filters,
//! one per level, and their gains multiply. When the peak of |G(jω)| over
//! frequency exceeds 1, a deep pyramid amplifies the leader's manoeuvres level by
//! level until its far end flies apart (string instability). The peak is 1 exactly
//! when b_r·(2b + b_r) ≥ 2·k·m.
//!
//! This is a one-partner, small-motion view: a pyramid follower has two partners
//! at an angle, and the links turn as the robots move. It predicts which friction
//! keeps a deep pyramid whole, not its exact motion (`docs/paper-reproduction.md`
//! compares both).

use crate::error::Result;
use crate::scenario::Scenario;
use crate::topology::Coupling;

/// The peak over frequency of |G(jω)| for a follower of `mass` with `friction`
/// on a link of stiffness `k` and damping `b`: 1 when no frequency is amplified.
pub fn peak_gain(mass: f64, k: f64, b: f64, friction: f64) -> f64 {
    // With u = ω², |G|² = (k² + b²u) / ((k − m·u)² + c²·u), c = b + b_r. Its
    // derivative in u vanishes where b²m²·u² + 2m²k²·u − k²·(b² − c² + 2km) = 0,
    // which has a positive root only below the string-stability bound.
    let (m, c) = (mass, b + friction);
    let excess = b * b - c * c + 2.0 * k * m;
    if excess <= 0.0 {
        return 1.0;
    }
    let (qa, qb, qc) = (b * b * m * m, 2.0 * m * m * k * k, -k * k * excess);
    // The positive root, in the form that neither cancels nor divides by qa
    // (zero without a damper).
    let u = 2.0 * -qc / (qb + (qb * qb - 4.0 * qa * qc).sqrt());
    let gain2 = (k * k + b * b * u) / ((k - m * u).powi(2) + c * c * u);
    gain2.sqrt().max(1.0)
}

/// The least friction for which [`peak_gain`] is 1: the root of
/// b_r·(2b + b_r) = 2·k·m.
pub fn string_stable_friction(mass: f64, k: f64, b: f64) -> f64 {
    (b * b + 2.0 * k * mass).sqrt() - b
}

/// The largest [`peak_gain`] over a scenario's unidirectional links (none when
/// it has none), with its robots' mass and friction.
///
/// # Errors
/// When the scenario's topology is invalid.
pub fn largest_peak_gain(scenario: &Scenario) -> Result<Option<f64>> {
    Ok(scenario
        .topology()?
        .links
        .iter()
        .filter(|l| l.coupling == Coupling::Unidirectional)
        .map(|l| peak_gain(scenario.mass, l.k, l.b, scenario.friction))
        .reduce(f64::max))
}

#[cfg(test)]
mod tests {
    use super::{peak_gain, string_stable_friction};

    /// |G(jω)| at one frequency, straight from the transfer function.
    fn gain(m: f64, k: f64, b: f64, br: f64, w: f64) -> f64 {
        let num = k.hypot(b * w);
        let den = (k - m * w * w).hypot((b + br) * w);
        num / den
    }

    /// The largest |G| over a fine logarithmic sweep of frequencies.
    fn swept(m: f64, k: f64, b: f64, br: f64) -> f64 {
        (0..=200_000)
            .map(|i| 10f64.powf(-3.0 + 6.0 * f64::from(i) / 200_000.0))
            .map(|w| gain(m, k, b, br, w))
            .fold(1.0, f64::max)
    }

    #[test]
    fn the_peak_is_the_largest_gain_over_frequency() {
        for (m, k, b, br) in [
            (1.5, 200.0, 20.0, 1.0),
            (1.5, 20.0, 9.0, 1.0),
            (1.5, 200.0, 20.0, 8.0),
            (2.0, 50.0, 0.0, 0.5),
            (0.3, 1000.0, 3.0, 0.0),
        ] {
            let (peak, sweep) = (peak_gain(m, k, b, br), swept(m, k, b, br));
            assert!(
                peak >= sweep && peak - sweep < 1e-6 * sweep,
                "m {m}, k {k}, b {b}, b_r {br}: {peak} against a sweep's {sweep}"
            );
        }
    }

    #[test]
    fn friction_at_the_bound_amplifies_nothing() {
        let (m, k, b) = (1.5, 200.0, 20.0);
        let least = string_stable_friction(m, k, b);
        // b_r·(2b + b_r) = 2km by hand: b_r = √(b² + 2km) − b = √1000 − 20.
        assert!((least - (1000f64.sqrt() - 20.0)).abs() < 1e-12);
        assert!(peak_gain(m, k, b, least) - 1.0 < 1e-12);
        assert!(swept(m, k, b, least) <= 1.0 + 1e-12);
        assert!(peak_gain(m, k, b, 0.95 * least) > 1.0);
        assert!(swept(m, k, b, 0.95 * least) > 1.0);
    }
}
