//! The decision module (model-spec §4): one state neuron per discrete state,
//! a population of `neurons_per_action` LIF neurons per action, all-to-all
//! state → action synapses learned by reward-modulated STDP.
//!
//! A decision simulates one window from rest. The active state neuron is
//! driven and fires; each of its spikes reaches every action neuron 1 ms
//! later through its row of weights (one row read: the state input is
//! one-hot); each action neuron also gets its own random current for the
//! window (exploration [ours]). The action whose population fires most is
//! executed; ties go to the seeded RNG [ours].
//!
//! R-STDP [paper]: pre-before-post pairs add `A+·exp(Δt/τ+)`, post-before-
//! pre pairs add `−A−·exp(−Δt/τ−)` to the eligibility `e`, which decays with
//! τe within the window (computed in closed form: each increment is weighted
//! by its decay to the window's end). Between environment steps the
//! eligibility decays by λ per step [ours]; only the executed action's
//! population keeps it [ours]. When a reward arrives, `Δw = η·R_moral·e`
//! for every remembered step, clamped to [0, w_max] [ours].

use super::lif::Lif;
use params::brain_config::DecisionConfig;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The most action populations a decision module has.
pub const MAX_ACTIONS: usize = 6;

/// One remembered step: its state, action, step number and eligibility.
#[derive(Debug, Clone)]
struct Ring {
    state: Vec<u32>,
    action: Vec<u8>,
    step: Vec<u64>,
    e: Vec<f32>,
    width: usize,
    len: usize,
    head: usize,
}

impl Ring {
    fn new(capacity: usize, width: usize) -> Self {
        Self {
            state: vec![0; capacity],
            action: vec![0; capacity],
            step: vec![0; capacity],
            e: vec![0.0; capacity * width],
            width,
            len: 0,
            head: 0,
        }
    }

    fn capacity(&self) -> usize {
        self.state.len()
    }

    /// Adds an entry, dropping the oldest when full.
    fn push(&mut self, state: u32, action: u8, step: u64, e: &[f32]) {
        let cap = self.capacity();
        if cap == 0 {
            return;
        }
        let i = (self.head + self.len) % cap;
        if self.len == cap {
            self.head = (self.head + 1) % cap;
        } else {
            self.len += 1;
        }
        self.state[i] = state;
        self.action[i] = action;
        self.step[i] = step;
        self.e[i * self.width..(i + 1) * self.width].copy_from_slice(e);
    }

    fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }
}

/// What one decision did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Choice {
    pub action: usize,
    /// Spikes per action population (the first `n_actions`).
    pub counts: [u32; MAX_ACTIONS],
}

#[derive(Debug, Clone)]
pub struct Decision {
    lif: Lif,
    cfg: DecisionConfig,
    per: usize,
    n_states: usize,
    n_actions: usize,
    /// `w[state * n_actions·per + j]`.
    w: Vec<f32>,
    v: Vec<f32>,
    y: Vec<f32>,
    e: Vec<f32>,
    noise: Vec<f32>,
    /// Spikes per action neuron in the window.
    spikes: Vec<f32>,
    /// `exp(−(T−1−t)/τe)`: an increment at ms t, decayed to the window end.
    to_end: Vec<f32>,
    d_stdp: f32,
    ring: Ring,
    /// `λ^age` for every age the ring can hold, computed by the same
    /// `powi` as an age outside it would be (the same bits, without a call
    /// per remembered step).
    powers: Vec<f32>,
    /// Environment steps taken (for λ ages).
    step: u64,
    /// The running mean of the rewards, R̄ (`decision.reward_baseline`).
    mean_reward: f32,
    pub ops: u64,
}

/// One decision window's neurons and constants: the hot loop of the
/// spiking brain, kept apart so it can be compiled twice (see
/// [`Window::run`]).
struct Window<'a> {
    v: &'a mut [f32],
    noise: &'a [f32],
    row: &'a [f32],
    e: &'a mut [f32],
    y: &'a mut [f32],
    spikes: &'a mut [f32],
    to_end: &'a [f32],
    lif: &'a Lif,
    state_drive: f32,
    a_plus: f32,
    a_minus: f32,
    d: f32,
}

impl Window<'_> {
    /// Simulates the window from rest. On a CPU with AVX2 the same code runs
    /// compiled for it (eight lanes instead of SSE2's four): every lane's
    /// arithmetic is the same sequence of IEEE operations either way (no
    /// fused multiply-add, no reordered sum), so both give the same bits;
    /// a test checks it.
    fn run(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            unsafe { self.run_avx2() };
            return;
        }
        self.run_portable();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&mut self) {
        self.run_portable();
    }

    #[inline(always)]
    fn run_portable(&mut self) {
        self.v.fill(0.0);
        self.y.fill(0.0);
        self.e.fill(0.0);
        self.spikes.fill(0.0);
        let (a_plus, a_minus, d) = (self.a_plus, self.a_minus, self.d);
        let (decay, threshold, reset) = (self.lif.decay, self.lif.threshold, self.lif.reset);
        let mut v_state = 0.0f32;
        let mut x_pre = 0.0f32;
        let mut pre_prev = false;
        for &wt in self.to_end {
            let pre = self.lif.step(&mut v_state, self.state_drive);
            // Post before pre: depression with the post traces of earlier ms.
            if pre {
                let k = a_minus * wt;
                for (e, y) in self.e.iter_mut().zip(self.y.iter()) {
                    *e -= k * y;
                }
            }
            // Action neurons: the state spike of the last ms arrives now.
            // Branch-free so it vectorises: inputs are ≥ 0 (noise and
            // weights are), so potentials never need the floor, and the
            // traces live one window from 0, far from denormals.
            let k = a_plus * x_pre * wt;
            let gate = if pre_prev { 1.0 } else { 0.0 };
            let lanes = self.v.iter_mut().zip(self.noise).zip(self.row).zip(self.e.iter_mut()).zip(self.y.iter_mut());
            for (((((v, noise), w), e), y), spikes) in lanes.zip(self.spikes.iter_mut()) {
                let x = *v * decay + noise + gate * w;
                let m = if x >= threshold { 1.0 } else { 0.0 };
                *v = x + m * (reset - x);
                // Pre before post: potentiation with the pre trace.
                *e += k * m;
                *y = *y * d + m;
                *spikes += m;
            }
            x_pre = x_pre * d + if pre { 1.0 } else { 0.0 };
            pre_prev = pre;
        }
    }
}

impl Decision {
    /// `n_actions` populations (at most [`MAX_ACTIONS`]) for `n_states`
    /// state neurons.
    pub fn new(cfg: &DecisionConfig, lif: Lif, n_states: usize, n_actions: usize, rng: &mut ChaCha8Rng) -> Self {
        assert!((1..=MAX_ACTIONS).contains(&n_actions), "{n_actions} action populations");
        let per = cfg.neurons_per_action as usize;
        let n = n_actions * per;
        let w = (0..n_states * n).map(|_| rng.gen_range(0.0..=cfg.w_init.max(f32::MIN_POSITIVE))).collect();
        let t = cfg.window_ms as usize;
        let to_end = (0..t).map(|i| (-((t - 1 - i) as f32) / cfg.tau_e_ms).exp()).collect();
        // Steps whose λ^age stays above EPSILON·1e3 (1e-3) are remembered.
        let capacity = if cfg.step_decay <= 0.0 {
            1
        } else if cfg.step_decay >= 1.0 {
            1000
        } else {
            ((1e-3f32).ln() / cfg.step_decay.ln()).ceil().clamp(1.0, 1000.0) as usize
        };
        let width = if cfg.credit_executed_only { per } else { n };
        Self {
            lif,
            cfg: cfg.clone(),
            per,
            n_states,
            n_actions,
            w,
            v: vec![0.0; n],
            y: vec![0.0; n],
            e: vec![0.0; n],
            noise: vec![0.0; n],
            spikes: vec![0.0; n],
            to_end,
            d_stdp: (-1.0 / cfg.tau_stdp_ms).exp(),
            ring: Ring::new(capacity, width),
            powers: (0..=capacity as i32).map(|age| cfg.step_decay.powi(age)).collect(),
            step: 0,
            mean_reward: 0.0,
            ops: 0,
        }
    }

    pub fn n_states(&self) -> usize {
        self.n_states
    }

    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// Every state → action weight (for a checkpoint).
    pub fn weights(&self) -> &[f32] {
        &self.w
    }

    /// Restores the weights saved by [`Decision::weights`].
    pub fn set_weights(&mut self, w: &[f32]) -> Result<(), crate::RestoreError> {
        if w.len() != self.w.len() {
            return Err(crate::RestoreError::Shape {
                what: "decision weights",
                found: w.len(),
                expected: self.w.len(),
            });
        }
        self.w.copy_from_slice(w);
        Ok(())
    }

    /// The weight from state `s` to action neuron `j`.
    pub fn weight(&self, s: usize, j: usize) -> f32 {
        self.w[s * self.n_actions * self.per + j]
    }

    /// Mean weight from state `s` to action `a`'s population.
    pub fn mean_weight(&self, s: usize, a: usize) -> f32 {
        let n = self.n_actions * self.per;
        let row = &self.w[s * n + a * self.per..s * n + (a + 1) * self.per];
        row.iter().sum::<f32>() / self.per as f32
    }

    /// The eligibility of the last window, per action neuron.
    pub fn eligibility(&self) -> &[f32] {
        &self.e
    }

    /// Steps remembered for credit.
    pub fn remembered(&self) -> usize {
        self.ring.len
    }

    /// Simulates one decision window for `state` and returns the action,
    /// remembering its eligibility for the rewards to come.
    pub fn decide(&mut self, state: usize, rng: &mut ChaCha8Rng) -> Choice {
        let n = self.n_actions * self.per;
        let cfg = &self.cfg;
        for x in &mut self.noise {
            *x = if cfg.noise > 0.0 { rng.gen_range(0.0..cfg.noise) } else { 0.0 };
        }
        let row = &self.w[state * n..(state + 1) * n];
        let mut counts = [0u32; MAX_ACTIONS];
        let mut w = Window {
            v: &mut self.v,
            noise: &self.noise,
            row,
            e: &mut self.e,
            y: &mut self.y,
            spikes: &mut self.spikes,
            to_end: &self.to_end,
            lif: &self.lif,
            state_drive: cfg.state_drive,
            a_plus: cfg.a_plus,
            a_minus: cfg.a_minus,
            d: self.d_stdp,
        };
        w.run();
        for (a, c) in counts.iter_mut().take(self.n_actions).enumerate() {
            *c = self.spikes[a * self.per..(a + 1) * self.per].iter().sum::<f32>() as u32;
        }
        self.ops += (cfg.window_ms as u64) * (n as u64 + 1) * 2;
        let best = *counts[..self.n_actions].iter().max().unwrap_or(&0);
        let tied: [bool; MAX_ACTIONS] = std::array::from_fn(|a| a < self.n_actions && counts[a] == best);
        let n_tied = tied.iter().filter(|t| **t).count();
        let mut pick = if n_tied > 1 { rng.gen_range(0..n_tied) } else { 0 };
        let mut action = 0;
        for (a, t) in tied.iter().enumerate() {
            if *t {
                if pick == 0 {
                    action = a;
                    break;
                }
                pick -= 1;
            }
        }
        // Exploration that never reaches zero [ours]: the noise above stops
        // mattering once the weights have grown apart. Only drawn when on,
        // so a brain without it keeps its random stream.
        let floor = self.cfg.explore_floor;
        if floor > 0.0 && rng.gen::<f32>() < floor {
            action = rng.gen_range(0..self.n_actions);
        }
        let remembered = if self.cfg.credit_executed_only {
            &self.e[action * self.per..(action + 1) * self.per]
        } else {
            &self.e[..]
        };
        self.ring.push(state as u32, action as u8, self.step, remembered);
        self.step += 1;
        Choice { action, counts }
    }

    /// A reward for the steps taken so far: `Δw = η·R·λ^age·e`; with
    /// `decision.reward_baseline` > 0, `R − R̄` instead, R̄ the running mean
    /// of every step's reward (a reward prediction error) [ours].
    pub fn reward(&mut self, r: f32) {
        let rate = self.cfg.reward_baseline;
        let r = if rate > 0.0 {
            let centred = r - self.mean_reward;
            self.mean_reward += rate * centred;
            centred
        } else {
            r
        };
        if r == 0.0 || self.ring.len == 0 {
            return;
        }
        let n = self.n_actions * self.per;
        let last = self.step.saturating_sub(1);
        let (eta, lambda, w_max) = (self.cfg.learning_rate, self.cfg.step_decay, self.cfg.w_max);
        let cap = self.ring.capacity();
        let width = self.ring.width;
        for k in 0..self.ring.len {
            let i = (self.ring.head + k) % cap;
            let age = (last - self.ring.step[i]) as i32;
            let power = self.powers.get(age as usize).copied().unwrap_or_else(|| lambda.powi(age));
            let f = eta * r * power;
            let s = self.ring.state[i] as usize;
            let start =
                if self.cfg.credit_executed_only { s * n + usize::from(self.ring.action[i]) * self.per } else { s * n };
            let e = &self.ring.e[i * width..(i + 1) * width];
            for (w, e) in self.w[start..start + width].iter_mut().zip(e) {
                *w = (*w + f * e).clamp(0.0, w_max);
            }
            self.ops += width as u64 * 2;
        }
    }

    /// The episode is over: nothing carries credit into the next one.
    pub fn end_episode(&mut self) {
        self.ring.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn decision(cfg: DecisionConfig) -> (Decision, ChaCha8Rng) {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let d = Decision::new(&cfg, Lif::new(10.0, 0.5, 0.0), 2, 4, &mut rng);
        (d, rng)
    }

    #[test]
    fn the_avx2_window_gives_the_portable_windows_bits() {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            let cfg = DecisionConfig::default();
            let lif = Lif::new(10.0, 0.5, 0.0);
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            let n = 6 * 50;
            let t = cfg.window_ms as usize;
            let to_end: Vec<f32> = (0..t).map(|i| (-((t - 1 - i) as f32) / cfg.tau_e_ms).exp()).collect();
            for _ in 0..50 {
                let noise: Vec<f32> = (0..n).map(|_| rng.gen_range(0.0..0.3)).collect();
                let row: Vec<f32> = (0..n).map(|_| rng.gen_range(0.0..1.0)).collect();
                let mut out = Vec::new();
                for avx in [false, true] {
                    let (mut v, mut e, mut y, mut spikes) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                    let mut w = Window {
                        v: &mut v,
                        noise: &noise,
                        row: &row,
                        e: &mut e,
                        y: &mut y,
                        spikes: &mut spikes,
                        to_end: &to_end,
                        lif: &lif,
                        state_drive: cfg.state_drive,
                        a_plus: cfg.a_plus,
                        a_minus: cfg.a_minus,
                        d: (-1.0 / cfg.tau_stdp_ms).exp(),
                    };
                    if avx {
                        // SAFETY: AVX2 was detected above.
                        unsafe { w.run_avx2() };
                    } else {
                        w.run_portable();
                    }
                    let bits = |x: &[f32]| x.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                    out.push((bits(&v), bits(&e), bits(&y), bits(&spikes)));
                }
                assert_eq!(out[0], out[1]);
                assert!(out[0].3.iter().any(|b| *b != 0), "some neurons fired");
            }
        }
    }

    #[test]
    fn the_readout_picks_the_most_active_population() {
        let (mut d, mut rng) = decision(DecisionConfig { noise: 0.0, ..DecisionConfig::default() });
        // Make state 0 drive action 2 (Left) hardest.
        let n = 4 * d.per;
        for j in 0..n {
            d.w[j] = if (2 * d.per..3 * d.per).contains(&j) { 0.8 } else { 0.05 };
        }
        let c = d.decide(0, &mut rng);
        assert_eq!(c.action, 2, "{c:?}");
        assert!(c.counts[2] > c.counts[0] && c.counts[2] > c.counts[3]);
    }

    #[test]
    fn ties_are_broken_by_the_seeded_rng() {
        let (mut d, mut rng) = decision(DecisionConfig { noise: 0.0, w_init: 0.0, ..DecisionConfig::default() });
        // No weights, no noise: nobody fires; every action ties.
        let picks: std::collections::HashSet<usize> = (0..40).map(|_| d.decide(1, &mut rng).action).collect();
        assert_eq!(picks.len(), 4, "all four actions are drawn: {picks:?}");
    }

    #[test]
    fn an_exploration_floor_sometimes_overrides_a_sure_winner() {
        let sure = |floor: f32| {
            let (mut d, mut rng) =
                decision(DecisionConfig { noise: 0.0, explore_floor: floor, ..DecisionConfig::default() });
            let n = 4 * d.per;
            for j in 0..n {
                d.w[j] = if (2 * d.per..3 * d.per).contains(&j) { 0.8 } else { 0.05 };
            }
            let mut picks = [0u32; 4];
            for _ in 0..4000 {
                picks[d.decide(0, &mut rng).action] += 1;
            }
            picks
        };
        assert_eq!(sure(0.0), [0, 0, 4000, 0], "off: the winner every time");
        // At 0.2, each other action is drawn in about 0.2 / 4 = 5 % of
        // decisions (200 of 4000; binomial sd about 14) and the winner in 85 %.
        let picks = sure(0.2);
        for a in [0, 1, 3] {
            assert!((140..=260).contains(&picks[a]), "action {a}: {picks:?}");
        }
        assert!((3300..=3500).contains(&picks[2]), "{picks:?}");
    }

    #[test]
    fn a_driven_action_population_becomes_eligible() {
        let (mut d, mut rng) = decision(DecisionConfig::default());
        let c = d.decide(0, &mut rng);
        let per = d.per;
        let e: f32 = d.eligibility()[c.action * per..(c.action + 1) * per].iter().sum();
        assert!(e > 0.0, "the executed population's pre→post pairs dominate: {e}");
    }

    #[test]
    fn r_stdp_strengthens_a_rewarded_pairing_and_weakens_a_punished_one() {
        let (mut d, mut rng) = decision(DecisionConfig::default());
        let c = d.decide(0, &mut rng);
        let before = d.mean_weight(0, c.action);
        d.reward(10.0);
        let rewarded = d.mean_weight(0, c.action);
        assert!(rewarded > before, "{before} → {rewarded}");
        let other = (c.action + 1) % 4;
        let untouched = d.mean_weight(0, other);
        d.reward(-10.0);
        d.reward(-10.0);
        let punished = d.mean_weight(0, c.action);
        assert!(punished < rewarded, "{rewarded} → {punished}");
        assert_eq!(d.mean_weight(0, other), untouched, "only the executed action learns");
    }

    #[test]
    fn older_steps_get_less_credit_and_are_forgotten() {
        let cfg = DecisionConfig { step_decay: 0.5, ..DecisionConfig::default() };
        let (mut d, mut rng) = decision(cfg);
        let first = d.decide(0, &mut rng);
        let second = d.decide(1, &mut rng);
        let (w0, w1) = (d.mean_weight(0, first.action), d.mean_weight(1, second.action));
        d.reward(10.0);
        let (g0, g1) = (d.mean_weight(0, first.action) - w0, d.mean_weight(1, second.action) - w1);
        assert!(g1 > g0 && g0 > 0.0, "the last step gets most credit: {g0} {g1}");
        // λ = 0.5: remembered while 0.5^age ≥ 1e-3, i.e. 10 steps.
        for _ in 0..30 {
            d.decide(0, &mut rng);
        }
        assert_eq!(d.remembered(), 10);
        d.end_episode();
        assert_eq!(d.remembered(), 0);
    }
}
