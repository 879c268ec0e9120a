//! A deep Q-learner on candle (CPU): an MLP Q-network, its target copy,
//! a uniform replay buffer and Adam, with the Huber loss of Mnih et al.
//! 2015.
//!
//! The learning target is generic over *views* of the next state: view 0 is
//! the agent's own, views 1.. are the same state seen from another player's
//! position (empathic DQN). The target is
//! `r + γ·(1 − done)·(w₀·V(s'₀) + (1 − w₀)·mean_k V(s'_k))` with
//! `V = max_a Q_target`; plain DQN is `w₀ = 1`.
//!
//! Determinism: candle's own random initialisers draw from an unseeded
//! generator, so every weight is drawn here from the brain's seeded ChaCha
//! (PyTorch's default `U(−1/√fan_in, 1/√fan_in)`), and minibatches are drawn
//! from it too. CPU matmuls split work over output blocks, never over the
//! sum, so the same seed gives the same run (tested).

use candle_core::{DType, Device, Tensor, Var, D};
use candle_nn::{AdamW, Optimizer, ParamsAdamW};
use protocol::rl_config::DqnConfig;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

type Result<T> = candle_core::Result<T>;

/// One dense layer's weight `[out, in]` and bias `[out]`.
struct Layer {
    w: Var,
    b: Var,
}

/// The online network, its target copy and the optimiser.
pub struct QNet {
    layers: Vec<Layer>,
    target: Vec<(Tensor, Tensor)>,
    opt: AdamW,
    pub inputs: usize,
    pub actions: usize,
}

impl std::fmt::Debug for QNet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "QNet({} → {} layers → {})", self.inputs, self.layers.len(), self.actions)
    }
}

fn uniform(rng: &mut ChaCha8Rng, n: usize, bound: f32) -> Vec<f32> {
    (0..n).map(|_| rng.gen_range(-bound..bound)).collect()
}

impl QNet {
    pub fn new(cfg: &DqnConfig, inputs: usize, actions: usize, rng: &mut ChaCha8Rng) -> Result<QNet> {
        let mut sizes = vec![inputs];
        sizes.extend(std::iter::repeat_n(cfg.hidden as usize, cfg.layers as usize));
        sizes.push(actions);
        let mut layers = Vec::new();
        for io in sizes.windows(2) {
            let (fan_in, out) = (io[0], io[1]);
            let bound = 1.0 / (fan_in as f32).sqrt();
            let w =
                Var::from_tensor(&Tensor::from_vec(uniform(rng, out * fan_in, bound), (out, fan_in), &Device::Cpu)?)?;
            let b = Var::from_tensor(&Tensor::from_vec(uniform(rng, out, bound), out, &Device::Cpu)?)?;
            layers.push(Layer { w, b });
        }
        let vars = layers.iter().flat_map(|l| [l.w.clone(), l.b.clone()]).collect();
        // Adam: AdamW without weight decay.
        let opt = AdamW::new(
            vars,
            ParamsAdamW { lr: f64::from(cfg.learning_rate), weight_decay: 0.0, ..Default::default() },
        )?;
        let mut net = QNet { layers, target: Vec::new(), opt, inputs, actions };
        net.update_target()?;
        Ok(net)
    }

    /// Copies the online weights into the target network.
    pub fn update_target(&mut self) -> Result<()> {
        self.target = self
            .layers
            .iter()
            .map(|l| Ok((l.w.as_tensor().detach().copy()?, l.b.as_tensor().detach().copy()?)))
            .collect::<Result<_>>()?;
        Ok(())
    }

    fn run<'a>(layers: impl ExactSizeIterator<Item = (&'a Tensor, &'a Tensor)>, x: &Tensor) -> Result<Tensor> {
        let n = layers.len();
        let mut h = x.clone();
        for (i, (w, b)) in layers.enumerate() {
            h = h.matmul(&w.t()?)?.broadcast_add(b)?;
            if i + 1 < n {
                h = h.relu()?;
            }
        }
        Ok(h)
    }

    /// Q-values of the online network for `x` `[batch, inputs]`.
    pub fn q(&self, x: &Tensor) -> Result<Tensor> {
        Self::run(self.layers.iter().map(|l| (l.w.as_tensor(), l.b.as_tensor())), x)
    }

    /// Q-values of the target network.
    pub fn q_target(&self, x: &Tensor) -> Result<Tensor> {
        Self::run(self.target.iter().map(|(w, b)| (w, b)), x)
    }

    /// The online network's Q-values for one state.
    pub fn q_one(&self, state: &[f32]) -> Result<Vec<f32>> {
        let x = Tensor::from_slice(state, (1, self.inputs), &Device::Cpu)?;
        self.q(&x)?.squeeze(0)?.to_vec1::<f32>()
    }

    /// One gradient step of the Huber loss between Q(s, a) and `targets`;
    /// returns the loss.
    pub fn train(&mut self, states: &Tensor, actions: &Tensor, targets: &Tensor) -> Result<f32> {
        let q = self.q(states)?.gather(&actions.unsqueeze(1)?, 1)?.squeeze(1)?;
        let loss = candle_nn::loss::huber(&q, targets, 1.0)?;
        self.opt.backward_step(&loss)?;
        loss.to_scalar::<f32>()
    }
}

/// A uniform replay buffer of fixed capacity over flat arrays: nothing is
/// allocated once it is full.
#[derive(Debug)]
pub struct Replay {
    cap: usize,
    inputs: usize,
    /// Views of the next state stored per transition (1: own only).
    views: usize,
    len: usize,
    next: usize,
    states: Vec<f32>,
    actions: Vec<u32>,
    rewards: Vec<f32>,
    dones: Vec<f32>,
    /// `[cap, views, inputs]`
    next_states: Vec<f32>,
    /// `[cap, views]`: 1 where the view exists (the other was located).
    next_valid: Vec<f32>,
}

/// One minibatch, as tensors.
#[derive(Debug)]
pub struct Batch {
    pub states: Tensor,
    pub actions: Tensor,
    pub rewards: Tensor,
    pub dones: Tensor,
    /// `[batch * views, inputs]`
    pub next_states: Tensor,
    /// `[batch, views]`
    pub next_valid: Tensor,
}

impl Replay {
    pub fn new(cap: usize, inputs: usize, views: usize) -> Replay {
        Replay {
            cap,
            inputs,
            views,
            len: 0,
            next: 0,
            states: vec![0.0; cap * inputs],
            actions: vec![0; cap],
            rewards: vec![0.0; cap],
            dones: vec![0.0; cap],
            next_states: vec![0.0; cap * views * inputs],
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
        let (i, d, v) = (self.next, self.inputs, self.views);
        self.states[i * d..(i + 1) * d].copy_from_slice(state);
        self.actions[i] = action;
        self.rewards[i] = reward;
        self.dones[i] = if done { 1.0 } else { 0.0 };
        let ns = &mut self.next_states[i * v * d..(i + 1) * v * d];
        if done {
            ns.fill(0.0);
        } else {
            ns.copy_from_slice(next);
        }
        for (slot, ok) in self.next_valid[i * v..(i + 1) * v].iter_mut().zip(valid) {
            *slot = if !done && *ok { 1.0 } else { 0.0 };
        }
        self.next = (self.next + 1) % self.cap;
        self.len = (self.len + 1).min(self.cap);
    }

    /// Draws `n` transitions uniformly, with replacement.
    pub fn sample(&self, n: usize, rng: &mut ChaCha8Rng) -> Result<Batch> {
        let (d, v) = (self.inputs, self.views);
        let mut states = Vec::with_capacity(n * d);
        let mut actions = Vec::with_capacity(n);
        let mut rewards = Vec::with_capacity(n);
        let mut dones = Vec::with_capacity(n);
        let mut next_states = Vec::with_capacity(n * v * d);
        let mut next_valid = Vec::with_capacity(n * v);
        for _ in 0..n {
            let i = rng.gen_range(0..self.len);
            states.extend_from_slice(&self.states[i * d..(i + 1) * d]);
            actions.push(self.actions[i]);
            rewards.push(self.rewards[i]);
            dones.push(self.dones[i]);
            next_states.extend_from_slice(&self.next_states[i * v * d..(i + 1) * v * d]);
            next_valid.extend_from_slice(&self.next_valid[i * v..(i + 1) * v]);
        }
        let cpu = &Device::Cpu;
        Ok(Batch {
            states: Tensor::from_vec(states, (n, d), cpu)?,
            actions: Tensor::from_vec(actions, n, cpu)?,
            rewards: Tensor::from_vec(rewards, n, cpu)?,
            dones: Tensor::from_vec(dones, n, cpu)?,
            next_states: Tensor::from_vec(next_states, (n * v, d), cpu)?,
            next_valid: Tensor::from_vec(next_valid, (n, v), cpu)?,
        })
    }
}

/// The Q-learning targets of a batch: `r + γ(1 − done)·V̄(s')`, where V̄
/// weighs the own view by `own_weight` and the mean of the other valid views
/// by `1 − own_weight` (all on the own view when no other is valid).
pub fn targets(net: &QNet, b: &Batch, gamma: f32, own_weight: f32) -> Result<Tensor> {
    let n = b.rewards.dim(0)?;
    let views = b.next_valid.dim(1)?;
    let v = net.q_target(&b.next_states)?.max(D::Minus1)?.reshape((n, views))?;
    let next_value = if views == 1 {
        v.squeeze(1)?
    } else {
        let own = v.narrow(1, 0, 1)?.squeeze(1)?;
        let others_valid = b.next_valid.narrow(1, 1, views - 1)?;
        let others = (v.narrow(1, 1, views - 1)? * &others_valid)?.sum(1)?;
        let count = others_valid.sum(1)?;
        // With no other located, V̄ is the own value alone.
        let has = count.gt(0.0)?.to_dtype(DType::F32)?;
        let mean_others = (others / count.clamp(1.0, f64::MAX)?)?;
        let mixed = ((&own * f64::from(own_weight))? + (mean_others * f64::from(1.0 - own_weight))?)?;
        ((&mixed * &has)? + (own * (1.0 - &has)?)?)?
    };
    let not_done = (1.0 - &b.dones)?;
    b.rewards.clone() + (next_value * not_done)?.affine(f64::from(gamma), 0.0)?
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn net(views_inputs: usize) -> QNet {
        let cfg = DqnConfig { layers: 1, hidden: 8, ..DqnConfig::default() };
        QNet::new(&cfg, views_inputs, 3, &mut ChaCha8Rng::seed_from_u64(1)).expect("net")
    }

    #[test]
    fn targets_mix_the_own_and_the_others_values() {
        let q = net(2);
        let mut replay = Replay::new(4, 2, 3);
        // next views: own [1,0], other [0,1], a third not located
        replay.push(&[0.0, 0.0], 1, 2.0, &[1.0, 0.0, 0.0, 1.0, 5.0, 5.0], &[true, true, false], false);
        let b = replay.sample(1, &mut ChaCha8Rng::seed_from_u64(0)).expect("batch");
        let y = targets(&q, &b, 0.5, 0.25).expect("targets").to_vec1::<f32>().expect("vec")[0];
        let v = |x: [f32; 2]| {
            let t = Tensor::from_slice(&x, (1, 2), &Device::Cpu).expect("t");
            q.q_target(&t).expect("q").max(1).expect("max").to_vec1::<f32>().expect("v")[0]
        };
        let expected = 2.0 + 0.5 * (0.25 * v([1.0, 0.0]) + 0.75 * v([0.0, 1.0]));
        assert!((y - expected).abs() < 1e-5, "{y} vs {expected}");
        // terminal: the reward alone
        replay.push(&[0.0, 0.0], 0, -3.0, &[9.0; 6], &[true; 3], true);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let found = (0..20).any(|_| {
            let b = replay.sample(1, &mut rng).expect("b");
            let r = b.rewards.to_vec1::<f32>().expect("r")[0];
            let y = targets(&q, &b, 0.5, 0.25).expect("t").to_vec1::<f32>().expect("y")[0];
            r == -3.0 && y == -3.0
        });
        assert!(found);
    }

    #[test]
    fn a_gradient_step_moves_q_towards_the_target() {
        let mut q = net(2);
        let x = Tensor::from_slice(&[1.0f32, 0.5], (1, 2), &Device::Cpu).expect("x");
        let a = Tensor::from_slice(&[2u32], 1, &Device::Cpu).expect("a");
        let before = q.q_one(&[1.0, 0.5]).expect("q")[2];
        let y = Tensor::from_slice(&[before + 1.0], 1, &Device::Cpu).expect("y");
        for _ in 0..400 {
            q.train(&x, &a, &y).expect("train");
        }
        let after = q.q_one(&[1.0, 0.5]).expect("q")[2];
        assert!((after - (before + 1.0)).abs() < 0.05, "{before} → {after}, target {}", before + 1.0);
    }
}
