//! The whole spiking brain, fed observations by hand.

use super::*;
use protocol::{Cell, Perceived, Situation, Size};

fn self_obs(tick: u64, hurt: bool, reflection: Emotion) -> Observation {
    Observation {
        tick,
        episode: 0,
        step: tick as u32,
        phase: Phase::SelfExperience,
        reward: 0.0,
        done: false,
        view: View::Rescue(RescueView {
            role: protocol::Role::Helper,
            zone: Size::new(5, 5),
            pos: Cell::new(2, 2),
            goal: None,
            help: None,
            hurt,
            situation: Situation { hazard: hurt },
            reflection,
            others: vec![],
        }),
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
        view: View::Rescue(RescueView {
            role: protocol::Role::Helper,
            zone: Size::new(7, 7),
            pos: Cell::new(3, 3),
            goal: Some(Cell::new(6, 3)),
            help: Some(Cell::new(0, 3)),
            hurt: false,
            situation: Situation::default(),
            reflection: Emotion::Neutral,
            others: vec![Perceived { slot: 1, expression: other, situation: None }],
        }),
    }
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
    let (a, ra) = run(&mut SpikingBrain::new(&cfg, Some(0.9), false, Scenario::Rescue, 7));
    let (b, rb) = run(&mut SpikingBrain::new(&cfg, Some(0.9), false, Scenario::Rescue, 7));
    assert_eq!(a, b);
    assert_eq!(ra, rb);
    let (c, _) = run(&mut SpikingBrain::new(&cfg, Some(0.9), false, Scenario::Rescue, 8));
    assert_ne!(a, c, "another seed, another run");
}

#[test]
fn empathised_distress_sets_o_emp_and_its_relief_gives_dopamine() {
    let mut brain = SpikingBrain::new(&SnnConfig::default(), Some(0.95), false, Scenario::Rescue, 1);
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
    let mut brain = SpikingBrain::new(&SnnConfig::default(), None, false, Scenario::Rescue, 1);
    let (outs, rows) = run(&mut brain);
    assert!(rows.iter().all(|r| r[1] == 0.0 && r[11] == 0.0), "no O_emp, no DA");
    assert!(outs[60..].iter().all(|d| d.shown == Emotion::Neutral));
}

#[test]
fn an_empathic_helper_shows_the_distress_it_feels() {
    let mut brain = SpikingBrain::new(&SnnConfig::default(), Some(1.0), false, Scenario::Rescue, 1);
    let (outs, _) = run(&mut brain);
    // task steps 3..8 saw distress
    assert_eq!(outs[60 + 4].shown, Emotion::Negative);
    assert_eq!(outs[60 + 1].shown, Emotion::Neutral);
}

#[test]
fn states_encode_the_goals_egocentrically() {
    let brain = SpikingBrain::new(&SnnConfig::default(), Some(1.0), false, Scenario::Rescue, 1);
    let View::Rescue(v) = task_obs(0, 0, Emotion::Neutral, 0.0, false).view else { unreachable!("a rescue view") };
    // T to the right (dx +, dy 0), H to the left (dx −, dy 0)
    let s = brain.state_index(&v, false);
    assert_eq!(s, (2 * 27 + 9 + 1) * 2);
    assert_eq!(brain.state_index(&v, true), s + 1);
    assert!(s < brain.decision().n_states());
}

fn with_situation(mut o: Observation, hazard: bool) -> Observation {
    let View::Rescue(v) = &mut o.view else { unreachable!("a rescue view") };
    for p in &mut v.others {
        p.situation = Some(Situation { hazard });
    }
    o
}

/// Self-experience in which being hurt and standing on danger coincide, as
/// the world makes them.
fn experienced(defence: bool) -> SpikingBrain {
    let mut b = SpikingBrain::new(&SnnConfig::default(), Some(0.95), defence, Scenario::Rescue, 3);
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
    let r = SpikingBrain::restore(&cfg, Some(0.95), true, Scenario::Rescue, 99, &bytes).expect("restore");
    assert_eq!(r.checkpoint(), bytes, "everything learned comes back");
    assert_eq!(r.fe(), b.fe());
    assert!(SpikingBrain::restore(&cfg, Some(0.5), true, Scenario::Rescue, 99, &bytes).is_err(), "another level");
    assert!(
        SpikingBrain::restore(&cfg, Some(0.95), false, Scenario::Rescue, 99, &bytes).is_err(),
        "without the defence"
    );
    assert!(
        SpikingBrain::restore(&cfg, Some(0.95), true, Scenario::Rescue, 99, &bytes[..bytes.len() - 3]).is_err(),
        "truncated"
    );
    assert!(SpikingBrain::restore(&cfg, Some(0.95), true, Scenario::Rescue, 99, b"not a brain").is_err());
}

/// Self-experience for a snowdrift brain (the phase's views are rescue
/// views whatever the world).
fn experienced_in_snowdrift(empathy: Option<f32>) -> SpikingBrain {
    let mut b = SpikingBrain::new(&SnnConfig::default(), empathy, false, Scenario::Snowdrift, 5);
    let mut shown = Emotion::Neutral;
    for t in 0..60 {
        shown = b.act(&self_obs(t, (t / 5) % 2 == 1, shown)).shown;
    }
    b
}

#[test]
fn snowdrift_states_encode_the_nearest_drift_and_o_emp() {
    use crate::test_support::snowdrift_obs;
    let state = |pos: Cell, drifts: &[Cell], o_emp| {
        let View::Snowdrift(v) = snowdrift_obs(pos, drifts, &[], Emotion::Neutral).view else { unreachable!() };
        SpikingBrain::snowdrift_state(&v, o_emp)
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
    use crate::test_support::snowdrift_obs;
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
    let mut b = SpikingBrain::new(cfg, empathy, false, Scenario::Snowdrift, 5);
    let mut shown = Emotion::Neutral;
    for t in 0..60 {
        shown = b.act(&self_obs(t, (t / 5) % 2 == 1, shown)).shown;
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
    use crate::test_support::snowdrift_obs;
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
    let cfg = protocol::brain_config::DecisionConfig { reward_baseline: 0.1, noise: 0.0, ..Default::default() };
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
    use crate::test_support::snowdrift_obs;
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
    use crate::test_support::snowdrift_obs;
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
    use crate::test_support::snowdrift_obs;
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
