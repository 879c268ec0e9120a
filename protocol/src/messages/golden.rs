//! Golden bytes: one sample of every message type, encoded, pinned in
//! `golden.txt`. A change in any encoding fails here; if the change is
//! meant, bump `PROTOCOL_VERSION`, regenerate with
//! `UPDATE_GOLDEN=1 cargo test -p protocol golden`, and give
//! `recording::upgrade` a step from the old version (its `golden.txt`
//! keeps every version's lines; a test there fails until it has the new
//! one's), so the recordings of the old one stay readable. A world's own parts
//! are opaque bytes here; each world pins its own (`worlds/src/<world>/`).

use super::*;
use crate::auth::Secret;
use crate::{decode, encode, Act, AgentId, AgentSpec, Emotion, Role, Scenario, SlotName, WorldId};
use serde::{de::DeserializeOwned, Serialize};
use std::fmt::Debug;

fn agent() -> AgentId {
    AgentId::new("helper").expect("id")
}

fn slot() -> SlotName {
    SlotName::new("helper").expect("id")
}

fn world() -> WorldId {
    WorldId::new("demo").expect("id")
}

/// A world's part, as generic code carries it: its version, then bytes.
fn part() -> WorldPart {
    WorldPart(vec![1, 0xaa, 0x02])
}

/// (name, encoded bytes, round-trip check) for every message type.
fn samples() -> Vec<(&'static str, Vec<u8>, bool)> {
    fn entry<T: Serialize + DeserializeOwned + PartialEq + Debug>(
        name: &'static str,
        msg: T,
    ) -> (&'static str, Vec<u8>, bool) {
        let bytes = encode(&msg);
        let back: T = decode(&bytes).expect(name);
        (name, bytes, back == msg)
    }
    vec![
        entry(
            "join",
            Join {
                agent: agent(),
                slot: Some(slot()),
                spec: Some(AgentSpec::ScriptedHelper {}),
                replace: false,
                authority: None,
                software: "0.1.0".to_string(),
                nonce: [4; 16],
            },
        ),
        entry(
            "join_empathic",
            Join {
                agent: agent(),
                slot: None,
                spec: Some(AgentSpec::Empathic {
                    empathy: 0.95,
                    defence: true,
                    trust: false,
                    snn: params::brain_config::SnnConfig::default(),
                }),
                replace: true,
                authority: Some(crate::auth::Authority { unix_ms: 1_797_000_000_000, mac: [9; 16] }),
                software: "0.1.0".to_string(),
                nonce: [4; 16],
            },
        ),
        entry(
            "notice",
            Notice {
                session: 7,
                body: NoticeBody::SlotLost { slot: slot(), reason: crate::LeaveReason::Replaced },
                mac: [2; 16],
            },
        ),
        entry(
            "agent_msg_ready",
            AgentMsg { body: AgentBody::Ready { telemetry: vec!["fe".to_string()] }, mac: [1; 16] },
        ),
        entry(
            "agent_msg_action",
            AgentMsg {
                body: AgentBody::Action(ActionBody {
                    tick: 300,
                    act: Act::LEFT,
                    shown: Emotion::Negative,
                    telemetry: vec![0.5],
                }),
                mac: [2; 16],
            },
        ),
        entry(
            "join_reply_welcome",
            JoinReply::Welcome(Box::new(Welcome {
                session: 0xdead_beef,
                world: world(),
                scenario: Scenario::new("rescue").expect("a name"),
                slot: slot(),
                slot_index: 0,
                role: Role::new("helper").expect("a name"),
                spec: AgentSpec::Greedy {},
                seed: 42,
                secret: Secret([3; 32]),
                proof: [5; 16],
            })),
        ),
        entry(
            "join_reply_refused",
            JoinReply::Refused(Refusal { reason: RefusalReason::SlotTaken, detail: "taken".to_string() }),
        ),
        entry(
            "observation",
            Observation { tick: 9, episode: 1, step: 3, phase: Phase::Task, reward: -1.0, done: false, view: part() },
        ),
        entry(
            "session_start",
            SessionEvent::Start(SessionStart {
                session: 1,
                world: world(),
                scenario: Scenario::new("rescue").expect("a name"),
                manifest: "[world]".to_string(),
                manifest_path: "m.toml".to_string(),
                root_seed: 7,
                protocol: 1,
                software: "0.1.0".to_string(),
                slots: vec![SlotInfo {
                    index: 0,
                    name: slot(),
                    role: Role::new("helper").expect("a name"),
                    spec: AgentSpec::ScriptedHelper {},
                    holder: Some(Holding {
                        agent: agent(),
                        spec: AgentSpec::ScriptedHelper {},
                        telemetry: vec!["fe".to_string()],
                    }),
                }],
                started_unix_ms: 1_700_000_000_000,
            }),
        ),
        entry(
            "session_end",
            SessionEvent::End(SessionEnd {
                session: 1,
                reason: EndReason::Completed,
                ticks: 250,
                episodes: 20,
                stats: Stats { accepted: 480, malformed: 1, ..Stats::default() },
                published: vec![("empathy/demo/truth".to_string(), 250)],
            }),
        ),
        entry(
            "roster_joined",
            RosterEvent {
                tick: 0,
                slot: 0,
                slot_name: slot(),
                agent: agent(),
                spec: AgentSpec::Wanderer {},
                change: RosterChange::Joined { telemetry: vec![] },
            },
        ),
        entry(
            "roster_left",
            RosterEvent {
                tick: 17,
                slot: 1,
                slot_name: slot(),
                agent: agent(),
                spec: AgentSpec::Random {},
                change: RosterChange::Left(LeaveReason::Vanished),
            },
        ),
        entry(
            "episode_start",
            EpisodeEvent::Start(EpisodeStart { episode: 0, phase: Phase::Task, first_tick: 0, layout: part() }),
        ),
        entry(
            "episode_start_self_experience",
            EpisodeEvent::Start(EpisodeStart {
                episode: 0,
                phase: Phase::SelfExperience,
                first_tick: 0,
                layout: part(),
            }),
        ),
        entry(
            "episode_end_self_experience",
            EpisodeEvent::End(EpisodeEnd {
                episode: 0,
                phase: Phase::SelfExperience,
                last_tick: 300,
                steps: 300,
                end: EpisodeEndReason::STEP_LIMIT,
                summary: EpisodeSummary::SelfExperience(SelfExperienceMetrics { steps: 300, hurt_ticks: vec![120, 0] }),
            }),
        ),
        entry(
            "episode_end",
            EpisodeEvent::End(EpisodeEnd {
                episode: 4,
                phase: Phase::Task,
                last_tick: 60,
                steps: 12,
                end: EpisodeEndReason::world("GoalReached"),
                summary: EpisodeSummary::Task(part()),
            }),
        ),
        entry(
            "truth",
            Truth {
                tick: 9,
                episode: 1,
                step: 3,
                phase: Phase::Task,
                agents: vec![AgentTruth { slot: 1, felt: Emotion::Negative, hurt: true, reward: -0.5 }],
                world: part(),
            },
        ),
        entry(
            "applied",
            Applied {
                tick: 9,
                slot: 0,
                agent: Some(agent()),
                source: ActSource::Agent,
                act: Act::DOWN,
                shown: Emotion::Neutral,
            },
        ),
        entry("brain_sample", BrainSample { tick: 9, values: vec![1.0, -0.25] }),
        entry(
            "view_batch",
            ViewBatch {
                items: vec![ViewItem { key: "empathy/demo/truth".to_string(), ago_ms: 40, data: vec![8, 1, 2] }],
            },
        ),
    ]
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

const GOLDEN_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/src/messages/golden.txt");

#[test]
fn golden_bytes_pin_the_wire_format() {
    let samples = samples();
    for (name, _, round_trips) in &samples {
        assert!(round_trips, "{name} does not round-trip");
    }
    let actual: String = samples.iter().map(|(n, b, _)| format!("{n} {}\n", hex(b))).collect();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(GOLDEN_PATH, &actual).expect("write golden");
        return;
    }
    let expected = std::fs::read_to_string(GOLDEN_PATH).expect("golden.txt (UPDATE_GOLDEN=1 creates it)");
    for (a, e) in actual.lines().zip(expected.lines()) {
        assert_eq!(a, e, "wire format changed: bump PROTOCOL_VERSION and UPDATE_GOLDEN=1");
    }
    assert_eq!(actual.lines().count(), expected.lines().count(), "golden.txt lists other messages");
}

#[test]
fn a_hand_decoded_action_matches_the_golden_layout() {
    // Spelled out by hand so the golden file is not the only witness:
    // the version, AgentBody::Action = variant 1, tick 300 = varint ac 02,
    // Act::LEFT = 3, Emotion::Negative = 1, telemetry len 1 + f32 0.5 LE,
    // then the 16-byte mac.
    let all = samples();
    let bytes = &all.iter().find(|(n, _, _)| *n == "agent_msg_action").expect("sample").1;
    let mut expected = vec![crate::PROTOCOL_VERSION, 1, 0xac, 0x02, 3, 1, 1, 0x00, 0x00, 0x00, 0x3f];
    expected.extend([2u8; 16]);
    assert_eq!(bytes, &expected);
}

#[test]
fn a_world_part_travels_as_its_bytes() {
    // An observation ends with its view: the part's length, then its bytes
    // as they are (the world's version first).
    let all = samples();
    let bytes = &all.iter().find(|(n, _, _)| *n == "observation").expect("sample").1;
    assert!(bytes.ends_with(&[3, 1, 0xaa, 0x02]), "{bytes:02x?}");
}
