//! Every decoder against arbitrary bytes and mutations of valid inputs: all
//! wire messages, manifests, brain checkpoints and recordings. None may
//! panic, and none may allocate without bound: this binary caps its own
//! address space, so a runaway allocation aborts it and fails the run.
//!
//! A fixed number of cases per decoder runs with the tests (seconds); for a
//! longer search:
//!
//!     FUZZ_CASES=200000 cargo test --release -p integration-tests --test fuzz
//!
//! Each run draws from a fixed seed (`FUZZ_SEED`, default 1), so a failure
//! is reproduced by running again with the same seed and count.

use protocol::{
    decode, AgentMsg, Applied, BrainSample, EpisodeEvent, Join, JoinReply, Notice, Observation, RosterEvent,
    SessionEvent, Truth,
};
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use worlds::Manifest;

fn cases() -> usize {
    std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(3000)
}

fn rng(salt: u64) -> ChaCha8Rng {
    let seed = std::env::var("FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(1u64);
    ChaCha8Rng::seed_from_u64(seed ^ salt.wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

/// No allocation over this much address space succeeds in this process.
fn cap_memory() {
    use nix::sys::resource::{setrlimit, Resource};
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let cap = 6u64 << 30;
        setrlimit(Resource::RLIMIT_AS, cap, cap).expect("cap the address space");
    });
}

/// A mutation of `seed`: bit flips, byte changes, cuts, insertions,
/// duplicated runs, or arbitrary bytes.
fn mutate(rng: &mut ChaCha8Rng, seed: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    match rng.gen_range(0..7) {
        0 => {
            let n = rng.gen_range(0..64);
            (0..n).map(|_| rng.gen()).collect()
        }
        1 if !v.is_empty() => {
            for _ in 0..rng.gen_range(1..4) {
                let i = rng.gen_range(0..v.len());
                v[i] ^= 1 << rng.gen_range(0..8);
            }
            v
        }
        2 if !v.is_empty() => {
            let i = rng.gen_range(0..v.len());
            v[i] = *[0u8, 0x7f, 0x80, 0xff].get(rng.gen_range(0..4)).unwrap_or(&0);
            v
        }
        3 => {
            v.truncate(rng.gen_range(0..=v.len()));
            v
        }
        4 => {
            let at = rng.gen_range(0..=v.len());
            let extra: Vec<u8> = (0..rng.gen_range(1..16)).map(|_| rng.gen()).collect();
            v.splice(at..at, extra);
            v
        }
        5 if !v.is_empty() => {
            // A huge length prefix where a varint was.
            let at = rng.gen_range(0..v.len());
            v.splice(at..at, [0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f]);
            v
        }
        _ if v.len() > 1 => {
            let a = rng.gen_range(0..v.len());
            let b = rng.gen_range(a..v.len());
            let run = v[a..=b].to_vec();
            v.splice(b..b, run);
            v
        }
        _ => {
            let mut r = vec![0u8; rng.gen_range(0..32)];
            rng.fill_bytes(&mut r);
            r
        }
    }
}

/// Runs `f` on `cases()` inputs made from `seeds`; a panic names its input.
fn fuzz(name: &str, salt: u64, seeds: &[Vec<u8>], f: impl Fn(&[u8])) {
    cap_memory();
    assert!(!seeds.is_empty(), "{name}: no seeds");
    let mut rng = rng(salt);
    for i in 0..cases() {
        let seed = &seeds[rng.gen_range(0..seeds.len())];
        let input = if rng.gen_bool(0.05) { seed.clone() } else { mutate(&mut rng, seed) };
        let outcome = catch_unwind(AssertUnwindSafe(|| f(&input)));
        assert!(
            outcome.is_ok(),
            "{name}: case {i} panicked on {} bytes: {:02x?}",
            input.len(),
            &input[..input.len().min(96)]
        );
    }
}

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One shipped manifest of every world of the table (`<world>.toml`, else
/// `<world>-demo.toml`, else the first by name), cut to two episodes and a
/// short self-experience.
fn one_manifest_per_world() -> Vec<Manifest> {
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(repo().join("scenarios"))
        .expect("scenarios")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    worlds::WORLDS
        .iter()
        .map(|w| {
            let named = |suffix: &str| files.iter().find(|p| p.ends_with(format!("{}{suffix}.toml", w.name())));
            let of_world: Vec<&std::path::PathBuf> = named("")
                .into_iter()
                .chain(named("-demo"))
                .chain(files.iter())
                .filter(|p| Manifest::load(p).is_ok_and(|m| m.world.scenario.as_str() == w.name()))
                .collect();
            let path = of_world.first().unwrap_or_else(|| panic!("no manifest of `{}` in scenarios/", w.name()));
            let mut m = Manifest::load(path).expect("valid");
            m.core.world.episodes = 2;
            m.core.self_experience.steps = m.self_experience.steps.min(5);
            m
        })
        .collect()
}

/// Every message a short in-process session publishes, of every world.
fn session_messages() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for m in one_manifest_per_world() {
        let mut seen = std::collections::HashSet::new();
        local_engine::simulate(&m, |o| {
            // A few of each stream are enough seeds.
            let kind = std::mem::discriminant(&o.stream);
            if seen.insert((kind, out.len() / 50)) {
                out.push(o.bytes.clone());
            }
        })
        .expect("session");
    }
    out
}

fn agent_messages() -> Vec<Vec<u8>> {
    use protocol::auth::{authorize, sign, Secret, WorldKey};
    use protocol::{Act, ActionBody, AgentBody, AgentId, Emotion, WorldId};
    let (w, a) = (WorldId::new("w").expect("id"), AgentId::new("a").expect("id"));
    let mut buf = Vec::new();
    let action =
        AgentBody::Action(ActionBody { tick: 300, act: Act::UP, shown: Emotion::Negative, telemetry: vec![0.5; 8] });
    let join = Join {
        agent: a.clone(),
        slot: Some(protocol::SlotName::new("helper").expect("id")),
        spec: protocol::AgentSpec::example("empathic"),
        replace: true,
        authority: Some(authorize(&WorldKey([1; 32]), &w, &a, "helper", 1_797_000_000_000)),
        software: "0.1.0".into(),
        nonce: [7; 16],
    };
    vec![
        protocol::encode(&sign(&Secret([2; 32]), &w, &a, action, &mut buf)),
        protocol::encode(&sign(&Secret([2; 32]), &w, &a, AgentBody::Ready { telemetry: vec!["fe".into()] }, &mut buf)),
        protocol::encode(&join),
    ]
}

#[test]
fn every_wire_decoder_survives_arbitrary_and_mutated_messages() {
    let mut seeds = session_messages();
    seeds.extend(agent_messages());
    fuzz("messages", 1, &seeds, |b| {
        let _ = decode::<Join>(b);
        let _ = decode::<JoinReply>(b);
        let _ = decode::<AgentMsg>(b);
        let _ = decode::<Observation>(b);
        let _ = decode::<Notice>(b);
        let _ = decode::<SessionEvent>(b);
        let _ = decode::<RosterEvent>(b);
        let _ = decode::<EpisodeEvent>(b);
        let _ = decode::<Truth>(b);
        let _ = decode::<Applied>(b);
        let _ = decode::<BrainSample>(b);
        // And what the shell does with it before decoding.
        let _ = protocol::codec::peek_version(b);
    });
}

/// The world parts the messages of a short session of every world carry
/// (one message in five).
fn world_parts() -> Vec<Vec<u8>> {
    let mut messages = Vec::new();
    for m in one_manifest_per_world() {
        let mut n = 0usize;
        local_engine::simulate(&m, |o| {
            n += 1;
            if n.is_multiple_of(5) {
                messages.push(o.bytes.clone());
            }
        })
        .expect("session");
    }
    let mut parts = Vec::new();
    for m in messages {
        if let Ok(o) = decode::<Observation>(&m) {
            parts.push(o.view.0);
        } else if let Ok(t) = decode::<Truth>(&m) {
            parts.push(t.world.0);
        } else if let Ok(e) = decode::<EpisodeEvent>(&m) {
            match e {
                EpisodeEvent::Start(s) => parts.push(s.layout.0),
                EpisodeEvent::End(e) => {
                    if let protocol::EpisodeSummary::Task(p) = e.summary {
                        parts.push(p.0);
                    }
                }
            }
        }
    }
    parts
}

#[test]
fn every_worlds_readers_survive_arbitrary_and_mutated_parts() {
    use worlds::part::PartKind;
    let seeds = world_parts();
    assert!(seeds.len() > 20, "the sessions carried parts: {}", seeds.len());
    fuzz("world parts", 5, &seeds, |b| {
        let p = protocol::WorldPart(b.to_vec());
        let t = Truth { tick: 1, episode: 0, step: 1, phase: protocol::Phase::Task, agents: vec![], world: p.clone() };
        for w in worlds::WORLDS {
            for kind in PartKind::ALL {
                let _ = w.json(kind, &p);
            }
            let _ = w.glance(protocol::Phase::Task, &p);
            let _ = w.truth_columns(&t);
            if let Ok(mut m) = w.measure(0, &p) {
                m.observe(&t);
                let _ = m.finish();
            }
            let mut scene = w.scene();
            scene.layout(protocol::Phase::Task, &p);
            scene.truth(&t);
            for r in w.roles() {
                let mut reader = w.reader(r.name);
                let obs = Observation {
                    tick: 1,
                    episode: 0,
                    step: 1,
                    phase: protocol::Phase::Task,
                    reward: 0.0,
                    done: false,
                    view: p.clone(),
                };
                if reader.read(&obs) {
                    let _ = reader.place(&params::brain_config::DecisionConfig::default());
                }
            }
        }
    });
}

#[test]
fn manifests_are_refused_or_read_never_crash() {
    let seeds: Vec<Vec<u8>> = std::fs::read_dir(repo().join("scenarios"))
        .expect("scenarios")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| std::fs::read(p).expect("read"))
        .collect();
    fuzz("manifests", 2, &seeds, |b| {
        let text = String::from_utf8_lossy(b);
        let _ = Manifest::parse(&text, Path::new("fuzz.toml"));
        let _ = protocol::kinds::parse_agent_spec(&text);
    });
}

#[test]
fn brain_checkpoints_are_refused_or_restored_never_crash() {
    let spec = protocol::AgentSpec::example("empathic").expect("spec");
    let baseline = protocol::AgentSpec::example("baseline").expect("spec");
    // Every world's role the spiking brain plays.
    let places: Vec<(&'static dyn worlds::WorldDef, &'static str)> = worlds::WORLDS
        .iter()
        .flat_map(|w| w.roles().iter().filter(|r| r.takes(&spec)).map(move |r| (*w, r.name)))
        .collect();
    assert!(places.len() >= 3, "{places:?}");
    let seeds: Vec<Vec<u8>> = [&spec, &baseline]
        .iter()
        .flat_map(|s| places.iter().filter_map(|(w, r)| brain::build(s, *w, r, 1).ok()?.checkpoint()))
        .collect();
    fuzz("checkpoints", 3, &seeds, |b| {
        for s in [&spec, &baseline] {
            for (w, r) in &places {
                let _ = brain::restore(s, *w, r, 1, b);
            }
        }
    });
}

#[test]
fn recordings_are_read_or_refused_never_crash() {
    let dir = std::env::temp_dir().join(format!("fuzz-recordings-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut seeds = Vec::new();
    for m in one_manifest_per_world() {
        let path = dir.join(m.world.scenario.as_str()).with_extension("mcap");
        let cfg = local_engine::LocalConfig { manifest: m, recording: Some(path.clone()), results_json: None };
        local_engine::run(&cfg, None, |_| {}).expect("session");
        seeds.push(std::fs::read(&path).expect("recording"));
    }
    let _ = std::fs::remove_dir_all(&dir);
    // Recordings of protocol 8, upgraded on read.
    for f in ["rescue", "snowdrift", "resonance"] {
        seeds.push(std::fs::read(repo().join(format!("tests/fixtures/protocol-8/{f}.mcap"))).expect("fixture"));
    }
    // Fewer cases: each parse reads a whole file.
    fuzz("recordings", 4, &seeds, |b| {
        if let Ok(rec) = recording::reader::Recording::parse(b) {
            let _ = recorder::summary::summarize(&rec);
        }
    });
}

#[test]
fn a_flipped_bit_in_a_recording_is_refused_or_changes_nothing_it_reads() {
    let dir = std::env::temp_dir().join(format!("flip-recordings-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let m = one_manifest_per_world().into_iter().next().expect("a manifest");
    let path = dir.join("flip.mcap");
    let cfg = local_engine::LocalConfig { manifest: m, recording: Some(path.clone()), results_json: None };
    local_engine::run(&cfg, None, |_| {}).expect("session");
    let bytes = std::fs::read(&path).expect("recording");
    let _ = std::fs::remove_dir_all(&dir);
    let whole = recording::reader::Recording::parse(&bytes).expect("reads");
    let content = |r: &recording::reader::Recording| {
        let msgs: Vec<(String, u64, Vec<u8>)> =
            r.messages.iter().map(|m| (m.topic.to_string(), m.log_time_ns, m.data.to_vec())).collect();
        (msgs, r.metadata.clone())
    };
    let reference = content(&whole);
    // 201 single-bit flips spread over the file (the count an outside
    // reviewer tried): each is refused as damaged, read as a cut file
    // (which `summary` reports incomplete), or reads exactly as written
    // (a flip in what is not read: the summary section, padding).
    let (mut refused, mut cut, mut same) = (0, 0, 0);
    for k in 0..201u64 {
        let at = (8 + k * (bytes.len() as u64 - 16) / 201) as usize;
        let mut b = bytes.clone();
        b[at] ^= 1 << (k % 8);
        match recording::reader::Recording::parse(&b) {
            Err(_) => refused += 1,
            Ok(r) if r.truncated.is_some() => cut += 1,
            Ok(r) => {
                assert!(content(&r) == reference, "a flip at byte {at} changed what the file reads as, unnoticed");
                same += 1;
            }
        }
    }
    eprintln!("201 flips: {refused} refused, {cut} read as cut, {same} read as written");
    assert!(refused > 100, "most flips land in checksummed chunks: {refused}");
}
