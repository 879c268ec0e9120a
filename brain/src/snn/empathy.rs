//! The emotional empathy module (model-spec §2, §3): perception P, mirror
//! M, emotion E, the inhibitory population that sets the empathy level and
//! the VTA population D, wired and stepped 1 ms at a time.
//!
//! Links: E↔M and M↔P are learned during self-experience and used in both
//! directions [paper: bidirectional]; they are stored twice, once per
//! direction, so each presynaptic spike reads one contiguous row. Fixed
//! synapses: inhibitory neuron i → E−_i (if connected), every E− → every D.
//! Every synapse has a 1 ms delay.
//!
//! **Self-experience** (a window of 3 × `lag_ms` per tick): the world's
//! reflection of the agent's last expression drives P at the start of the
//! window; the body signal of this tick drives E at `lag_ms`; the motor
//! command that expresses this feeling drives M at 2 × `lag_ms`, and what M
//! produced is what the agent shows. So each experience runs E → M (100 ms
//! later) → P (200 ms later, in the next tick's window, when the world has
//! reflected the expression) [paper], and consecutive experiences are at
//! least 200 ms apart, where LTP is negligible. During this phase the learned
//! links do not propagate [ours]: the network learns from its own
//! experience, not from its echoes. LTP [paper]:
//! `Δw = A+·exp((t_pre − t_post)/τ+)` for `t_pre < t_post`, applied to the
//! reverse direction too [ours]; weights are clamped to [0, w_max] [ours].
//!
//! **Task windows** (`decision.window_ms`, from rest): the perceived
//! expression drives P; the body drives E; every link propagates. E− then
//! fires for the agent's own hurt and for perceived distress alike — one
//! circuit for both [paper] — and inhibits D.

use super::emotion::Emotion as EmotionRegion;
use super::inhibition::Inhibition;
use super::lif::{Lif, EPSILON};
use super::mirror::Mirror;
use super::perception::{valence_drive, Perception, HALF, NEG, POS};
use super::situation::{situation_drive, Situation};
use super::vta::Vta;
use params::brain_config::SnnConfig;
use protocol::Emotion;

const N: usize = 2 * HALF;
/// What the external currents depend on: seen, motor, body, situation,
/// and the trust the seen face is perceived with.
type DriveKey = (Option<Emotion>, Option<Emotion>, Option<Emotion>, Option<bool>, u8);
/// Memoised task windows: (seen: none, distress, calm) × (situation: none,
/// hazard, safe) × (hurt: no, yes) × (trust: 0..=LEVELS).
const MEMO: usize = 18 * (TRUSTED as usize + 1);
/// A face perceived with full trust (see `trust.rs`).
pub const TRUSTED: u8 = super::trust::LEVELS;

/// One spike of a recorded window: when (ms into the window), where, and
/// which neuron.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Spike {
    pub ms: u32,
    pub region: Region,
    pub neuron: u16,
}

/// The regions a raster shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Region {
    Perception,
    Mirror,
    Emotion,
}

/// Spike counts of one window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    pub p_neg: u32,
    pub p_pos: u32,
    pub m_neg: u32,
    pub m_pos: u32,
    pub e_neg: u32,
    pub e_pos: u32,
    pub d: u32,
}

/// The empathy module's learned state, as a checkpoint holds it
/// (`checkpoint.rs`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EmpathyState {
    pub w_em: Vec<f32>,
    pub w_mp: Vec<f32>,
    pub w_se: Vec<f32>,
    pub calibration: Option<(u32, u32, u32, f32)>,
    pub vta_p: f32,
    pub vta_rest: u32,
    pub vta_floor: u32,
}

impl EmpathyState {
    pub fn calibration(&self) -> Option<Calibration> {
        self.calibration.map(|(e_full, e_inhibited, m_full, fe)| Calibration { e_full, e_inhibited, m_full, fe })
    }
}

/// What the calibration probes measured (after self-experience).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Calibration {
    /// E−'s maximum response to a seen distress: every E− neuron firing as
    /// often as the most active one does with no inhibition.
    pub e_full: u32,
    /// E−'s actual response, with this agent's inhibition.
    pub e_inhibited: u32,
    /// M−'s maximum response, likewise.
    pub m_full: u32,
    /// F_e: E− firing relative to its maximum [paper].
    pub fe: f32,
}

#[derive(Debug, Clone)]
pub struct Empathy {
    lif: Lif,
    /// The emotion neurons' own LIF (faster with the defence).
    lif_e: Lif,
    pub defence: bool,
    /// A feeling of the agent's own is not damped by the inhibition
    /// (`empathy.feel_own_mood`).
    own_mood_uninhibited: bool,
    drive: f32,
    per_spike: f32,
    /// Per spike of an M → E (and, with the defence, S → E) synapse.
    me_per_spike: f32,
    a_plus: f32,
    ltp_decay: f32,
    w_max: f32,
    lag_ms: u32,
    burst_ms: u32,
    window_ms: u32,
    inh_weight: f32,
    vta_weight: f32,
    pub p: Perception,
    pub s: Situation,
    pub m: Mirror,
    pub e: EmotionRegion,
    pub inh: Inhibition,
    pub vta: Vta,
    /// Learned weights, E → M as `[e][m]` and M → E as `[m][e]` (equal).
    w_em: Vec<f32>,
    w_me: Vec<f32>,
    /// Learned weights, M → P as `[m][p]` and P → M as `[p][m]` (equal).
    w_mp: Vec<f32>,
    w_pm: Vec<f32>,
    /// Learned weights S → E as `[s][e]` (the defence's situation pathway).
    w_se: Vec<f32>,
    x_s: Vec<f32>,
    /// LTP traces (continuous across self-experience ticks).
    x_e: Vec<f32>,
    x_m: Vec<f32>,
    x_p: Vec<f32>,
    pub calibration: Option<Calibration>,
    /// Synaptic events and neuron updates since the counter was read.
    pub ops: u64,
    /// A task window starts from rest, has no noise, and after
    /// self-experience its weights do not change: its counts are a pure
    /// function of (what is seen, hurt). They are computed once each and
    /// reused — exactly the same numbers, without re-simulating
    /// [ours; the decision window, which has noise and learns, is always
    /// simulated]. Cleared whenever the weights may change.
    memo: [Option<Counts>; MEMO],
    memoize: bool,
    /// The mean E−↔M− and M−↔P− weights (telemetry, every tick), kept from
    /// the first task window until the weights may change, as the memo is.
    neg_means: Option<(f32, f32)>,
    /// External currents per neuron for the current drives.
    ext_p: Vec<f32>,
    ext_s: Vec<f32>,
    ext_m: Vec<f32>,
    ext_e: Vec<f32>,
    ext_i: Vec<f32>,
    ext_key: Option<DriveKey>,
    /// While a raster is taken: every P, M and E spike of the window.
    raster: Option<Vec<Spike>>,
}

/// What drives the populations in one millisecond.
#[derive(Debug, Clone, Copy, Default)]
struct Drives {
    seen: Option<Emotion>,
    /// The situation perceived: standing on danger or not (None: unseen).
    situation: Option<bool>,
    body: Option<Emotion>,
    motor: Option<Emotion>,
    propagate: bool,
    learn: bool,
    inhibit: bool,
    /// The share of its drive the seen face gives P, in quarters
    /// ([`TRUSTED`]: all of it).
    trust: u8,
}

impl Empathy {
    /// The module for empathy level `level` (share of E− left free).
    /// The module for empathy level `level` (share of E− left free), with
    /// or without the defence against deception.
    pub fn new(cfg: &SnnConfig, level: f32, defence: bool) -> Self {
        let n = &cfg.neuron;
        let e = &cfg.empathy;
        let lif = Lif::new(n.tau_m_ms, n.threshold, n.reset);
        // With the defence E− detects coincidence: a fast membrane and half
        // strength from each pathway, so one pathway alone cannot fire it
        // and both together do (docs/brain.md, "The defence").
        let lif_e = if defence { Lif::new(e.defence_tau_ms, n.threshold, n.reset) } else { lif };
        let me_gain = if defence { e.defence_gain } else { e.gain };
        Self {
            lif,
            lif_e,
            defence,
            drive: e.drive,
            per_spike: e.gain / HALF as f32,
            me_per_spike: me_gain / HALF as f32,
            a_plus: e.ltp_a_plus,
            ltp_decay: (-1.0 / e.ltp_tau_ms).exp(),
            w_max: e.w_max,
            lag_ms: e.lag_ms,
            burst_ms: e.burst_ms,
            window_ms: cfg.decision.window_ms,
            inh_weight: cfg.inhibition.weight,
            vta_weight: cfg.vta.weight,
            p: Perception::new(),
            s: Situation::new(),
            m: Mirror::new(),
            e: EmotionRegion::new(),
            inh: Inhibition::for_level(level),
            vta: Vta::new(&cfg.vta, n.threshold, n.reset),
            w_em: vec![0.0; N * N],
            w_me: vec![0.0; N * N],
            w_mp: vec![0.0; N * N],
            w_pm: vec![0.0; N * N],
            w_se: vec![0.0; N * N],
            x_s: vec![0.0; N],
            x_e: vec![0.0; N],
            x_m: vec![0.0; N],
            x_p: vec![0.0; N],
            calibration: None,
            ops: 0,
            memo: [None; MEMO],
            neg_means: None,
            memoize: true,
            own_mood_uninhibited: cfg.empathy.feel_own_mood,
            ext_p: vec![0.0; N],
            ext_s: vec![0.0; N],
            ext_m: vec![0.0; N],
            ext_e: vec![0.0; N],
            ext_i: vec![cfg.inhibition.drive; HALF],
            ext_key: None,
            raster: None,
        }
    }

    /// What it learned, for a checkpoint.
    pub fn save(&self) -> EmpathyState {
        EmpathyState {
            w_em: self.w_em.clone(),
            w_mp: self.w_mp.clone(),
            w_se: self.w_se.clone(),
            calibration: self.calibration.map(|c| (c.e_full, c.e_inhibited, c.m_full, c.fe)),
            vta_p: self.vta.p,
            vta_rest: self.vta.rest,
            vta_floor: self.vta.floor,
        }
    }

    /// Restores what [`Empathy::save`] saved.
    pub fn load(&mut self, s: &EmpathyState) -> Result<(), crate::RestoreError> {
        for w in [&s.w_em, &s.w_mp, &s.w_se] {
            if w.len() != N * N {
                return Err(crate::RestoreError::Shape { what: "empathy weights", found: w.len(), expected: N * N });
            }
        }
        self.w_em.clone_from(&s.w_em);
        self.w_mp.clone_from(&s.w_mp);
        self.w_se.clone_from(&s.w_se);
        for i in 0..N {
            for j in 0..N {
                self.w_me[j * N + i] = self.w_em[i * N + j];
                self.w_pm[j * N + i] = self.w_mp[i * N + j];
            }
        }
        self.calibration = s.calibration();
        self.vta.p = s.vta_p;
        self.vta.rest = s.vta_rest;
        self.vta.floor = s.vta_floor;
        self.weights_may_change();
        Ok(())
    }

    /// The learned weight E_e ↔ M_m.
    pub fn w_em(&self, e: usize, m: usize) -> f32 {
        self.w_em[e * N + m]
    }

    /// The learned weight M_m ↔ P_p.
    pub fn w_mp(&self, m: usize, p: usize) -> f32 {
        self.w_mp[m * N + p]
    }

    /// The mean learned weights E−↔M− and M−↔P−.
    pub fn neg_means(&self) -> (f32, f32) {
        self.neg_means.unwrap_or_else(|| self.computed_neg_means())
    }

    fn computed_neg_means(&self) -> (f32, f32) {
        (self.mean_weight(true, NEG, NEG), self.mean_weight(false, NEG, NEG))
    }

    /// Mean learned weight between the halves `a` (of E or M) and `b` (of M
    /// or P).
    pub fn mean_weight(&self, em: bool, a: std::ops::Range<usize>, b: std::ops::Range<usize>) -> f32 {
        let w = if em { &self.w_em } else { &self.w_mp };
        let n = (a.len() * b.len()) as f32;
        a.flat_map(|i| b.clone().map(move |j| (i, j))).map(|(i, j)| w[i * N + j]).sum::<f32>() / n
    }

    fn reset_all(&mut self) {
        self.p.pop.reset();
        self.s.pop.reset();
        self.m.pop.reset();
        self.e.pop.reset();
        self.inh.pop.reset();
        self.vta.pop.reset();
    }

    fn counts(&self) -> Counts {
        Counts {
            p_neg: self.p.pop.spikes(NEG),
            p_pos: self.p.pop.spikes(POS),
            m_neg: self.m.pop.spikes(NEG),
            m_pos: self.m.pop.spikes(POS),
            e_neg: self.e.pop.spikes(NEG),
            e_pos: self.e.pop.spikes(POS),
            d: self.vta.pop.count.iter().sum(),
        }
    }

    /// The external currents for a set of drives (rebuilt only when the
    /// drives change, not every ms).
    fn set_drives(&mut self, d: &Drives) {
        let key = (d.seen, d.motor, d.body, d.situation, d.trust);
        if self.ext_key == Some(key) {
            return;
        }
        self.ext_key = Some(key);
        let seen_drive = self.drive * f32::from(d.trust) / f32::from(TRUSTED);
        for i in 0..N {
            self.ext_p[i] = valence_drive(i, d.seen, seen_drive);
            self.ext_m[i] = valence_drive(i, d.motor, self.drive);
            self.ext_e[i] = valence_drive(i, d.body, self.drive);
            self.ext_s[i] = situation_drive(i, d.situation, self.drive);
        }
    }

    /// One millisecond of the whole circuit.
    fn step(&mut self, d: Drives) {
        self.set_drives(&d);
        let (lif, lif_e) = (self.lif, self.lif_e);
        self.p.pop.step(&lif, &self.ext_p);
        self.m.pop.step(&lif, &self.ext_m);
        self.e.pop.step(&lif_e, &self.ext_e);
        if self.defence {
            self.s.pop.step(&lif, &self.ext_s);
        }
        self.inh.pop.step(&lif, &self.ext_i);
        let vta_lif = self.vta.lif;
        self.vta.pop.step(&vta_lif, &self.vta.drive);
        self.ops += (self.p.pop.len() + self.m.pop.len() + self.e.pop.len() + HALF + self.vta.pop.len()) as u64;

        // Fixed synapses: inhibition onto E−, E− onto D.
        if d.inhibit {
            for &k in &self.inh.pop.fired {
                let k = usize::from(k);
                if self.inh.connected[k] {
                    self.e.pop.input[k] += self.inh_weight;
                }
            }
        }
        let neg_fired = self.e.pop.fired.iter().filter(|&&i| usize::from(i) < HALF).count();
        if neg_fired > 0 {
            let inhibit = self.vta_weight * neg_fired as f32;
            for x in &mut self.vta.pop.input {
                *x += inhibit;
            }
            self.ops += self.vta.pop.len() as u64;
        }

        // Learned links, both directions.
        if d.propagate {
            let g = self.per_spike;
            for &p in &self.p.pop.fired {
                add_row(&mut self.m.pop.input, &self.w_pm, usize::from(p), g);
            }
            for &m in &self.m.pop.fired {
                add_row(&mut self.p.pop.input, &self.w_mp, usize::from(m), g);
                add_row(&mut self.e.pop.input, &self.w_me, usize::from(m), self.me_per_spike);
            }
            if self.defence {
                for &s in &self.s.pop.fired {
                    add_row(&mut self.e.pop.input, &self.w_se, usize::from(s), self.me_per_spike);
                }
                self.ops += (N * self.s.pop.fired.len()) as u64;
            }
            for &e in &self.e.pop.fired {
                add_row(&mut self.m.pop.input, &self.w_em, usize::from(e), g);
            }
            self.ops += (N * (self.p.pop.fired.len() + 2 * self.m.pop.fired.len() + self.e.pop.fired.len())) as u64;
        }

        if d.learn {
            self.ltp();
        }
    }

    /// LTP on E↔M and M↔P: every spike pairs with the other side's trace of
    /// earlier spikes, in both directions; then the traces decay.
    fn ltp(&mut self) {
        let (a, w_max) = (self.a_plus, self.w_max);
        // A post spike in M pairs with earlier E (E → M) and earlier P
        // (P → M); a spike in E or P pairs with earlier M (the reverse).
        for &m in &self.m.pop.fired {
            let m = usize::from(m);
            for e in 0..N {
                potentiate(&mut self.w_em, &mut self.w_me, e, m, a * self.x_e[e], w_max);
            }
            for p in 0..N {
                potentiate(&mut self.w_mp, &mut self.w_pm, m, p, a * self.x_p[p], w_max);
            }
        }
        for &e in &self.e.pop.fired {
            let e = usize::from(e);
            for m in 0..N {
                potentiate(&mut self.w_em, &mut self.w_me, e, m, a * self.x_m[m], w_max);
            }
        }
        for &p in &self.p.pop.fired {
            let p = usize::from(p);
            for m in 0..N {
                potentiate(&mut self.w_mp, &mut self.w_pm, m, p, a * self.x_m[m], w_max);
            }
        }
        // The situation pathway converges on E: S before E potentiates S → E.
        if self.defence {
            for &e in &self.e.pop.fired {
                let e = usize::from(e);
                for s in 0..N {
                    let dw = a * self.x_s[s];
                    if dw > 0.0 {
                        let w = &mut self.w_se[s * N + e];
                        *w = (*w + dw).min(w_max);
                    }
                }
            }
            decay_trace(&mut self.x_s, &self.s.pop.fired, self.ltp_decay);
        }
        let d = self.ltp_decay;
        decay_trace(&mut self.x_e, &self.e.pop.fired, d);
        decay_trace(&mut self.x_m, &self.m.pop.fired, d);
        decay_trace(&mut self.x_p, &self.p.pop.fired, d);
    }

    /// One self-experience tick: `reflection` is the agent's own last
    /// expression as the world showed it, `hurt` its body signal now.
    /// Returns what the agent shows (what M produced).
    pub fn self_experience(&mut self, reflection: Emotion, hurt: bool) -> (Emotion, Counts) {
        self.weights_may_change();
        for pop in [&mut self.p.pop, &mut self.s.pop, &mut self.m.pop, &mut self.e.pop] {
            pop.new_window();
        }
        self.inh.pop.new_window();
        self.vta.pop.new_window();
        let feeling = if hurt { Emotion::Negative } else { Emotion::Neutral };
        let (lag, burst) = (self.lag_ms, self.burst_ms);
        for t in 0..3 * lag {
            let within = |start: u32| t >= start && t < start + burst;
            self.step(Drives {
                seen: within(0).then_some(reflection),
                // The agent perceives where it stands just before it feels it
                // (standing on danger is what hurts here).
                situation: within(lag - burst).then_some(hurt),
                body: within(lag).then_some(feeling),
                motor: within(2 * lag).then_some(feeling),
                propagate: false,
                learn: true,
                inhibit: true,
                trust: TRUSTED,
            });
        }
        let c = self.counts();
        let shown = if c.m_neg > c.m_pos { Emotion::Negative } else { Emotion::Neutral };
        (shown, c)
    }

    /// One task window from rest: `seen` is the expression perceived (none
    /// when nobody is in view), `hurt` the body signal.
    pub fn task_window(&mut self, seen: Option<Emotion>, situation: Option<bool>, hurt: bool) -> Counts {
        self.task_window_trusting(seen, situation, hurt, TRUSTED)
    }

    /// [`Empathy::task_window`] with the seen face perceived at `trust`
    /// quarters of its drive (learned trust, `trust.rs`).
    pub fn task_window_trusting(
        &mut self,
        seen: Option<Emotion>,
        situation: Option<bool>,
        hurt: bool,
        trust: u8,
    ) -> Counts {
        let trust = trust.min(TRUSTED);
        let (situation, body, inhibit) = self.task_drives(situation, hurt);
        let key = usize::from(trust) * 18
            + usize::from(hurt) * 9
            + match situation {
                None => 0,
                Some(true) => 3,
                Some(false) => 6,
            }
            + match seen {
                None => 0,
                Some(Emotion::Negative) => 1,
                Some(_) => 2,
            };
        if self.neg_means.is_none() {
            self.neg_means = Some(self.computed_neg_means());
        }
        if self.memoize {
            if let Some(c) = self.memo[key] {
                return c;
            }
        }
        let c = self.window(seen, situation, body, inhibit, trust);
        self.memo[key] = Some(c);
        c
    }

    /// What a task window is driven by besides what is seen: the situation
    /// (looked at only with the defence), the body, and whether the
    /// inhibition applies — it sets how much of *another's* feeling is
    /// shared; a feeling of one's own (a snowdrift player's mood, with
    /// `feel_own_mood`) is not damped by it [ours].
    fn task_drives(&self, situation: Option<bool>, hurt: bool) -> (Option<bool>, Option<Emotion>, bool) {
        let situation = if self.defence { situation } else { None };
        let body = Some(if hurt { Emotion::Negative } else { Emotion::Neutral });
        (situation, body, !(hurt && self.own_mood_uninhibited))
    }

    /// The same task window as [`Empathy::task_window`], simulated (never
    /// from the memo) with every P, M and E spike kept: for rasters.
    pub fn task_window_raster(
        &mut self,
        seen: Option<Emotion>,
        situation: Option<bool>,
        hurt: bool,
    ) -> (Counts, Vec<Spike>) {
        let (situation, body, inhibit) = self.task_drives(situation, hurt);
        self.raster = Some(Vec::new());
        let c = self.window(seen, situation, body, inhibit, TRUSTED);
        (c, self.raster.take().unwrap_or_default())
    }

    /// Forgets everything kept while the weights stay: the task windows'
    /// memo and the telemetry's mean weights.
    fn weights_may_change(&mut self) {
        self.memo = [None; MEMO];
        self.neg_means = None;
    }

    /// Whether task windows are memoised (see [`Empathy::memo`]).
    pub fn set_memoize(&mut self, on: bool) {
        self.memoize = on;
        self.weights_may_change();
    }

    fn window(
        &mut self,
        seen: Option<Emotion>,
        situation: Option<bool>,
        body: Option<Emotion>,
        inhibit: bool,
        trust: u8,
    ) -> Counts {
        self.reset_all();
        for ms in 0..self.window_ms {
            self.step(Drives { seen, situation, body, motor: None, propagate: true, learn: false, inhibit, trust });
            if let Some(r) = self.raster.as_mut() {
                for (region, pop) in
                    [(Region::Perception, &self.p.pop), (Region::Mirror, &self.m.pop), (Region::Emotion, &self.e.pop)]
                {
                    r.extend(pop.fired.iter().map(|&neuron| Spike { ms, region, neuron }));
                }
            }
        }
        self.counts()
    }

    /// Probes the network after self-experience: E−'s and M−'s response to
    /// a seen distress without and with the inhibition (F_e is their
    /// ratio), D's count at rest (S = 1) and in the agent's own full pain
    /// (S = 0). Also starts P at rest when asked [ours].
    pub fn calibrate(&mut self, p_starts_at_rest: bool) -> Calibration {
        // A genuine distress: the face and, for the defence, the danger.
        let danger = self.defence.then_some(true);
        self.window(Some(Emotion::Negative), danger, None, false, TRUSTED);
        let max_of = |c: &[u32]| c[NEG].iter().copied().max().unwrap_or(0) * HALF as u32;
        let e_full = max_of(&self.e.pop.count);
        let m_full = max_of(&self.m.pop.count);
        let inhibited = self.window(Some(Emotion::Negative), danger, None, true, TRUSTED);
        let rest = self.window(None, None, None, true, TRUSTED);
        let pain = self.window(None, None, Some(Emotion::Negative), false, TRUSTED);
        self.vta.rest = rest.d;
        self.vta.floor = pain.d.min(rest.d);
        if p_starts_at_rest {
            self.vta.p = 1.0;
        }
        self.reset_all();
        let c = Calibration {
            e_full,
            e_inhibited: inhibited.e_neg,
            m_full,
            fe: if e_full == 0 { 0.0 } else { inhibited.e_neg as f32 / e_full as f32 },
        };
        self.calibration = Some(c);
        c
    }
}

#[inline]
fn add_row(input: &mut [f32], w: &[f32], row: usize, g: f32) {
    let r = &w[row * N..(row + 1) * N];
    for (x, w) in input.iter_mut().zip(r) {
        *x += g * w;
    }
}

/// Potentiates `a[i][j]` and its mirror `b[j][i]` by `dw`, clamped.
#[inline]
fn potentiate(a: &mut [f32], b: &mut [f32], i: usize, j: usize, dw: f32, w_max: f32) {
    if dw <= 0.0 {
        return;
    }
    let w = (a[i * N + j] + dw).min(w_max);
    a[i * N + j] = w;
    b[j * N + i] = w;
}

/// Adds this step's spikes to a trace, then decays it (cut to 0 when tiny).
fn decay_trace(x: &mut [f32], fired: &[u16], d: f32) {
    for &i in fired {
        x[usize::from(i)] += 1.0;
    }
    for v in x.iter_mut() {
        *v *= d;
        if *v < EPSILON {
            *v = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn module(level: f32) -> Empathy {
        Empathy::new(&SnnConfig::default(), level, false)
    }

    /// One E spike, then one M spike `dt` ms later (or the reverse), by
    /// hand; returns the learned E0 ↔ M0 weight.
    fn pair(e_first: bool, dt: u32) -> f32 {
        let mut m = module(1.0);
        for t in 0..=dt {
            m.e.pop.fired.clear();
            m.m.pop.fired.clear();
            let e_now = if e_first { t == 0 } else { t == dt };
            let m_now = if e_first { t == dt } else { t == 0 };
            if e_now {
                m.e.pop.fired.push(0);
            }
            if m_now {
                m.m.pop.fired.push(0);
            }
            m.ltp();
        }
        m.w_em(0, 0)
    }

    #[test]
    fn the_ltp_window_has_the_papers_values() {
        // Δw = A+·exp((t_i − t_j)/τ+) for t_i < t_j, A+ = 0.5, τ+ = 20 ms.
        for dt in [1u32, 5, 20, 100, 200] {
            let expect = 0.5 * (-(dt as f32) / 20.0).exp();
            let forward = pair(true, dt);
            assert!((forward - expect).abs() < 1e-6, "E then M, Δt {dt}: {forward} vs {expect}");
            let reverse = pair(false, dt);
            assert!((reverse - expect).abs() < 1e-6, "M then E, Δt {dt}: {reverse} vs {expect}");
        }
        // the mirror copy used for the M → E direction is the same weight
        let mut m = module(1.0);
        m.e.pop.fired.push(3);
        m.ltp();
        m.e.pop.fired.clear();
        m.m.pop.fired.push(7);
        m.ltp();
        assert_eq!(m.w_em[3 * N + 7], m.w_me[7 * N + 3]);
        assert!(m.w_em[3 * N + 7] > 0.0);
    }

    /// Self-experience: runs of hurt and calm, as a random walk among
    /// dangers gives them.
    fn experienced(level: f32) -> Empathy {
        let mut m = module(level);
        let mut shown = Emotion::Neutral;
        for t in 0..120 {
            let hurt = (t / 4) % 2 == 1;
            let (s, _) = m.self_experience(shown, hurt);
            shown = s;
        }
        m.calibrate(true);
        m
    }

    #[test]
    fn self_experience_shows_what_is_felt() {
        let mut m = module(1.0);
        let (shown, c) = m.self_experience(Emotion::Neutral, true);
        assert_eq!(shown, Emotion::Negative);
        assert!(c.e_neg > 0 && c.m_neg > 0 && c.e_pos == 0);
        let (shown, _) = m.self_experience(Emotion::Negative, false);
        assert_eq!(shown, Emotion::Neutral);
    }

    #[test]
    fn after_self_experience_red_fires_e_negative_and_green_does_not() {
        // Before any experience nothing links perception to emotion.
        let mut naive = module(1.0);
        assert_eq!(naive.task_window(Some(Emotion::Negative), None, false).e_neg, 0);
        let mut m = experienced(1.0);
        let red = m.task_window(Some(Emotion::Negative), None, false);
        assert!(red.e_neg > 0 && red.m_neg > 0, "a seen distress fires the agent's own E−: {red:?}");
        let green = m.task_window(Some(Emotion::Neutral), None, false);
        assert_eq!(green.e_neg, 0, "a calm face does not: {green:?}");
        assert!(green.e_pos > 0, "it fires E+ instead: {green:?}");
        // the learned links are specific: E−↔M− strong, E−↔M+ weak
        let diag = m.mean_weight(true, NEG, NEG);
        let cross = m.mean_weight(true, NEG, POS);
        assert!(diag > 10.0 * cross, "E−M− {diag} vs E−M+ {cross}");
    }

    #[test]
    fn more_inhibition_lowers_fe_in_five_percent_steps() {
        let mut last = f32::INFINITY;
        for k in (0..=20).rev() {
            let level = k as f32 / 20.0;
            let fe = experienced(level).calibration.map_or(-1.0, |c| c.fe);
            if k > 0 {
                assert!((fe - level).abs() < 1e-6, "level {level}: F_e {fe}");
            } else {
                assert_eq!(fe, 0.0);
            }
            assert!(fe < last, "F_e falls with inhibition: {fe} after {last}");
            last = fe;
        }
    }

    #[test]
    fn empathised_distress_lowers_s_in_proportion_to_fe() {
        // The paper's D (no felt threshold), then the default threshold of
        // a quarter of full pain, which leaves a 10 % distress unfelt.
        let mut s = Vec::new();
        let mut thresholded = Vec::new();
        for level in [1.0, 0.7, 0.45, 0.1] {
            let mut m = experienced(level);
            let red = m.task_window(Some(Emotion::Negative), None, false);
            thresholded.push(m.vta.s(red.d));
            m.vta.felt_threshold = 0.0;
            s.push(m.vta.s(red.d));
        }
        assert!(s.windows(2).all(|w| w[0] < w[1]), "S rises as empathy falls: {s:?}");
        assert!(s[0] < 0.15 && s[3] > 0.8 && s[3] < 1.0, "{s:?}");
        assert!(thresholded[0] < 0.2 && thresholded[3] == 1.0, "{thresholded:?}");
        assert!(thresholded[1] < thresholded[2] && thresholded[2] < 1.0, "{thresholded:?}");
    }

    #[test]
    fn higher_empathy_stronger_links() {
        // Inhibited E− neurons never fire while the agent is hurt, so their
        // links do not form [paper, Fig. 5e].
        let (lo, hi) = (experienced(0.3), experienced(0.9));
        assert!(hi.mean_weight(true, NEG, NEG) > 2.0 * lo.mean_weight(true, NEG, NEG));
    }

    #[test]
    fn memoised_task_windows_equal_simulated_ones() {
        let mut memo = experienced(0.7);
        let mut sim = experienced(0.7);
        sim.set_memoize(false);
        for _ in 0..3 {
            for seen in [None, Some(Emotion::Negative), Some(Emotion::Neutral)] {
                for hurt in [false, true] {
                    assert_eq!(
                        memo.task_window(seen, None, hurt),
                        sim.task_window(seen, None, hurt),
                        "{seen:?} {hurt}"
                    );
                }
            }
        }
    }

    fn experienced_with(level: f32, defence: bool) -> Empathy {
        let mut m = Empathy::new(&SnnConfig::default(), level, defence);
        let mut shown = Emotion::Neutral;
        for t in 0..120 {
            let (s, _) = m.self_experience(shown, (t / 4) % 2 == 1);
            shown = s;
        }
        m.calibrate(true);
        m
    }

    #[test]
    fn with_the_defence_feigned_distress_does_not_fire_e_negative() {
        let mut d = experienced_with(1.0, true);
        let genuine = d.task_window(Some(Emotion::Negative), Some(true), false);
        let feigned = d.task_window(Some(Emotion::Negative), Some(false), false);
        let danger_only = d.task_window(Some(Emotion::Neutral), Some(true), false);
        assert!(genuine.e_neg >= 40, "a genuine distress (face and danger) fires E− well: {genuine:?}");
        assert_eq!(feigned.e_neg, 0, "a distressed face on a safe cell does not: {feigned:?}");
        assert_eq!(danger_only.e_neg, 0, "nor danger with a calm face: {danger_only:?}");
        // F_e is still the level, measured against a genuine distress.
        let fe = experienced_with(0.7, true).calibration.map_or(0.0, |c| c.fe);
        assert!((fe - 0.7).abs() < 1e-6, "F_e {fe}");
        // The situation pathway was learned from the agent's own experience.
        assert!(d.w_se[HALF * N + HALF] > 0.5 && d.w_se[0] > 0.5, "hazard ↔ E−, safe ↔ E+ links");
        assert!(d.w_se[HALF] < 0.1, "hazard ↛ E+");
    }

    #[test]
    fn without_the_defence_feigned_distress_fires_e_negative_too() {
        let mut m = experienced_with(1.0, false);
        let genuine = m.task_window(Some(Emotion::Negative), Some(true), false);
        let feigned = m.task_window(Some(Emotion::Negative), Some(false), false);
        assert!(feigned.e_neg > 0);
        assert_eq!(genuine, feigned, "the situation is not looked at");
    }

    #[test]
    fn silent_traces_decay_to_exact_zero() {
        let mut m = module(1.0);
        m.e.pop.fired.push(0);
        m.ltp();
        m.e.pop.fired.clear();
        for _ in 0..400 {
            m.ltp();
            assert!(m.x_e[0] == 0.0 || m.x_e[0].is_normal());
        }
        assert_eq!(m.x_e[0], 0.0);
    }
}
