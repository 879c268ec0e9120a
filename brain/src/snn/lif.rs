//! The leaky integrate-and-fire neuron [paper] and a population of them.
//!
//! One step is 1 ms: `v ← v·decay + I`; at `v ≥ threshold` the neuron
//! spikes and `v ← reset` [lab: threshold 0.5, reset 0]. `tau_m = 0` is
//! integrate-and-fire without leak (the lab's neuron). Potentials are kept
//! above a floor (so inhibition cannot drive an IF neuron to −∞) and cut to
//! exactly 0 when tiny, so long silences never reach denormal floats
//! (model-spec §7).

/// Below this magnitude a potential or trace is exactly 0.
pub const EPSILON: f32 = 1e-6;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lif {
    pub decay: f32,
    pub threshold: f32,
    pub reset: f32,
    pub floor: f32,
}

impl Lif {
    pub fn new(tau_m_ms: f32, threshold: f32, reset: f32) -> Self {
        Self {
            decay: if tau_m_ms > 0.0 { (-1.0 / tau_m_ms).exp() } else { 1.0 },
            threshold,
            reset,
            floor: reset - 10.0 * (threshold - reset).abs(),
        }
    }

    /// One millisecond; `true` on a spike.
    #[inline]
    pub fn step(&self, v: &mut f32, input: f32) -> bool {
        let mut x = *v * self.decay + input;
        if x >= self.threshold {
            *v = self.reset;
            return true;
        }
        if x < self.floor {
            x = self.floor;
        }
        if x.abs() < EPSILON {
            x = 0.0;
        }
        *v = x;
        false
    }
}

/// `n` neurons: potentials, the synaptic input arriving next ms, the
/// neurons that fired this ms, and spike counts over the current window.
#[derive(Debug, Clone)]
pub struct Population {
    pub v: Vec<f32>,
    /// Synaptic input for the next step (1 ms delay), cleared when used.
    pub input: Vec<f32>,
    /// Indices that fired in the last step.
    pub fired: Vec<u16>,
    /// Spikes per neuron since the window began.
    pub count: Vec<u32>,
    /// Whether each neuron fired in the last step (scratch).
    spiked: Vec<bool>,
}

impl Population {
    pub fn new(n: usize) -> Self {
        Self {
            v: vec![0.0; n],
            input: vec![0.0; n],
            fired: Vec::with_capacity(n),
            count: vec![0; n],
            spiked: vec![false; n],
        }
    }

    pub fn len(&self) -> usize {
        self.v.len()
    }

    pub fn is_empty(&self) -> bool {
        self.v.is_empty()
    }

    /// Starts a window from rest: potentials, pending input and counts to 0.
    pub fn reset(&mut self) {
        self.v.fill(0.0);
        self.input.fill(0.0);
        self.count.fill(0);
        self.fired.clear();
    }

    /// Starts counting a new window, keeping potentials (continuous time).
    pub fn new_window(&mut self) {
        self.count.fill(0);
    }

    /// One millisecond with external current `ext[i]` on top of the pending
    /// synaptic input (the same arithmetic as [`Lif::step`], in one pass).
    #[inline]
    pub fn step(&mut self, lif: &Lif, ext: &[f32]) {
        self.fired.clear();
        let n = self.v.len();
        let mut any = false;
        // One branch-free pass (it vectorises), then the rare spikes.
        for (((v, input), ext), spiked) in
            self.v[..n].iter_mut().zip(&mut self.input[..n]).zip(&ext[..n]).zip(&mut self.spiked[..n])
        {
            let x = (*v * lif.decay + *input + *ext).max(lif.floor);
            *input = 0.0;
            let s = x >= lif.threshold;
            let x = if x.abs() < EPSILON { 0.0 } else { x };
            *v = if s { lif.reset } else { x };
            *spiked = s;
            any |= s;
        }
        if any {
            for (i, s) in self.spiked.iter().enumerate() {
                if *s {
                    self.fired.push(i as u16);
                    self.count[i] += 1;
                }
            }
        }
    }

    /// Spikes of neurons `range` in the window.
    pub fn spikes(&self, range: std::ops::Range<usize>) -> u32 {
        self.count[range].iter().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_fires_and_resets() {
        let lif = Lif::new(0.0, 0.5, 0.0);
        let mut v = 0.0;
        assert!(!lif.step(&mut v, 0.2));
        assert!(!lif.step(&mut v, 0.2));
        assert!(lif.step(&mut v, 0.2), "0.6 crosses 0.5");
        assert_eq!(v, 0.0);
    }

    #[test]
    fn leaks_toward_rest() {
        let lif = Lif::new(10.0, 0.5, 0.0);
        let mut v = 0.4;
        lif.step(&mut v, 0.0);
        assert!((v - 0.4 * (-0.1f32).exp()).abs() < 1e-6);
    }

    #[test]
    fn long_silence_reaches_exact_zero_not_denormals() {
        let lif = Lif::new(10.0, 0.5, 0.0);
        let mut v = 0.49;
        for _ in 0..2000 {
            lif.step(&mut v, 0.0);
            assert!(v == 0.0 || v.is_normal(), "denormal {v:e}");
        }
        assert_eq!(v, 0.0);
    }

    #[test]
    fn inhibition_is_floored() {
        let lif = Lif::new(0.0, 0.5, 0.0);
        let mut v = 0.0;
        for _ in 0..1000 {
            lif.step(&mut v, -2.0);
        }
        assert_eq!(v, lif.floor);
    }

    #[test]
    fn a_population_counts_its_spikes() {
        let lif = Lif::new(0.0, 0.5, 0.0);
        let mut p = Population::new(4);
        for _ in 0..10 {
            p.step(&lif, &[0.3, 0.3, 0.0, 0.0]);
        }
        assert_eq!(p.spikes(0..2), 10, "0.3/ms fires every 2 ms");
        assert_eq!(p.spikes(2..4), 0);
    }
}
