//! Acts per second of the RL baselines' learners on one core
//! (`cargo bench -p brain --bench rl`): a `dqn` and an `empathic-dqn`
//! player on the paper's 8×8 grid with 10 drifts and two others in view,
//! measured after the replay buffer has filled (so every fourth act is a
//! gradient step, as in a session), reading each view as the world's part
//! it travels as. Prints a markdown table;
//! `BENCH_ACTS` sets the count (default 20 000).

use params::rl_config::DqnConfig;
use protocol::{AgentSpec, Cell, Emotion, Observation, Phase, Size};
use std::hint::black_box;
use std::time::Instant;
use worlds::snowdrift::parts::{SnowdriftOther, SnowdriftView, View};

fn obs(t: u64) -> Observation {
    let cell = |k: u64| Cell::new(((t * 7 + k * 3) % 8) as u8, ((t * 5 + k * 11) % 8) as u8);
    Observation {
        tick: t,
        episode: (t / 100) as u32,
        step: (t % 100) as u32,
        phase: Phase::Task,
        reward: if t.is_multiple_of(9) { 2.0 } else { 0.0 },
        done: false,
        view: worlds::part::encode(
            worlds::snowdrift::VERSION,
            &View::Task(SnowdriftView {
                grid: Size::new(8, 8),
                pos: cell(0),
                window: None,
                drifts: (1..=10).map(cell).collect(),
                mood: Emotion::Negative,
                reflection: Emotion::Negative,
                others: (1..=2u8)
                    .map(|slot| SnowdriftOther {
                        slot,
                        pos: Some(cell(10 + u64::from(slot))),
                        expression: Some(Emotion::Neutral),
                        reward: Some(0.0),
                    })
                    .collect(),
            }),
        ),
    }
}

fn bench(name: &str, spec: AgentSpec, n: usize) -> (String, f64) {
    let mut b = brain::build(&spec, &worlds::snowdrift::Snowdrift, "player", 1).expect("a learner");
    let inputs: Vec<Observation> = (0..2000).map(obs).collect();
    // Past learn_start: the buffer is full enough to train.
    let warm = DqnConfig::default().learn_start as usize + 500;
    for o in inputs.iter().cycle().take(warm) {
        black_box(b.act(o));
    }
    let start = Instant::now();
    for o in inputs.iter().cycle().take(n) {
        black_box(b.act(black_box(o)));
    }
    (name.to_string(), start.elapsed().as_secs_f64() / n as f64 * 1e6)
}

fn main() {
    let n: usize = std::env::var("BENCH_ACTS").ok().and_then(|v| v.parse().ok()).unwrap_or(20_000);
    let dqn = DqnConfig::default();
    let rows = [
        bench("dqn", AgentSpec::Dqn { dqn: dqn.clone() }, n),
        bench("empathic-dqn (3 views of the next state)", AgentSpec::EmpathicDqn { selfishness: 0.5, dqn }, n),
    ];
    println!("| learner | µs per act | acts / s |");
    println!("|---|---|---|");
    for (name, us) in rows {
        println!("| {name} | {us:.1} | {:.0} |", 1e6 / us);
    }
    println!("\n{n} acts each after the buffer filled, one thread; a gradient step (minibatch 32) every 4 acts");
}
