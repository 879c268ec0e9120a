//! A deep Q-learner: an MLP Q-network (ReLU between layers), its target
//! copy, a uniform replay buffer and Adam, with the Huber loss of Mnih et
//! al. 2015 — written out in plain Rust, backpropagation included.
//!
//! Why by hand: the network is tiny (about 48 k weights) and its input is
//! sparse (one-hot maps, about a quarter ones), so the cost is in the
//! bookkeeping, not the arithmetic. On candle, a tensor library, one act of
//! a learner cost about 400 µs here (fresh tensors for every op, page
//! faults, a gemm thread pool for 64-wide matrices); written out, with
//! zero inputs skipped, it costs a few tens of µs, which is what lets the
//! baselines run at the speed of the other experiments. The gradients are
//! checked against finite differences in the tests.
//!
//! The learning target is generic over *views* of the next state: view 0 is
//! the agent's own, views 1.. are the same state seen from another player's
//! position (empathic DQN). The target is
//! `r + γ·(1 − done)·(w₀·V(s'₀) + (1 − w₀)·mean_k V(s'_k))` with
//! `V = max_a Q_target`; plain DQN is `w₀ = 1`.
//!
//! Determinism: every weight is drawn from the brain's seeded ChaCha
//! (PyTorch's default `U(−1/√fan_in, 1/√fan_in)`), minibatches too, and
//! every sum runs in a fixed order, so the same seed gives the same run on
//! any machine (tested).

use super::rows::{add_rows, transpose_into};
use params::rl_config::DqnConfig;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Adam's moment decays and its ε (Kingma & Ba 2015; PyTorch's defaults).
const BETA1: f32 = 0.9;
const BETA2: f32 = 0.999;
const ADAM_EPS: f32 = 1e-8;
/// The Huber loss's δ (Mnih et al. 2015 clip the error at 1).
const HUBER_DELTA: f32 = 1.0;

/// An input row kept sparse: the `(index, value)` of its nonzero entries in
/// index order. The maps a learner sees are about a tenth ones, so the
/// replay buffer stores rows this way and the first layer reads them so.
pub type Sparse = Vec<(u32, f32)>;

/// `x` without its zeros, into `out`.
pub fn sparse_into(x: &[f32], out: &mut Sparse) {
    out.clear();
    out.extend(x.iter().enumerate().filter(|(_, v)| **v != 0.0).map(|(i, v)| (i as u32, *v)));
}

/// An MLP. Layer `l` maps `sizes[l]` inputs to `sizes[l + 1]` outputs; its
/// weights are stored input-major (`w[l][i * out + o]`), so an input's
/// contribution is one contiguous row — and a zero input is skipped.
#[derive(Debug, Clone, PartialEq)]
struct Mlp {
    sizes: Vec<usize>,
    w: Vec<Vec<f32>>,
    b: Vec<Vec<f32>>,
}

/// Whether to run the AVX2 copies of the network's passes (eight lanes
/// instead of SSE2's four). Every operation in them is elementwise IEEE
/// arithmetic or a sum in a fixed order — no fused multiply-add, no
/// reordering — so both copies give the same bits (a test checks a whole
/// training run). What the passes reach is `#[inline(always)]`, so it is
/// compiled into each copy.
#[inline(always)]
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `y += a·x`.
#[inline(always)]
fn axpy(a: f32, x: &[f32], y: &mut [f32]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += a * x;
    }
}

impl Mlp {
    fn layers(&self) -> usize {
        self.w.len()
    }

    /// Layer `l` of one sample: `out = b + Σ_i x_i·W[i]` over the nonzero
    /// inputs in order, ReLU unless last.
    #[inline(always)]
    fn layer(&self, l: usize, x: &[f32], out: &mut [f32]) {
        out.copy_from_slice(&self.b[l]);
        add_rows(out, &self.w[l], x.iter().copied().enumerate().filter(|(_, xi)| *xi != 0.0));
        self.relu_unless_last(l, out);
    }

    /// The first layer of one sparse row: the same sum as [`Mlp::layer`],
    /// over the nonzero entries in the same order.
    #[inline(always)]
    fn first_layer(&self, x: &[(u32, f32)], out: &mut [f32]) {
        out.copy_from_slice(&self.b[0]);
        add_rows(out, &self.w[0], x.iter().map(|&(i, xi)| (i as usize, xi)));
        self.relu_unless_last(0, out);
    }

    #[inline(always)]
    fn relu_unless_last(&self, l: usize, out: &mut [f32]) {
        if l + 1 < self.layers() {
            for v in out.iter_mut() {
                *v = v.max(0.0);
            }
        }
    }

    /// Runs one sample per row; `acts[l]` receives layer `l`'s outputs
    /// `[n, sizes[l + 1]]` (the last is the Q-values).
    #[inline(always)]
    fn forward(&self, rows: &[&[(u32, f32)]], acts: &mut [Vec<f32>]) {
        let n = rows.len();
        for (l, size) in self.sizes.windows(2).enumerate() {
            let (i, o) = (size[0], size[1]);
            acts[l].resize(n * o, 0.0);
            let (before, rest) = acts.split_at_mut(l);
            let out = &mut rest[0];
            for (s, row) in rows.iter().enumerate() {
                let out = &mut out[s * o..(s + 1) * o];
                if l == 0 {
                    self.first_layer(row, out);
                } else {
                    self.layer(l, &before[l - 1][s * i..(s + 1) * i], out);
                }
            }
        }
    }

    /// Scratch buffers for [`Mlp::forward`], one per layer.
    fn scratch(&self) -> Vec<Vec<f32>> {
        vec![Vec::new(); self.layers()]
    }
}

/// [`Mlp::forward`] compiled for AVX2 (see [`has_avx2`]).
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))]
unsafe fn forward_avx2(m: &Mlp, rows: &[&[(u32, f32)]], acts: &mut [Vec<f32>]) {
    m.forward(rows, acts);
}

/// The gradients of an [`Mlp`]'s parameters, shaped like them.
#[derive(Debug, Clone)]
struct Grads {
    w: Vec<Vec<f32>>,
    b: Vec<Vec<f32>>,
}

impl Grads {
    fn zeros(m: &Mlp) -> Grads {
        Grads {
            w: m.w.iter().map(|w| vec![0.0; w.len()]).collect(),
            b: m.b.iter().map(|b| vec![0.0; b.len()]).collect(),
        }
    }
}

/// What [`backward`] reuses from one call to the next.
#[derive(Debug, Clone, Default)]
struct Scratch {
    delta: Vec<f32>,
    below: Vec<f32>,
    /// A layer's weights transposed (`[out, in]`).
    wt: Vec<f32>,
    /// The batch's sparse inputs by input index, then by sample: `(sample,
    /// value)`, input `i`'s from `starts[i]` to `starts[i + 1]`.
    by_input: Vec<(u32, f32)>,
    starts: Vec<usize>,
    next: Vec<usize>,
}

/// Backpropagates `d_out` (`[n, outputs]`: ∂loss/∂Q) through the
/// activations of a forward pass of `rows`; writes the parameters'
/// gradients into `g`. Every sum runs over the samples in order (a weight's
/// gradient) or over the outputs in order (a unit's error), as a sample at a
/// time would, but a row of `g` is summed whole in registers.
#[inline(always)]
fn backward(m: &Mlp, rows: &[&[(u32, f32)]], acts: &[Vec<f32>], d_out: &[f32], g: &mut Grads, sc: &mut Scratch) {
    let n = rows.len();
    for b in &mut g.b {
        b.fill(0.0);
    }
    sc.delta.clear();
    sc.delta.extend_from_slice(d_out);
    for l in (0..m.layers()).rev() {
        let (i_n, o_n) = (m.sizes[l], m.sizes[l + 1]);
        let delta = &sc.delta;
        for s in 0..n {
            axpy(1.0, &delta[s * o_n..(s + 1) * o_n], &mut g.b[l]);
        }
        // Row i of the weights' gradient: Σ_s a_si·δ_s over the samples
        // whose input i is nonzero.
        let gw = &mut g.w[l];
        if l == 0 {
            sort_by_input(rows, i_n, sc);
            let delta = &sc.delta;
            for i in 0..i_n {
                let out = &mut gw[i * o_n..(i + 1) * o_n];
                out.fill(0.0);
                let terms = &sc.by_input[sc.starts[i]..sc.starts[i + 1]];
                add_rows(out, delta, terms.iter().map(|&(s, a)| (s as usize, a)));
            }
            continue;
        }
        let input = &acts[l - 1];
        for i in 0..i_n {
            let out = &mut gw[i * o_n..(i + 1) * o_n];
            out.fill(0.0);
            add_rows(out, delta, (0..n).map(|s| (s, input[s * i_n + i])).filter(|(_, a)| *a != 0.0));
        }
        // The error of unit i below: Σ_o W_io·δ_o, summed over the outputs
        // in order from −0.0 (as `Iterator::sum` does), eight units at a
        // time from the transposed weights; zero where the ReLU was off.
        transpose_into(&m.w[l], i_n, o_n, &mut sc.wt);
        sc.below.clear();
        sc.below.resize(n * i_n, -0.0);
        for s in 0..n {
            let out = &mut sc.below[s * i_n..(s + 1) * i_n];
            add_rows(out, &sc.wt, sc.delta[s * o_n..(s + 1) * o_n].iter().copied().enumerate());
            for (v, a) in out.iter_mut().zip(&input[s * i_n..(s + 1) * i_n]) {
                *v = if *a > 0.0 { *v } else { 0.0 };
            }
        }
        std::mem::swap(&mut sc.delta, &mut sc.below);
    }
}

/// Sorts the batch's sparse inputs by input index, stably (so by sample
/// within an input), into `sc.by_input` and `sc.starts`.
#[inline(always)]
fn sort_by_input(rows: &[&[(u32, f32)]], inputs: usize, sc: &mut Scratch) {
    sc.starts.clear();
    sc.starts.resize(inputs + 1, 0);
    for row in rows {
        for &(i, _) in row.iter() {
            sc.starts[i as usize + 1] += 1;
        }
    }
    for i in 0..inputs {
        sc.starts[i + 1] += sc.starts[i];
    }
    sc.next.clear();
    sc.next.extend_from_slice(&sc.starts[..inputs]);
    sc.by_input.resize(sc.starts[inputs], (0, 0.0));
    for (s, row) in rows.iter().enumerate() {
        for &(i, a) in row.iter() {
            let at = &mut sc.next[i as usize];
            sc.by_input[*at] = (s as u32, a);
            *at += 1;
        }
    }
}

/// Adam's moments for every parameter of an [`Mlp`].
#[derive(Debug, Clone)]
struct Adam {
    lr: f32,
    t: i32,
    m: Grads,
    v: Grads,
}

impl Adam {
    #[inline(always)]
    fn step(&mut self, net: &mut Mlp, g: &Grads) {
        self.t += 1;
        let scale_m = 1.0 / (1.0 - BETA1.powi(self.t));
        let scale_v = 1.0 / (1.0 - BETA2.powi(self.t));
        let lr = self.lr;
        // The moments of a weight whose gradient stays zero (the row of an
        // input that is never on) decay geometrically into subnormal floats,
        // and arithmetic on those takes a microcode assist of ~100 cycles:
        // that made this loop two thirds of a gradient step. They are
        // flushed to zero as they fall below the smallest normal float (what
        // the CPU's flush-to-zero mode would do; a moment of 1e-38 moves a
        // weight by less than 1e-30). Indexed over slices of one length so
        // it vectorises.
        let flush = |x: f32| if x.abs() < f32::MIN_POSITIVE { 0.0 } else { x };
        let update = |p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32]| {
            let n = p.len();
            let (g, m, v) = (&g[..n], &mut m[..n], &mut v[..n]);
            for i in 0..n {
                let gi = g[i];
                let mi = flush(BETA1 * m[i] + (1.0 - BETA1) * gi);
                let vi = flush(BETA2 * v[i] + (1.0 - BETA2) * gi * gi);
                m[i] = mi;
                v[i] = vi;
                p[i] -= lr * (mi * scale_m) / ((vi * scale_v).sqrt() + ADAM_EPS);
            }
        };
        for l in 0..net.layers() {
            update(&mut net.w[l], &g.w[l], &mut self.m.w[l], &mut self.v.w[l]);
            update(&mut net.b[l], &g.b[l], &mut self.m.b[l], &mut self.v.b[l]);
        }
    }
}

/// The online network, its target copy and the optimiser.
#[derive(Clone)]
pub struct QNet {
    online: Mlp,
    target: Mlp,
    adam: Adam,
    grads: Grads,
    acts: Vec<Vec<f32>>,
    scratch: Scratch,
    one: Sparse,
    /// Never take the AVX2 copies (the test that they agree sets it).
    portable: bool,
    pub inputs: usize,
    pub actions: usize,
}

impl std::fmt::Debug for QNet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "QNet({:?})", self.online.sizes)
    }
}

fn uniform(rng: &mut ChaCha8Rng, n: usize, bound: f32) -> Vec<f32> {
    (0..n).map(|_| rng.gen_range(-bound..bound)).collect()
}

impl QNet {
    pub fn new(cfg: &DqnConfig, inputs: usize, actions: usize, rng: &mut ChaCha8Rng) -> QNet {
        let mut sizes = vec![inputs];
        sizes.extend(std::iter::repeat_n(cfg.hidden as usize, cfg.layers as usize));
        sizes.push(actions);
        let (mut w, mut b) = (Vec::new(), Vec::new());
        for io in sizes.windows(2) {
            let (fan_in, out) = (io[0], io[1]);
            let bound = 1.0 / (fan_in as f32).sqrt();
            // Drawn output-major (`[out, in]`, as PyTorch lays them out),
            // stored input-major.
            let drawn = uniform(rng, out * fan_in, bound);
            let mut t = vec![0.0; out * fan_in];
            for o in 0..out {
                for i in 0..fan_in {
                    t[i * out + o] = drawn[o * fan_in + i];
                }
            }
            w.push(t);
            b.push(uniform(rng, out, bound));
        }
        let online = Mlp { sizes, w, b };
        let zeros = Grads::zeros(&online);
        QNet {
            target: online.clone(),
            adam: Adam { lr: cfg.learning_rate, t: 0, m: zeros.clone(), v: zeros.clone() },
            grads: zeros,
            acts: online.scratch(),
            scratch: Scratch::default(),
            one: Sparse::new(),
            portable: false,
            online,
            inputs,
            actions,
        }
    }

    /// Copies the online weights into the target network.
    pub fn update_target(&mut self) {
        self.target.w.clone_from(&self.online.w);
        self.target.b.clone_from(&self.online.b);
    }

    /// The online network's Q-values for one (dense) state.
    pub fn q_one(&mut self, state: &[f32]) -> Vec<f32> {
        sparse_into(state, &mut self.one);
        let (online, one) = (&self.online, self.one.as_slice());
        if has_avx2() && !self.portable {
            // SAFETY: the CPU supports AVX2.
            unsafe { forward_avx2(online, &[one], &mut self.acts) };
        } else {
            online.forward(&[one], &mut self.acts);
        }
        self.acts[self.online.layers() - 1].clone()
    }

    /// The target network's Q-values for each row (`[n, actions]`).
    pub fn q_target(&self, rows: &[&[(u32, f32)]]) -> Vec<f32> {
        let mut acts = self.target.scratch();
        if has_avx2() && !self.portable {
            // SAFETY: the CPU supports AVX2.
            unsafe { forward_avx2(&self.target, rows, &mut acts) };
        } else {
            self.target.forward(rows, &mut acts);
        }
        acts.pop().unwrap_or_default()
    }

    /// One Adam step on the mean Huber loss between Q(s, a) and `targets`
    /// over the batch of `replay`'s transitions; returns the loss.
    pub fn train(&mut self, replay: &Replay, b: &Batch, targets: &[f32]) -> f32 {
        if has_avx2() && !self.portable {
            // SAFETY: the CPU supports AVX2.
            unsafe { self.train_avx2(replay, b, targets) }
        } else {
            self.train_step(replay, b, targets)
        }
    }

    #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2"))]
    unsafe fn train_avx2(&mut self, replay: &Replay, b: &Batch, targets: &[f32]) -> f32 {
        self.train_step(replay, b, targets)
    }

    #[inline(always)]
    fn train_step(&mut self, replay: &Replay, b: &Batch, targets: &[f32]) -> f32 {
        let n = b.actions.len();
        let rows: Vec<&[(u32, f32)]> = b.idx.iter().map(|&i| replay.states[i].as_slice()).collect();
        self.online.forward(&rows, &mut self.acts);
        let q = &self.acts[self.online.layers() - 1];
        let mut d_out = vec![0.0; n * self.actions];
        let mut loss = 0.0;
        for s in 0..n {
            let a = b.actions[s] as usize;
            let diff = q[s * self.actions + a] - targets[s];
            let (l, d) = if diff.abs() <= HUBER_DELTA {
                (0.5 * diff * diff, diff)
            } else {
                (HUBER_DELTA * (diff.abs() - 0.5 * HUBER_DELTA), HUBER_DELTA * diff.signum())
            };
            loss += l;
            d_out[s * self.actions + a] = d / n as f32;
        }
        backward(&self.online, &rows, &self.acts, &d_out, &mut self.grads, &mut self.scratch);
        self.adam.step(&mut self.online, &self.grads);
        loss / n as f32
    }
}

/// A uniform replay buffer of fixed capacity; states are kept sparse, and
/// nothing is allocated once every slot has been used.
#[derive(Debug, Clone)]
pub struct Replay {
    cap: usize,
    /// Views of the next state stored per transition (1: own only).
    views: usize,
    len: usize,
    next: usize,
    states: Vec<Sparse>,
    actions: Vec<u32>,
    rewards: Vec<f32>,
    dones: Vec<f32>,
    /// `[cap * views]`
    next_states: Vec<Sparse>,
    /// `[cap, views]`: 1 where the view exists (the other was located).
    next_valid: Vec<f32>,
}

/// One minibatch: which transitions, and their scalars.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    pub idx: Vec<usize>,
    pub actions: Vec<u32>,
    pub rewards: Vec<f32>,
    pub dones: Vec<f32>,
    /// `[n, views]`
    pub next_valid: Vec<f32>,
    pub views: usize,
}

impl Replay {
    pub fn new(cap: usize, views: usize) -> Replay {
        Replay {
            cap,
            views,
            len: 0,
            next: 0,
            states: vec![Sparse::new(); cap],
            actions: vec![0; cap],
            rewards: vec![0.0; cap],
            dones: vec![0.0; cap],
            next_states: vec![Sparse::new(); cap * views],
            next_valid: vec![0.0; cap * views],
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn views(&self) -> usize {
        self.views
    }

    /// Stores a transition; `next` holds `views` feature vectors back to
    /// back, `valid` says which exist. A terminal transition's next views
    /// are ignored.
    pub fn push(&mut self, state: &[f32], action: u32, reward: f32, next: &[f32], valid: &[bool], done: bool) {
        let (i, v) = (self.next, self.views);
        let d = state.len();
        sparse_into(state, &mut self.states[i]);
        self.actions[i] = action;
        self.rewards[i] = reward;
        self.dones[i] = if done { 1.0 } else { 0.0 };
        for k in 0..v {
            let row = &mut self.next_states[i * v + k];
            if done {
                row.clear();
            } else {
                sparse_into(&next[k * d..(k + 1) * d], row);
            }
        }
        for (slot, ok) in self.next_valid[i * v..(i + 1) * v].iter_mut().zip(valid) {
            *slot = if !done && *ok { 1.0 } else { 0.0 };
        }
        self.next = (self.next + 1) % self.cap;
        self.len = (self.len + 1).min(self.cap);
    }

    /// Draws `n` transitions uniformly, with replacement, into `b`.
    pub fn sample(&self, n: usize, rng: &mut ChaCha8Rng, b: &mut Batch) {
        let v = self.views;
        b.views = v;
        b.idx.clear();
        b.actions.clear();
        b.rewards.clear();
        b.dones.clear();
        b.next_valid.clear();
        for _ in 0..n {
            let i = rng.gen_range(0..self.len);
            b.idx.push(i);
            b.actions.push(self.actions[i]);
            b.rewards.push(self.rewards[i]);
            b.dones.push(self.dones[i]);
            b.next_valid.extend_from_slice(&self.next_valid[i * v..(i + 1) * v]);
        }
    }
}

/// The Q-learning targets of a batch: `r + γ(1 − done)·V̄(s')`, where V̄
/// weighs the own view by `own_weight` and the mean of the other valid views
/// by `1 − own_weight` (all on the own view when no other is valid).
pub fn targets(net: &QNet, replay: &Replay, b: &Batch, gamma: f32, own_weight: f32) -> Vec<f32> {
    let n = b.rewards.len();
    let views = b.views.max(1);
    let rows: Vec<&[(u32, f32)]> =
        b.idx.iter().flat_map(|&i| (0..views).map(move |k| replay.next_states[i * views + k].as_slice())).collect();
    let q = net.q_target(&rows);
    let a = net.actions;
    let value = |row: usize| q[row * a..(row + 1) * a].iter().copied().fold(f32::NEG_INFINITY, f32::max);
    (0..n)
        .map(|s| {
            let own = value(s * views);
            let (mut sum, mut count) = (0.0f32, 0.0f32);
            for k in 1..views {
                let valid = b.next_valid[s * views + k];
                sum += value(s * views + k) * valid;
                count += valid;
            }
            // With no other located, V̄ is the own value alone.
            let next = if count > 0.0 { own * own_weight + (sum / count) * (1.0 - own_weight) } else { own };
            b.rewards[s] + gamma * (1.0 - b.dones[s]) * next
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn net(inputs: usize, layers: u32) -> QNet {
        // (seed 1)
        let cfg = DqnConfig { layers, hidden: 8, ..DqnConfig::default() };
        QNet::new(&cfg, inputs, 3, &mut ChaCha8Rng::seed_from_u64(1))
    }

    fn sparse(x: &[f32]) -> Sparse {
        let mut s = Sparse::new();
        sparse_into(x, &mut s);
        s
    }

    #[test]
    fn targets_mix_the_own_and_the_others_values() {
        let q = net(2, 1);
        let mut replay = Replay::new(4, 3);
        // next views: own [1,0], other [0,1], a third not located
        replay.push(&[0.0, 0.0], 1, 2.0, &[1.0, 0.0, 0.0, 1.0, 5.0, 5.0], &[true, true, false], false);
        let mut b = Batch::default();
        replay.sample(1, &mut ChaCha8Rng::seed_from_u64(0), &mut b);
        let y = targets(&q, &replay, &b, 0.5, 0.25)[0];
        let v = |x: [f32; 2]| q.q_target(&[&sparse(&x)]).into_iter().fold(f32::NEG_INFINITY, f32::max);
        let expected = 2.0 + 0.5 * (0.25 * v([1.0, 0.0]) + 0.75 * v([0.0, 1.0]));
        assert!((y - expected).abs() < 1e-5, "{y} vs {expected}");
        // terminal: the reward alone
        replay.push(&[0.0, 0.0], 0, -3.0, &[9.0; 6], &[true; 3], true);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let found = (0..20).any(|_| {
            replay.sample(1, &mut rng, &mut b);
            let y = targets(&q, &replay, &b, 0.5, 0.25)[0];
            b.rewards[0] == -3.0 && y == -3.0
        });
        assert!(found);
    }

    #[test]
    fn a_gradient_step_moves_q_towards_the_target() {
        let mut q = net(2, 1);
        let mut replay = Replay::new(1, 1);
        replay.push(&[1.0, 0.5], 2, 0.0, &[0.0, 0.0], &[true], true);
        let mut b = Batch::default();
        replay.sample(1, &mut ChaCha8Rng::seed_from_u64(0), &mut b);
        let before = q.q_one(&[1.0, 0.5])[2];
        for _ in 0..400 {
            q.train(&replay, &b, &[before + 1.0]);
        }
        let after = q.q_one(&[1.0, 0.5])[2];
        assert!((after - (before + 1.0)).abs() < 0.05, "{before} → {after}, target {}", before + 1.0);
    }

    /// The mean Huber loss of a network on rows, their actions and targets.
    fn loss(m: &Mlp, rows: &[&[(u32, f32)]], actions: &[u32], y: &[f32]) -> f64 {
        let mut acts = m.scratch();
        m.forward(rows, &mut acts);
        let q = &acts[m.layers() - 1];
        let a = m.sizes[m.layers()];
        (0..rows.len())
            .map(|s| {
                let d = f64::from(q[s * a + actions[s] as usize] - y[s]);
                if d.abs() <= 1.0 {
                    0.5 * d * d
                } else {
                    d.abs() - 0.5
                }
            })
            .sum::<f64>()
            / rows.len() as f64
    }

    #[test]
    fn backpropagation_agrees_with_finite_differences() {
        // Two hidden layers, sparse and dense inputs, errors inside and
        // outside the Huber loss's quadratic zone.
        let dense = [[1.0, 0.0, 0.0, 1.0, 0.0], [0.3, -0.7, 0.0, 0.9, 0.2], [0.0, 1.0, 1.0, 0.0, 0.5]];
        let owned: Vec<Sparse> = dense.iter().map(|x| sparse(x)).collect();
        let rows: Vec<&[(u32, f32)]> = owned.iter().map(Vec::as_slice).collect();
        let actions = [0u32, 2, 1];
        let y = [0.4, -2.5, 3.0];
        let n = rows.len();
        let h = 1e-3f32;
        // A finite difference across a ReLU's kink measures half a slope:
        // take the first seed whose hidden units all stay clear of theirs.
        let mut q = (1..50)
            .map(|seed| {
                let cfg = DqnConfig { layers: 2, hidden: 8, ..DqnConfig::default() };
                QNet::new(&cfg, 5, 3, &mut ChaCha8Rng::seed_from_u64(seed))
            })
            .find(|q| {
                let mut acts = q.online.scratch();
                q.online.forward(&rows, &mut acts);
                acts[..q.online.layers() - 1].iter().flatten().all(|a| *a == 0.0 || *a > 20.0 * h)
            })
            .expect("a well-conditioned seed");
        q.online.forward(&rows, &mut q.acts);
        let qv = q.acts[q.online.layers() - 1].clone();
        let mut d_out = vec![0.0; n * q.actions];
        for s in 0..n {
            let a = actions[s] as usize;
            let diff = qv[s * q.actions + a] - y[s];
            d_out[s * q.actions + a] = diff.clamp(-1.0, 1.0) / n as f32;
        }
        let mut g = Grads::zeros(&q.online);
        backward(&q.online, &rows, &q.acts, &d_out, &mut g, &mut Scratch::default());
        let numeric = |perturb: &dyn Fn(&mut Mlp, f32)| {
            let (mut plus, mut minus) = (q.online.clone(), q.online.clone());
            perturb(&mut plus, h);
            perturb(&mut minus, -h);
            (loss(&plus, &rows, &actions, &y) - loss(&minus, &rows, &actions, &y)) / (2.0 * f64::from(h))
        };
        let close = |analytic: f32, numeric: f64| (numeric - f64::from(analytic)).abs() < 1e-3 + 0.02 * numeric.abs();
        let mut checked = 0;
        for l in 0..q.online.layers() {
            for (k, analytic) in g.w[l].iter().enumerate() {
                let num = numeric(&|m, d| m.w[l][k] += d);
                assert!(close(*analytic, num), "layer {l} weight {k}: backprop {analytic}, finite differences {num}");
                checked += 1;
            }
            for (k, analytic) in g.b[l].iter().enumerate() {
                let num = numeric(&|m, d| m.b[l][k] += d);
                assert!(close(*analytic, num), "layer {l} bias {k}: backprop {analytic}, finite differences {num}");
                checked += 1;
            }
        }
        assert!(checked > 100);
        assert!(g.w[0].iter().any(|x| *x != 0.0), "the first layer learns");
    }

    #[test]
    fn the_avx2_passes_train_the_same_bits_as_the_portable_ones() {
        let run = |portable: bool| {
            let cfg = DqnConfig { hidden: 16, ..DqnConfig::default() };
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let mut q = QNet::new(&cfg, 30, 6, &mut rng);
            q.portable = portable;
            let mut replay = Replay::new(64, 2);
            let mut b = Batch::default();
            for step in 0..300u32 {
                let state: Vec<f32> = (0..30).map(|i| if (i * 7 + step) % 5 == 0 { 1.0 } else { 0.0 }).collect();
                let next: Vec<f32> = (0..60).map(|i| if (i * 3 + step) % 4 == 0 { 1.0 } else { 0.0 }).collect();
                replay.push(&state, step % 6, (step % 7) as f32 - 3.0, &next, &[true, step % 3 == 0], step % 50 == 49);
                replay.sample(8, &mut rng, &mut b);
                let y = targets(&q, &replay, &b, 0.9, 0.5);
                q.train(&replay, &b, &y);
                if step % 40 == 0 {
                    q.update_target();
                }
            }
            let bits = |m: &Mlp| m.w.iter().chain(&m.b).flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            (bits(&q.online), q.q_one(&[1.0; 30]).iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        };
        assert_eq!(run(true), run(false));
    }

    /// The bits a training run of a paper-sized network (two hidden layers of
    /// 64, a sparse one-hot input, three views) ends with, FNV-1a-hashed.
    /// The constant is what the passes gave before they kept their sums in
    /// registers (e.g. `git show 1500861:brain/src/rl/dqn.rs`): any change
    /// to the arithmetic's order shows here as a new hash.
    fn trained_bits_digest(portable: bool) -> u64 {
        let cfg = DqnConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (inputs, actions) = (675, 5);
        let mut q = QNet::new(&cfg, inputs, actions, &mut rng);
        q.portable = portable;
        let mut replay = Replay::new(512, 3);
        let mut b = Batch::default();
        let state = |k: u32| -> Vec<f32> {
            (0..inputs as u32).map(|i| if (i * 13 + k * 7).is_multiple_of(9) { 1.0 } else { 0.0 }).collect()
        };
        for step in 0..200u32 {
            let next: Vec<f32> = (0..3).flat_map(|v| state(step * 3 + v + 1)).collect();
            replay.push(
                &state(step),
                step % 5,
                (step % 7) as f32 - 3.0,
                &next,
                &[true, step % 3 == 0, true],
                step % 50 == 49,
            );
            replay.sample(32, &mut rng, &mut b);
            let y = targets(&q, &replay, &b, 0.99, 0.5);
            q.train(&replay, &b, &y);
            if step % 40 == 0 {
                q.update_target();
            }
        }
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let probe = q.q_one(&state(999));
        let m = &q.online;
        for x in m.w.iter().chain(&m.b).flatten().chain(&probe) {
            for byte in x.to_bits().to_le_bytes() {
                h = (h ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
            }
        }
        h
    }

    #[test]
    fn a_paper_sized_training_run_ends_with_the_same_bits_as_before() {
        for portable in [true, false] {
            assert_eq!(trained_bits_digest(portable), 1_460_845_292_916_341_204, "portable: {portable}");
        }
    }

    #[test]
    fn skipping_zero_inputs_computes_the_dense_product() {
        let mut q = net(6, 2);
        let x = [0.0, 1.0, 0.0, 0.0, 0.25, 0.0];
        let sparse = q.q_one(&x);
        // The dense product, by hand, output-major.
        let m = &q.online;
        let mut h = x.to_vec();
        for l in 0..m.layers() {
            let (i_n, o_n) = (m.sizes[l], m.sizes[l + 1]);
            let mut out = m.b[l].clone();
            for (o, out) in out.iter_mut().enumerate() {
                for (i, hi) in h.iter().enumerate().take(i_n) {
                    *out += hi * m.w[l][i * o_n + o];
                }
                if l + 1 < m.layers() {
                    *out = out.max(0.0);
                }
            }
            h = out;
        }
        for (a, b) in sparse.iter().zip(&h) {
            assert!((a - b).abs() < 1e-6, "{sparse:?} vs {h:?}");
        }
    }
}
