//! Decisions per second of the spiking brain on one core, with the full
//! decision window simulated (`cargo bench -p brain --bench decision`).
//!
//! Measures `Brain::act` on task observations for the empathic brain (the
//! view read from its world's part, the empathy window, the VTA, R-STDP
//! credit and the decision window: all of a tick) and the baseline brain (decision module only), after a
//! self-experience phase, with the other agent's expression switching
//! between calm and distress as in the rescue world. Prints a markdown
//! table; `BENCH_DECISIONS` sets the count (default 200 000).

use brain::snn::SpikingBrain;
use brain::Brain;
use params::brain_config::SnnConfig;
use protocol::{Cell, Emotion, Observation, Phase, Size};
use std::hint::black_box;
use std::time::Instant;
use worlds::perceived::{Perceived, Situation};
use worlds::rescue::parts::{RescueRole, RescueView, View};
use worlds::rescue::Rescue;
use worlds::room::RoomView;

fn obs(tick: u64, phase: Phase, other: Emotion, hurt: bool) -> Observation {
    let pos = Cell::new((tick % 7) as u8, ((tick / 7) % 7) as u8);
    let view = match phase {
        Phase::SelfExperience => {
            View::Room(RoomView { zone: Size::new(5, 5), pos, hurt, reflection: Emotion::Neutral })
        }
        Phase::Task => View::Task(RescueView {
            role: RescueRole::Helper,
            zone: Size::new(7, 7),
            pos,
            goal: Some(Cell::new(6, 1)),
            help: Some(Cell::new(0, 4)),
            hurt,
            situation: Situation { hazard: hurt },
            reflection: Emotion::Neutral,
            others: vec![Perceived { slot: 1, expression: other, situation: None }],
        }),
    };
    Observation {
        tick,
        episode: (tick / 12) as u32,
        step: (tick % 12) as u32,
        phase,
        reward: -1.0,
        done: false,
        view: worlds::part::encode(worlds::rescue::VERSION, &view),
    }
}

fn helper(cfg: &SnnConfig, empathy: Option<f32>) -> SpikingBrain {
    SpikingBrain::new(cfg, empathy, false, &Rescue, "helper", 1).expect("a helper")
}

fn bench(name: &str, mut brain: SpikingBrain, n: usize) -> (String, f64, f64) {
    for t in 0..300 {
        brain.act(&obs(t, Phase::SelfExperience, Emotion::Neutral, (t / 4) % 2 == 1));
    }
    // Prebuild the observations so the loop times the brain alone.
    let inputs: Vec<Observation> = (0..1000u64)
        .map(|t| obs(t, Phase::Task, if (t / 5) % 2 == 1 { Emotion::Negative } else { Emotion::Neutral }, false))
        .collect();
    for o in inputs.iter().take(200) {
        black_box(brain.act(o));
    }
    let ops_before = brain.ops();
    let start = Instant::now();
    for i in 0..n {
        black_box(brain.act(black_box(&inputs[i % inputs.len()])));
    }
    let secs = start.elapsed().as_secs_f64();
    let ops = (brain.ops() - ops_before) as f64 / n as f64;
    (name.to_string(), secs / n as f64 * 1e6, ops)
}

fn main() {
    let n: usize = std::env::var("BENCH_DECISIONS").ok().and_then(|v| v.parse().ok()).unwrap_or(200_000);
    let cfg = SnnConfig::default();
    let mut resimulated = helper(&cfg, Some(0.95));
    resimulated.set_memoize(false);
    let rows = [
        bench(
            "empathic (F 95 %): empathy window (exact memo) + VTA + decision window + R-STDP",
            helper(&cfg, Some(0.95)),
            n,
        ),
        bench("empathic (F 95 %), every empathy window re-simulated", resimulated, n),
        bench("baseline: decision window + R-STDP", helper(&cfg, None), n),
    ];
    println!("| brain | µs per decision | decisions / s | neuron updates + synaptic events per decision |");
    println!("|---|---|---|---|");
    for (name, us, ops) in rows {
        println!("| {name} | {us:.2} | {:.0} | {ops:.0} |", 1e6 / us);
    }
    println!("\n{n} decisions each, one thread, {} ms windows", cfg.decision.window_ms);
}
