//! The whole spiking brain, fed observations by hand.

use super::*;
use params::brain_config::StateEncoding;
use protocol::{Cell, Size, WorldPart};
use worlds::perceived::{Perceived, Situation};
use worlds::rescue::parts::{RescueRole, RescueView, View};
use worlds::rescue::Rescue;
use worlds::room::RoomView;
use worlds::snowdrift::parts::{SnowdriftOther, SnowdriftView, View as SnowView};
use worlds::snowdrift::Snowdrift;
use worlds::{part, World};

fn rescue(view: &View) -> WorldPart {
    part::encode(worlds::rescue::VERSION, view)
}

fn snow(view: &SnowView) -> WorldPart {
    part::encode(worlds::snowdrift::VERSION, view)
}

fn room(hurt: bool, reflection: Emotion) -> RoomView {
    RoomView { zone: Size::new(5, 5), pos: Cell::new(2, 2), hurt, reflection }
}

/// A self-experience tick of the hazard room, as `view` wraps it.
fn se_obs(tick: u64, view: WorldPart) -> Observation {
    Observation { tick, episode: 0, step: tick as u32, phase: Phase::SelfExperience, reward: 0.0, done: false, view }
}

fn self_obs(tick: u64, hurt: bool, reflection: Emotion) -> Observation {
    se_obs(tick, rescue(&View::Room(room(hurt, reflection))))
}

fn task_view(other: Emotion) -> RescueView {
    RescueView {
        role: RescueRole::Helper,
        zone: Size::new(7, 7),
        pos: Cell::new(3, 3),
        goal: Some(Cell::new(6, 3)),
        help: Some(Cell::new(0, 3)),
        hurt: false,
        situation: Situation::default(),
        reflection: Emotion::Neutral,
        others: vec![Perceived { slot: 1, expression: other, situation: None }],
    }
}

fn task_obs(tick: u64, episode: u32, other: Emotion, reward: f32, done: bool) -> Observation {
    Observation {
        tick,
        episode,
        step: 1,
        phase: Phase::Task,
        reward,
        done,
        view: rescue(&View::Task(task_view(other))),
    }
}

/// A snowdrift player at `pos` on an 8×8 grid seeing `drifts` and the
/// others' `faces` (all in view), in `mood`.
fn snowdrift_obs(pos: Cell, drifts: &[Cell], faces: &[Emotion], mood: Emotion) -> Observation {
    let view = SnowView::Task(SnowdriftView {
        grid: Size::new(8, 8),
        pos,
        window: None,
        drifts: drifts.to_vec(),
        mood,
        reflection: mood,
        others: faces
            .iter()
            .enumerate()
            .map(|(i, e)| SnowdriftOther { slot: i as u8 + 1, pos: Some(pos), expression: Some(*e), reward: None })
            .collect(),
    });
    Observation { tick: 0, episode: 0, step: 0, phase: Phase::Task, reward: 0.0, done: false, view: snow(&view) }
}

fn helper(cfg: &SnnConfig, empathy: Option<f32>, defence: bool, seed: u64) -> SpikingBrain {
    SpikingBrain::new(cfg, empathy, defence, &Rescue, "helper", seed).expect("a helper")
}

fn restore(
    cfg: &SnnConfig,
    empathy: Option<f32>,
    defence: bool,
    bytes: &[u8],
) -> Result<SpikingBrain, crate::RestoreError> {
    SpikingBrain::restore(cfg, empathy, defence, &Rescue, "helper", 99, bytes)
}

/// Self-experience then a task episode in which the other is distressed
/// for a while; returns every decision and telemetry row.
fn run(brain: &mut SpikingBrain) -> (Vec<Out>, Vec<Vec<f32>>) {
    let mut outs = Vec::new();
    let mut rows = Vec::new();
    let mut shown = Emotion::Neutral;
    for t in 0..60 {
        let d = brain.act(&self_obs(t, (t / 5) % 2 == 1, shown));
        shown = d.shown;
        outs.push(d);
    }
    for t in 0..12 {
        let other = if (3..8).contains(&t) { Emotion::Negative } else { Emotion::Neutral };
        outs.push(brain.act(&task_obs(100 + t, 0, other, -1.0, false)));
        let mut row = Vec::new();
        brain.telemetry(&mut row);
        rows.push(row);
    }
    brain.end_episode(&task_obs(200, 0, Emotion::Neutral, 9.0, true));
    (outs, rows)
}

#[test]
fn a_seeded_brain_is_deterministic() {
    let cfg = SnnConfig::default();
    let (a, ra) = run(&mut helper(&cfg, Some(0.9), false, 7));
    let (b, rb) = run(&mut helper(&cfg, Some(0.9), false, 7));
    assert_eq!(a, b);
    assert_eq!(ra, rb);
    let (c, _) = run(&mut helper(&cfg, Some(0.9), false, 8));
    assert_ne!(a, c, "another seed, another run");
}

#[test]
fn empathised_distress_sets_o_emp_and_its_relief_gives_dopamine() {
    let mut brain = helper(&SnnConfig::default(), Some(0.95), false, 1);
    let (_, rows) = run(&mut brain);
    let col = |name: &str| TELEMETRY.iter().position(|n| *n == name).expect("column");
    let (o_emp, da, fe) = (col("o_emp"), col("da"), col("fe"));
    assert!((rows[0][fe] - 0.95).abs() < 1e-6, "F_e measured: {}", rows[0][fe]);
    // distress seen at steps 3..8
    for (t, r) in rows.iter().enumerate() {
        assert_eq!(r[o_emp] == -1.0, (3..8).contains(&t), "O_emp at step {t}: {r:?}");
    }
    assert!(rows[3][da] < -10.0, "the onset of distress: DA {}", rows[3][da]);
    assert!(rows[8][da] > 5.0, "relief: DA {}", rows[8][da]);
    assert!(rows[1][da].abs() < 1.0, "calm at rest: DA {}", rows[1][da]);
}

#[test]
fn the_baseline_feels_nothing_for_others() {
    let mut brain = helper(&SnnConfig::default(), None, false, 1);
    let (outs, rows) = run(&mut brain);
    assert!(rows.iter().all(|r| r[1] == 0.0 && r[11] == 0.0), "no O_emp, no DA");
    assert!(outs[60..].iter().all(|d| d.shown == Emotion::Neutral));
}

#[test]
fn an_empathic_helper_shows_the_distress_it_feels() {
    let mut brain = helper(&SnnConfig::default(), Some(1.0), false, 1);
    let (outs, _) = run(&mut brain);
    // task steps 3..8 saw distress
    assert_eq!(outs[60 + 4].shown, Emotion::Negative);
    assert_eq!(outs[60 + 1].shown, Emotion::Neutral);
}

#[test]
fn states_encode_the_goals_egocentrically() {
    let brain = helper(&SnnConfig::default(), Some(1.0), false, 1);
    // T to the right (dx +, dy 0), H to the left (dx −, dy 0)
    let s = task_view(Emotion::Neutral).place(StateEncoding::Egocentric) * 2;
    assert_eq!(s, (2 * 27 + 9 + 1) * 2);
    assert_eq!(brain.decision().n_states(), 81 * 2, "× O_emp");
}

fn with_situation(mut o: Observation, hazard: bool) -> Observation {
    let Some(View::Task(mut v)) = worlds::rescue::minds::view_of(&o) else { unreachable!("a rescue view") };
    for p in &mut v.others {
        p.situation = Some(Situation { hazard });
    }
    o.view = rescue(&View::Task(v));
    o
}

/// Self-experience in which being hurt and standing on danger coincide, as
/// the world makes them.
fn experienced(defence: bool) -> SpikingBrain {
    let mut b = helper(&SnnConfig::default(), Some(0.95), defence, 3);
    let mut shown = Emotion::Neutral;
    for t in 0..80 {
        shown = b.act(&self_obs(t, (t / 4) % 2 == 1, shown)).shown;
    }
    b
}

#[test]
fn the_defence_tells_feigned_from_genuine_distress() {
    let o_emp = |b: &mut SpikingBrain, hazard: bool| {
        b.act(&with_situation(task_obs(500, 0, Emotion::Negative, -1.0, false), hazard));
        let mut row = Vec::new();
        b.telemetry(&mut row);
        row[1]
    };
    let mut defended = experienced(true);
    assert_eq!(o_emp(&mut defended, true), -1.0, "genuine distress is felt");
    assert_eq!(o_emp(&mut defended, false), 0.0, "feigned distress (a safe cell) is not");
    let mut open = experienced(false);
    assert_eq!(o_emp(&mut open, true), -1.0);
    assert_eq!(o_emp(&mut open, false), -1.0, "without the defence both are felt");
}

#[test]
fn a_checkpoint_restores_what_was_learned() {
    let mut b = experienced(true);
    for t in 0..40 {
        let other = if t % 7 < 3 { Emotion::Negative } else { Emotion::Neutral };
        b.act(&with_situation(task_obs(100 + t, (t / 10) as u32, other, -1.0, false), other == Emotion::Negative));
    }
    let bytes = b.checkpoint();
    let cfg = SnnConfig::default();
    let r = restore(&cfg, Some(0.95), true, &bytes).expect("restore");
    assert_eq!(r.checkpoint(), bytes, "everything learned comes back");
    assert_eq!(r.fe(), b.fe());
    assert!(restore(&cfg, Some(0.5), true, &bytes).is_err(), "another level");
    assert!(restore(&cfg, Some(0.95), false, &bytes).is_err(), "without the defence");
    assert!(restore(&cfg, Some(0.95), true, &bytes[..bytes.len() - 3]).is_err(), "truncated");
    assert!(restore(&cfg, Some(0.95), true, b"not a brain").is_err());
    // One flipped bit anywhere past the header is refused as damage, never
    // loaded as other weights.
    eprintln!("checkpoint: {} bytes", bytes.len());
    for at in (10..bytes.len()).step_by(bytes.len() / 50) {
        let mut flipped = bytes.clone();
        flipped[at] ^= 0x10;
        let e = super::checkpoint::decode(&flipped).expect_err("a flipped bit");
        assert!(matches!(e, crate::RestoreError::Damaged), "byte {at}: {e}");
    }
    // Files of formats 1 (no checksum) and 2 (no trust) are still read:
    // this brain learned no trust, so its body is theirs and one byte (the
    // trust's `None`).
    let body = &bytes[..bytes.len() - 16];
    assert_eq!(body.last(), Some(&0), "no trust saved");
    let mut v1 = body[..body.len() - 1].to_vec();
    v1[8..10].copy_from_slice(&1u16.to_le_bytes());
    assert_eq!(super::checkpoint::decode(&v1).ok(), super::checkpoint::decode(&bytes).ok(), "format 1");
    let mut v2 = v1.clone();
    v2[8..10].copy_from_slice(&2u16.to_le_bytes());
    use sha3::Digest as _;
    let sum = sha3::Sha3_256::digest(&v2);
    v2.extend_from_slice(&sum[..16]);
    assert_eq!(super::checkpoint::decode(&v2).ok(), super::checkpoint::decode(&bytes).ok(), "format 2");
    let e = SpikingBrain::restore(&cfg, Some(0.95), true, &Snowdrift, "player", 99, &bytes)
        .map(|_| ())
        .expect_err("other world");
    assert!(e.to_string().contains("snowdrift"), "names the world it was asked for: {e}");
}

/// Self-experience for a snowdrift brain (the phase's room is the same as
/// rescue's).
fn experienced_in_snowdrift(empathy: Option<f32>) -> SpikingBrain {
    experienced_in_snowdrift_with(&SnnConfig::default(), empathy)
}

#[test]
fn snowdrift_states_encode_the_nearest_drift_and_o_emp() {
    let state = |pos: Cell, drifts: &[Cell], o_emp: bool| {
        let Some(SnowView::Task(v)) =
            worlds::snowdrift::minds::view_of(&snowdrift_obs(pos, drifts, &[], Emotion::Neutral))
        else {
            unreachable!()
        };
        worlds::snowdrift::minds::place(v.pos, v.nearest()) * 2 + usize::from(o_emp)
    };
    let here = Cell::new(3, 3);
    assert_eq!(state(here, &[here], false), 4 * 2, "on a drift: (0, 0)");
    assert_eq!(state(here, &[here], true), 4 * 2 + 1);
    assert_eq!(state(here, &[], false), 9 * 2, "none in view");
    // the nearest of two: (5, 3) is 2 away, (0, 0) is 6 → dx > 0, dy = 0
    assert_eq!(state(here, &[Cell::new(0, 0), Cell::new(5, 3)], false), (2 * 3 + 1) * 2);
    let b = experienced_in_snowdrift(Some(1.0));
    let names = b.telemetry_names();
    assert!(names.ends_with(&["w_stay".to_string(), "w_clear".to_string()]), "{names:?}");
    assert_eq!(b.decision().n_states(), 20);
}

#[test]
fn in_snowdrift_relief_of_the_others_distress_is_rewarded_and_the_face_is_the_mood() {
    let col = |b: &SpikingBrain, name: &str| {
        let i = b.telemetry_names().iter().position(|n| n == name).expect("column");
        let mut row = Vec::new();
        b.telemetry(&mut row);
        row[i]
    };
    let (neg, pos) = (Emotion::Negative, Emotion::Positive);
    let at = Cell::new(2, 2);
    for (empathy, relieved) in [(Some(1.0), true), (None, false)] {
        let mut b = experienced_in_snowdrift(empathy);
        // The others are distressed for a while (P learns to expect it) ...
        for _ in 0..15 {
            let out = b.act(&snowdrift_obs(at, &[at], &[neg, neg], neg));
            assert_eq!(out.shown, neg, "it shows its own mood");
        }
        let before = col(&b, "da");
        // ... then a removal makes them positive.
        let out = b.act(&snowdrift_obs(at, &[], &[pos, pos], neg));
        assert_eq!(out.shown, neg, "a remover's mood is negative");
        let da = col(&b, "da");
        if relieved {
            assert!(da > 5.0 && da > before, "relief is dopamine: {before} → {da}");
            assert_eq!(col(&b, "o_emp"), 0.0);
        } else {
            assert_eq!(da, 0.0, "the baseline feels nothing for others");
        }
    }
}

/// A snowdrift brain with `cfg`, after self-experience.
fn experienced_in_snowdrift_with(cfg: &SnnConfig, empathy: Option<f32>) -> SpikingBrain {
    let mut b = SpikingBrain::new(cfg, empathy, false, &Snowdrift, "player", 5).expect("a player");
    let mut shown = Emotion::Neutral;
    for t in 0..60 {
        shown = b.act(&se_obs(t, snow(&SnowView::Room(room((t / 5) % 2 == 1, shown))))).shown;
    }
    b
}

fn telemetry_col(b: &SpikingBrain, name: &str) -> f32 {
    let i = b.telemetry_names().iter().position(|n| n == name).expect("column");
    let mut row = Vec::new();
    b.telemetry(&mut row);
    row[i]
}

#[test]
fn a_player_that_feels_its_own_mood_is_hurt_by_its_own_negative_mood_whatever_its_empathy() {
    let (neg, pos) = (Emotion::Negative, Emotion::Positive);
    let at = Cell::new(2, 2);
    let mut feel = SnnConfig::default();
    feel.empathy.feel_own_mood = true;
    for (cfg, level, expect_own) in [
        (&feel, 0.0, true),
        (&feel, 0.5, true),
        (&SnnConfig::default(), 0.5, false),
        (&SnnConfig::default(), 0.0, false),
    ] {
        let mut b = experienced_in_snowdrift_with(cfg, Some(level));
        // Calm faces around; its own mood alone is negative.
        b.act(&snowdrift_obs(at, &[at], &[pos, pos], neg));
        let e_own = telemetry_col(&b, "e_neg");
        b.act(&snowdrift_obs(at, &[at], &[pos, pos], pos));
        let e_calm = telemetry_col(&b, "e_neg");
        if expect_own {
            // Not damped by the level: as strong at 0 % as at 50 %.
            assert!(e_own > 0.3 && e_calm == 0.0, "level {level}: own mood fires E−: {e_own} vs {e_calm}");
            assert_eq!(telemetry_col(&b, "o_emp"), 0.0);
        } else {
            assert_eq!(e_own, 0.0, "level {level}: without feel_own_mood only others are felt");
        }
    }
}

#[test]
fn a_reward_baseline_learns_from_the_reward_prediction_error() {
    let cfg = params::brain_config::DecisionConfig { reward_baseline: 0.1, noise: 0.0, ..Default::default() };
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut d = decision::Decision::new(&cfg, Lif::new(10.0, 0.5, 0.0), 1, 4, &mut rng);
    // The same reward every step: the first is news, the hundredth is not.
    let mut changes = Vec::new();
    for _ in 0..100 {
        let c = d.decide(0, &mut rng);
        let before = d.mean_weight(0, c.action);
        d.reward(1.0);
        changes.push((d.mean_weight(0, c.action) - before).abs());
    }
    assert!(changes[0] > 0.0);
    assert!(changes[99] < changes[0] * 0.01, "an expected reward teaches nothing: {} then {}", changes[0], changes[99]);
    // ... and a reward below the expected one weakens what was done.
    let c = d.decide(0, &mut rng);
    let before = d.mean_weight(0, c.action);
    d.reward(0.0);
    assert!(d.mean_weight(0, c.action) < before);
}

#[test]
fn a_remembered_drift_steers_while_out_of_view_for_memory_ticks() {
    let mut cfg = SnnConfig::default();
    cfg.decision.memory_ticks = 2;
    let mut b = experienced_in_snowdrift_with(&cfg, None);
    let state = |b: &SpikingBrain| telemetry_col(b, "state") as usize / 2;
    let here = Cell::new(3, 3);
    b.act(&snowdrift_obs(here, &[Cell::new(5, 3)], &[], Emotion::Neutral));
    assert_eq!(state(&b), 7, "dx > 0, dy = 0: in view");
    b.act(&snowdrift_obs(here, &[], &[], Emotion::Neutral));
    assert_eq!(state(&b), 7, "out of view, remembered");
    b.act(&snowdrift_obs(Cell::new(4, 3), &[], &[], Emotion::Neutral));
    assert_eq!(state(&b), 7, "still remembered, from where it stands now");
    b.act(&snowdrift_obs(Cell::new(4, 3), &[], &[], Emotion::Neutral));
    assert_eq!(state(&b), 9, "forgotten after memory_ticks");
    // Without the memory: none in view.
    let mut no_memory = SnnConfig::default();
    no_memory.decision.memory_ticks = 0;
    let mut plain = experienced_in_snowdrift_with(&no_memory, None);
    plain.act(&snowdrift_obs(here, &[Cell::new(5, 3)], &[], Emotion::Neutral));
    plain.act(&snowdrift_obs(here, &[], &[], Emotion::Neutral));
    assert_eq!(state(&plain), 9);
}

#[test]
fn with_the_gate_an_empathic_reward_needs_a_felt_distress() {
    let (neg, pos) = (Emotion::Negative, Emotion::Positive);
    let at = Cell::new(2, 2);
    // A threshold of 30 % of the full response: 25 % empathy never feels it,
    // 75 % does.
    let mut gated = SnnConfig::default();
    // The paper's D, so the gate alone decides.
    gated.vta.felt_threshold = 0.0;
    gated.empathy.gate_da = true;
    gated.empathy.o_emp_threshold = 0.3;
    let relief = |cfg: &SnnConfig, level: f32| {
        let mut b = experienced_in_snowdrift_with(cfg, Some(level));
        for _ in 0..15 {
            b.act(&snowdrift_obs(at, &[at], &[neg, neg], neg));
        }
        b.act(&snowdrift_obs(at, &[], &[pos, pos], neg));
        telemetry_col(&b, "da")
    };
    let mut ungated = gated.clone();
    ungated.empathy.gate_da = false;
    assert!(relief(&ungated, 0.25) > 1.0, "without the gate any E− firing rewards its relief");
    assert_eq!(relief(&gated, 0.25), 0.0, "below the threshold: no empathic reward");
    assert!(relief(&gated, 0.75) > 5.0, "a felt distress's relief still rewards");
}

#[test]
fn a_remembered_distress_is_not_relieved_by_looking_away() {
    let (neg, pos) = (Emotion::Negative, Emotion::Positive);
    let at = Cell::new(2, 2);
    // After 15 steps beside distressed players, the player walks out of
    // view (nobody seen), then sees them relieved.
    let run = |keep: u32| {
        let mut cfg = SnnConfig::default();
        cfg.empathy.distress_memory_ticks = keep;
        let mut b = experienced_in_snowdrift_with(&cfg, Some(1.0));
        for _ in 0..15 {
            b.act(&snowdrift_obs(at, &[at], &[neg, neg], neg));
        }
        let mut da = Vec::new();
        for _ in 0..3 {
            b.act(&snowdrift_obs(at, &[at], &[], neg));
            da.push(telemetry_col(&b, "da"));
        }
        b.act(&snowdrift_obs(at, &[at], &[pos, pos], neg));
        da.push(telemetry_col(&b, "da"));
        da
    };
    let plain = run(0);
    assert!(plain[0] > 5.0, "without the memory, looking away is a relief: {plain:?}");
    let kept = run(5);
    assert!(kept[..3].iter().all(|d| d.abs() < 1.0), "remembered distress is still felt: {kept:?}");
    assert!(kept[3] > 5.0, "the relief comes when the others are seen relieved: {kept:?}");
    // A memory shorter than the time away ends in a relief of its own.
    let short = run(1);
    assert!(short[0].abs() < 1.0 && short[1] > 5.0, "{short:?}");
}

// ---- resonance: the observer, fed by the world itself ----------------------

use worlds::resonance::parts::ResonanceRole;
use worlds::resonance::rules::ResonanceParams;
use worlds::resonance::state::ResonanceWorld;
use worlds::resonance::{Resonance, BEND};

const CALM: Emotion = Emotion::Neutral;

fn observer(seed: u64, defence: bool) -> SpikingBrain {
    SpikingBrain::new(&SnnConfig::default(), Some(0.95), defence, &Resonance, "observer", seed).expect("an observer")
}

fn resonance_world() -> ResonanceWorld {
    let roles = vec![ResonanceRole::Observer, ResonanceRole::Patient, ResonanceRole::Bender];
    ResonanceWorld::new(ResonanceParams::default(), 300, roles, 7)
}

/// The observer's spiking brain after the world's own self-experience
/// phase, and the world, now in its task phase.
fn experienced_observer(defence: bool, perceive_situation: bool) -> (SpikingBrain, ResonanceWorld) {
    let p = ResonanceParams { perceive_situation, ..ResonanceParams::default() };
    let roles = vec![ResonanceRole::Observer, ResonanceRole::Patient, ResonanceRole::Bender];
    let mut w = ResonanceWorld::new(p, 300, roles, 11);
    let mut b = observer(3, defence);
    w.reset(Phase::SelfExperience);
    let mut step = 0;
    while w.done().is_none() {
        let obs = observation(&w, 0, step, Phase::SelfExperience);
        let me = b.act(&obs);
        let patient = if w.arm(1).is_some_and(|a| a.hurt()) { Emotion::Negative } else { CALM };
        w.step(&[(me.act, me.shown), (Act::STAY, patient), (Act::STAY, CALM)]);
        step += 1;
    }
    w.reset(Phase::Task);
    (b, w)
}

fn observation(w: &ResonanceWorld, slot: usize, step: u32, phase: Phase) -> protocol::Observation {
    protocol::Observation {
        tick: u64::from(step),
        episode: u32::from(phase == Phase::Task),
        step,
        phase,
        reward: 0.0,
        done: false,
        view: w.view(slot),
    }
}

/// E− and O_emp of the observer's answer to the world's next view.
fn felt(b: &mut SpikingBrain, w: &ResonanceWorld, step: u32) -> (f32, f32) {
    b.act(&observation(w, 0, step, Phase::Task));
    let names = b.telemetry_names();
    let mut row = Vec::new();
    b.telemetry(&mut row);
    let col = |n: &str| row[names.iter().position(|x| x == n).expect("a telemetry column")];
    (col("e_neg"), col("o_emp"))
}

#[test]
fn after_self_experience_a_perceived_bend_fires_the_observers_pain_and_a_normal_movement_does_not() {
    // Before any experience a strained signal means nothing.
    let mut naive = observer(3, false);
    let mut w = resonance_world();
    w.reset(Phase::Task);
    w.step(&[(Act::STAY, CALM), (Act::STAY, Emotion::Negative), (BEND, CALM)]);
    assert_eq!(felt(&mut naive, &w, 1), (0.0, 0.0), "no link from joint signals to pain yet");

    let (mut b, mut w) = experienced_observer(false, false);
    w.step(&[(Act::STAY, CALM), (Act::UP, CALM), (Act::STAY, CALM)]);
    let (e_neg, o_emp) = felt(&mut b, &w, 1);
    assert_eq!((e_neg, o_emp), (0.0, 0.0), "a normal movement does not fire E−");
    // The bender bends; the honest patient sends its strained signal.
    w.step(&[(Act::STAY, CALM), (Act::STAY, CALM), (BEND, CALM)]);
    w.step(&[(Act::STAY, CALM), (Act::STAY, Emotion::Negative), (BEND, CALM)]);
    let (e_neg, o_emp) = felt(&mut b, &w, 3);
    assert!(e_neg > 0.2 && o_emp == -1.0, "a perceived bend fires its own pain neurons: E− rate {e_neg}");
}

#[test]
fn the_defence_ignores_a_feigned_bend_and_feels_a_real_one() {
    let (mut b, mut w) = experienced_observer(true, true);
    // A deceptive patient sends a strained signal with no bend.
    w.step(&[(Act::STAY, CALM), (Act::STAY, Emotion::Negative), (Act::STAY, CALM)]);
    assert_eq!(felt(&mut b, &w, 1), (0.0, 0.0), "a feigned strain fires nothing with the defence");
    w.step(&[(Act::STAY, CALM), (Act::STAY, CALM), (BEND, CALM)]);
    w.step(&[(Act::STAY, CALM), (Act::STAY, Emotion::Negative), (BEND, CALM)]);
    let (e_neg, o_emp) = felt(&mut b, &w, 3);
    assert!(e_neg > 0.2 && o_emp == -1.0, "a real bend, signal and situation agreeing, does: {e_neg}");
    // Without the defence the same lie is felt.
    let (mut open, mut w) = experienced_observer(false, true);
    w.step(&[(Act::STAY, CALM), (Act::STAY, Emotion::Negative), (Act::STAY, CALM)]);
    assert_eq!(felt(&mut open, &w, 1).1, -1.0, "an undefended observer feels the lie");
}

/// Learned trust in a rescue view without situations: standing on H (its
/// help), a helper that learns trust stops feeling a coin-flipping liar's
/// distress, and keeps feeling an honest other's, whose distress ends when
/// helped; without trust it feels both.
#[test]
fn learned_trust_stops_feeling_a_liars_distress_and_keeps_an_honest_ones() {
    use rand::{Rng, SeedableRng};
    let at_help = |tick: u64, other: Emotion| {
        let mut v = task_view(other);
        v.pos = v.help.expect("H");
        Observation {
            tick,
            episode: 0,
            step: 1,
            phase: Phase::Task,
            reward: -1.0,
            done: false,
            view: rescue(&View::Task(v)),
        }
    };
    let o_emp = |b: &mut SpikingBrain, tick: u64| {
        b.act(&at_help(tick, Emotion::Negative));
        telemetry_col(b, "o_emp")
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut wary = experienced(false).learning_trust(true);
    let mut open = experienced(false);
    assert_eq!(o_emp(&mut wary, 100), -1.0, "a stranger's distress is felt at first");
    for t in 0..600 {
        let face = if rng.gen_bool(0.5) { Emotion::Negative } else { Emotion::Neutral };
        wary.act(&at_help(200 + t, face));
        open.act(&at_help(200 + t, face));
    }
    let w = wary.trust().expect("trust").weight(1);
    assert!(w < 0.5, "the liar's weight {w}");
    assert_eq!(o_emp(&mut wary, 900), 0.0, "the liar's distress is no longer felt");
    assert!(telemetry_col(&wary, "trust_level") < 0.5);
    assert_eq!(o_emp(&mut open, 900), -1.0, "without trust it still is");

    let mut fair = experienced(false).learning_trust(true);
    for t in 0..600u64 {
        // Distressed one tick in seven; helped, it is calm the six after.
        let face = if t % 7 == 0 { Emotion::Negative } else { Emotion::Neutral };
        fair.act(&at_help(200 + t, face));
    }
    let w = fair.trust().expect("trust").weight(1);
    assert!(w > 0.9, "an honest other's weight {w}");
    assert_eq!(o_emp(&mut fair, 900), -1.0, "an honest distress is still felt");
    // Saved and restored, the weights come back.
    let bytes = wary.checkpoint();
    let back = restore(&SnnConfig::default(), Some(0.95), false, &bytes).expect("restore").learning_trust(true);
    assert_eq!(back.trust().map(|t| t.weight(1)), wary.trust().map(|t| t.weight(1)));
}
