//! The ACC–VTA circuit [paper]: a dopaminergic population D with tonic
//! drive, inhibited by E−. Its firing rate in a window, normalised by its
//! resting rate, is S(t); then
//!
//! ```text
//! δ(t) = S(t) − P(t);   P(t+1) = P(t) + β·δ(t);   DA_in-emp = α·δ(t)
//! ```
//!
//! with α = 30, β = 0.2 [paper]. D neurons are integrate-and-fire without
//! leak with drives spread ±20 % around the mean [ours], so S falls about
//! linearly with E− firing and in fine steps (identical neurons would give
//! S in steps of one neuron's count). "Normalised to [0, 1]" [paper] is
//! measured [ours]: S = 1 is D's count at rest, S = 0 its count in the
//! agent's own full pain (every E− neuron driven by the body), so the
//! few ms before E− gets going in a window do not leave a floor under S.

use super::lif::{Lif, Population};
use params::brain_config::VtaConfig;

#[derive(Debug, Clone)]
pub struct Vta {
    pub pop: Population,
    pub lif: Lif,
    /// Tonic current per neuron.
    pub drive: Vec<f32>,
    pub alpha: f32,
    pub beta: f32,
    /// The prediction P(t).
    pub p: f32,
    /// D's spike count in a window with no E− activity (S = 1).
    pub rest: u32,
    /// D's spike count in a window of the agent's own full pain (S = 0).
    pub floor: u32,
    /// Felt distress up to this share of full pain leaves S at 1
    /// (`vta.felt_threshold`).
    pub felt_threshold: f32,
    /// The threshold's corner softened over this width (`vta.felt_softness`).
    pub felt_softness: f32,
    /// D's fall raised to this power (`vta.felt_exponent`).
    pub felt_exponent: f32,
}

/// One window's dopamine.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dopamine {
    pub s: f32,
    pub p: f32,
    pub delta: f32,
    pub da: f32,
}

impl Vta {
    pub fn new(cfg: &VtaConfig, threshold: f32, reset: f32) -> Self {
        let n = cfg.neurons as usize;
        let drive = (0..n)
            .map(|i| {
                let spread = if n > 1 { i as f32 / (n - 1) as f32 } else { 0.5 };
                cfg.drive * (0.8 + 0.4 * spread)
            })
            .collect();
        Self {
            pop: Population::new(n),
            lif: Lif::new(0.0, threshold, reset),
            drive,
            alpha: cfg.alpha,
            beta: cfg.beta,
            p: 0.0,
            rest: 0,
            floor: 0,
            felt_threshold: cfg.felt_threshold,
            felt_softness: cfg.felt_softness,
            felt_exponent: cfg.felt_exponent,
        }
    }

    /// S for a window's spike count: 1 at rest, 0 in the agent's own full
    /// pain (D's count when every E− neuron is driven by the body). With a
    /// felt threshold T the transfer is threshold-linear: S = min(1, S₀ / (1 − T)),
    /// so a distress felt at share f of full pain (S₀ = 1 − f) lowers S by
    /// max(0, f − T) / (1 − T). A softness or an exponent reshape that fall
    /// ([`Vta::fall`]).
    pub fn s(&self, count: u32) -> f32 {
        if self.rest <= self.floor {
            return 0.0;
        }
        let s0 = ((count.saturating_sub(self.floor)) as f32 / (self.rest - self.floor) as f32).clamp(0.0, 1.0);
        if self.felt_softness > 0.0 || self.felt_exponent != 1.0 {
            return 1.0 - self.fall(1.0 - s0);
        }
        // The hard corner, computed as it always was: recordings of the
        // default brain keep their bits.
        if self.felt_threshold > 0.0 {
            (s0 / (1.0 - self.felt_threshold)).min(1.0)
        } else {
            s0
        }
    }

    /// How far S falls, 0 to 1, for a distress felt at share `f` of full
    /// pain: with softness k > 0 a softplus of width k around the threshold
    /// T, g(x) = k·ln(1 + e^((x − T)/k)), rescaled so no distress leaves S
    /// at 1 and full pain takes it to 0 (as k → 0 it is the hard corner);
    /// then raised to the exponent.
    pub fn fall(&self, f: f32) -> f32 {
        let (t, k) = (self.felt_threshold, self.felt_softness);
        let linear = if k > 0.0 {
            let softplus = |z: f32| if z > 20.0 { z } else { z.exp().ln_1p() };
            let g = |x: f32| k * softplus((x - t) / k);
            (g(f) - g(0.0)) / (g(1.0) - g(0.0))
        } else {
            (f - t).max(0.0) / (1.0 - t)
        };
        linear.clamp(0.0, 1.0).powf(self.felt_exponent)
    }

    /// Applies the paper's equations for a window with normalised rate `s`.
    pub fn learn(&mut self, s: f32) -> Dopamine {
        let p = self.p;
        let delta = s - p;
        self.p = p + self.beta * delta;
        Dopamine { s, p, delta, da: self.alpha * delta }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_felt_threshold_leaves_weak_distress_unfelt_and_scales_the_rest() {
        let mut v = Vta::new(&VtaConfig { felt_threshold: 0.25, ..VtaConfig::default() }, 0.5, 0.0);
        (v.rest, v.floor) = (100, 20);
        // Counts for distress felt at 0, 20, 25, 50, 75 and 100 % of full pain.
        let s = |felt: f32| v.s(20 + ((1.0 - felt) * 80.0).round() as u32);
        for (felt, want) in [(0.0, 1.0), (0.2, 1.0), (0.25, 1.0), (0.5, 2.0 / 3.0), (0.75, 1.0 / 3.0), (1.0, 0.0)] {
            assert!((s(felt) - want).abs() < 1e-5, "felt {felt}: S {} vs {want}", s(felt));
        }
        // Off, S is D's normalised count itself.
        v.felt_threshold = 0.0;
        assert!((v.s(60) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn a_soft_threshold_lets_weak_distress_lower_d_a_little() {
        let mut v =
            Vta::new(&VtaConfig { felt_threshold: 0.25, felt_softness: 0.05, ..VtaConfig::default() }, 0.5, 0.0);
        (v.rest, v.floor) = (100, 0);
        // By hand, k = 0.05, T = 0.25: g(x) = 0.05·ln(1 + e^((x − 0.25)/0.05)),
        // g(0) = 0.05·ln(1 + e^−5) = 0.000337, g(1) = 0.05·ln(1 + e^15) = 0.75,
        // g(0.25) = 0.05·ln 2 = 0.034657, g(0.5) = 0.05·ln(1 + e^5) = 0.250337.
        let (g0, g1) = (0.000337, 0.75);
        for (felt, g) in [(0.0, g0), (0.25, 0.034657), (0.5, 0.250337), (1.0, g1)] {
            let want = (g - g0) / (g1 - g0);
            assert!((v.fall(felt) - want).abs() < 1e-4, "felt {felt}: fall {} vs {want}", v.fall(felt));
        }
        // Through S: a quarter of full pain now lowers D by 4.6 % where the
        // hard corner left it at rest.
        assert!((v.s(75) - (1.0 - 0.045778)).abs() < 1e-4, "{}", v.s(75));
        assert_eq!(v.s(100), 1.0);
        assert!(v.s(0).abs() < 1e-6);
        // Soft and hard agree far from the corner.
        let hard = Vta::new(&VtaConfig { felt_threshold: 0.25, ..VtaConfig::default() }, 0.5, 0.0);
        assert!((v.fall(0.75) - hard.fall(0.75)).abs() < 1e-3);
    }

    #[test]
    fn an_exponent_grades_the_coupling_without_a_threshold() {
        let mut v = Vta::new(&VtaConfig { felt_threshold: 0.0, felt_exponent: 2.0, ..VtaConfig::default() }, 0.5, 0.0);
        (v.rest, v.floor) = (100, 0);
        // S = 1 − f²: a quarter of pain lowers D by 1/16, a half by 1/4.
        for (count, want) in [(100, 1.0), (75, 1.0 - 0.0625), (50, 0.75), (0, 0.0)] {
            assert!((v.s(count) - want).abs() < 1e-6, "count {count}: S {} vs {want}", v.s(count));
        }
        // With the threshold too, the threshold-linear fall is squared.
        v.felt_threshold = 0.25;
        assert!((v.s(25) - (1.0 - (0.5f32 / 0.75).powi(2))).abs() < 1e-6);
    }

    #[test]
    fn the_default_shape_is_the_hard_corner_bit_for_bit() {
        let mut v = Vta::new(&VtaConfig::default(), 0.5, 0.0);
        (v.rest, v.floor) = (97, 13);
        for count in 0u32..120 {
            let s0 = (count.saturating_sub(13) as f32 / 84.0).clamp(0.0, 1.0);
            assert_eq!(v.s(count).to_bits(), (s0 / 0.75).min(1.0).to_bits(), "count {count}");
        }
    }

    #[test]
    fn delta_prediction_and_dopamine_on_a_hand_computed_sequence() {
        let mut v = Vta::new(&VtaConfig::default(), 0.5, 0.0);
        v.p = 1.0; // at rest
                   // Distress begins: S drops to 0.05 and stays for three windows, then
                   // it is relieved. By hand, with β = 0.2 and α = 30:
                   //   δ0 = 0.05 − 1       = −0.95,   P1 = 1 − 0.19       = 0.81,  DA −28.5
                   //   δ1 = 0.05 − 0.81    = −0.76,   P2 = 0.81 − 0.152   = 0.658, DA −22.8
                   //   δ2 = 0.05 − 0.658   = −0.608,  P3 = 0.658 − 0.1216 = 0.5364, DA −18.24
                   //   δ3 = 1 − 0.5364     = 0.4636,  P4 = 0.5364 + 0.09272 = 0.62912, DA +13.908
        let expect = [(-0.95, 0.81, -28.5), (-0.76, 0.658, -22.8), (-0.608, 0.5364, -18.24), (0.4636, 0.62912, 13.908)];
        for (s, (delta, p_next, da)) in [0.05, 0.05, 0.05, 1.0].into_iter().zip(expect) {
            let d = v.learn(s);
            assert!((d.delta - delta).abs() < 1e-5, "{d:?} vs δ {delta}");
            assert!((v.p - p_next).abs() < 1e-5, "P {} vs {p_next}", v.p);
            assert!((d.da - da).abs() < 1e-3, "DA {} vs {da}", d.da);
        }
    }

    #[test]
    fn s_is_normalised_by_the_resting_count() {
        let mut v = Vta::new(&VtaConfig { felt_threshold: 0.0, ..VtaConfig::default() }, 0.5, 0.0);
        v.rest = 120;
        assert_eq!(v.s(60), 0.5);
        assert_eq!(v.s(240), 1.0);
        assert_eq!(v.s(0), 0.0);
        v.floor = 20;
        assert_eq!(v.s(70), 0.5);
        assert_eq!(v.s(10), 0.0);
    }
}
