//! The engine's policies, tested without any transport.

use super::*;
use protocol::auth::{authorize, sign};
use protocol::decode;
use std::path::Path;
use worlds::rescue::measures::RescueMetrics;
use worlds::rescue::parts::View;
use worlds::rescue::Rescue;

fn manifest(episodes: u32, extra: &str) -> Manifest {
    manifest_se(episodes, extra, 0)
}

fn manifest_se(episodes: u32, extra: &str, se: u32) -> Manifest {
    let text = format!(
        r#"
[world]
id = "t"
scenario = "rescue"
seed = 11
episodes = {episodes}
{extra}
[self_experience]
steps = {se}

[[slots]]
name = "helper"
role = "helper"
agent = {{ kind = "scripted-helper" }}

[[slots]]
name = "wanderer"
role = "wanderer"
agent = {{ kind = "wanderer" }}
"#
    );
    Manifest::parse(&text, Path::new("t.toml")).expect("valid manifest")
}

fn id(s: &str) -> AgentId {
    AgentId::new(s).expect("id")
}

fn join_req(agent: &str, slot: Option<&str>) -> Join {
    Join {
        agent: id(agent),
        slot: slot.map(|s| SlotName::new(s).expect("id")),
        spec: None,
        replace: false,
        authority: None,
        software: "test".into(),
        nonce: [0; 16],
    }
}

fn welcome(reply: JoinReply) -> Welcome {
    match reply {
        JoinReply::Welcome(w) => *w,
        JoinReply::Refused(r) => panic!("refused: {r:?}"),
    }
}

fn refusal(reply: JoinReply) -> RefusalReason {
    match reply {
        JoinReply::Welcome(w) => panic!("welcomed: {w:?}"),
        JoinReply::Refused(r) => r.reason,
    }
}

struct Member {
    agent: AgentId,
    secret: Secret,
}

impl Member {
    fn msg(&self, body: AgentBody) -> Vec<u8> {
        let mut buf = Vec::new();
        encode(&sign(&self.secret, &WorldId::new("t").expect("id"), &self.agent, body, &mut buf))
    }

    fn action(&self, tick: u64, act: Act, shown: Emotion) -> Vec<u8> {
        self.msg(AgentBody::Action(ActionBody { tick, act, shown, telemetry: vec![] }))
    }
}

/// Joins and readies an agent in `slot`.
fn member(e: &mut Engine, agent: &str, slot: &str, secret_byte: u8) -> (Member, Vec<Out>) {
    let (reply, mut out) = e.join(join_req(agent, Some(slot)), Secret([secret_byte; 32]), 0);
    let w = welcome(reply);
    let m = Member { agent: id(agent), secret: w.secret };
    out.extend(e.agent_msg(&m.agent, &m.msg(AgentBody::Ready { telemetry: vec![] })));
    (m, out)
}

fn streams(out: &[Out]) -> Vec<String> {
    out.iter().map(|o| format!("{:?}", o.stream)).collect()
}

fn obs_for(out: &[Out], agent: &str) -> Option<Observation> {
    out.iter().find(|o| o.stream == Stream::Obs(id(agent))).map(|o| decode(&o.bytes).expect("obs"))
}

#[test]
fn the_world_starts_only_when_every_slot_is_ready() {
    let mut e = Engine::new(manifest(1, ""), 1);
    assert_eq!(e.waiting_for().len(), 2);
    let (reply, _) = e.join(join_req("h", Some("helper")), Secret([1; 32]), 0);
    let _ = welcome(reply);
    assert_eq!(e.waiting_for().len(), 2, "joined but not ready still blocks");
    let (_, out) = member(&mut e, "w", "wanderer", 2);
    assert!(streams(&out).iter().any(|s| s == "Roster"));
    assert_eq!(e.waiting_for(), vec!["helper (h joined, not ready)".to_string()]);
}

#[test]
fn join_rules() {
    let mut e = Engine::new(manifest(1, ""), 1);
    assert_eq!(refusal(e.join(join_req("a", Some("nope")), Secret([1; 32]), 0).0), RefusalReason::UnknownSlot);
    let w = welcome(e.join(join_req("a", None), Secret([1; 32]), 0).0);
    assert_eq!(w.slot.as_str(), "helper", "first free slot");
    assert_eq!(w.spec, AgentSpec::ScriptedHelper {}, "the manifest's kind");
    assert_eq!(w.seed, derive_seed(11, "agent/a"));
    assert_eq!(refusal(e.join(join_req("b", Some("helper")), Secret([2; 32]), 0).0), RefusalReason::SlotTaken);
    assert_eq!(
        refusal(e.join(join_req("a", Some("wanderer")), Secret([2; 32]), 0).0),
        RefusalReason::AgentAlreadyJoined
    );
    let mut wrong_kind = join_req("c", Some("wanderer"));
    wrong_kind.spec = Some(AgentSpec::Greedy {});
    assert_eq!(refusal(e.join(wrong_kind, Secret([3; 32]), 0).0), RefusalReason::KindCannotPlayRole);
    // Taking a live agent's slot needs the operator's authority.
    let mut replace = join_req("b", Some("helper"));
    replace.replace = true;
    assert_eq!(refusal(e.join(replace.clone(), Secret([4; 32]), 0).0), RefusalReason::NoAuthority);
    let key = WorldKey([9; 32]);
    e.set_world_key(key.clone());
    let now = 1_797_000_000_000;
    let world = WorldId::new("t").expect("id");
    replace.authority = Some(authorize(&WorldKey([8; 32]), &world, &id("b"), "helper", now));
    assert_eq!(refusal(e.join(replace.clone(), Secret([4; 32]), now).0), RefusalReason::NoAuthority, "wrong key");
    replace.authority = Some(authorize(&key, &world, &id("b"), "helper", now - AUTHORITY_WINDOW_MS - 1));
    assert_eq!(refusal(e.join(replace.clone(), Secret([4; 32]), now).0), RefusalReason::NoAuthority, "stale");
    replace.authority = Some(authorize(&key, &world, &id("b"), "helper", now));
    let (reply, out) = e.join(replace.clone(), Secret([4; 32]), now);
    assert_eq!(welcome(reply).slot.as_str(), "helper");
    let ev: RosterEvent = decode(&roster_out(&out).bytes).expect("roster");
    assert_eq!(ev.agent.as_str(), "a");
    assert_eq!(ev.change, RosterChange::Left(LeaveReason::Replaced));
    // The same authority again (a replay) is refused, even for a free
    // rival: it was good for one join.
    let mut again = join_req("c", Some("helper"));
    again.replace = true;
    again.authority = replace.authority.clone();
    assert_eq!(refusal(e.join(again, Secret([5; 32]), now + 10).0), RefusalReason::NoAuthority);
    assert_eq!(e.stats().refused_joins, 8);
}

/// A person who asks for more time to think than the slot's deadline
/// leaves is refused at the join, naming both; one who fits is welcomed.
#[test]
fn a_human_slower_than_the_slots_deadline_is_refused_at_the_join() {
    let mut e = Engine::new(manifest(1, "[timing]\naction_deadline_ms = 1500\n"), 1);
    let mut slow = join_req("p", Some("wanderer"));
    slow.spec = Some(AgentSpec::Human { think: 2.0 });
    let reply = e.join(slow, Secret([1; 32]), 0).0;
    let JoinReply::Refused(r) = reply else { panic!("welcomed: {reply:?}") };
    assert_eq!(r.reason, RefusalReason::KindCannotPlayRole);
    assert!(r.detail.contains("2250 ms") && r.detail.contains("1500 ms"), "{}", r.detail);
    let mut quick = join_req("p", Some("wanderer"));
    quick.spec = Some(AgentSpec::Human { think: 1.0 });
    assert_eq!(welcome(e.join(quick, Secret([1; 32]), 0).0).spec, AgentSpec::Human { think: 1.0 });
}

#[test]
fn a_welcome_proves_it_answers_this_join() {
    let mut e = Engine::new(manifest(1, ""), 1);
    let key = WorldKey([9; 32]);
    e.set_world_key(key.clone());
    let mut j = join_req("h", Some("helper"));
    j.nonce = [3; 16];
    let w = welcome(e.join(j, Secret([1; 32]), 0).0);
    assert!(protocol::auth::verify_welcome(&key, &[3; 16], &w));
    assert!(!protocol::auth::verify_welcome(&key, &[4; 16], &w), "not for another join");
    assert!(!protocol::auth::verify_welcome(&WorldKey([8; 32]), &[3; 16], &w), "not with another key");
    let forged = Welcome { secret: Secret([7; 32]), ..w };
    assert!(!protocol::auth::verify_welcome(&key, &[3; 16], &forged), "not with another secret");
}

#[test]
fn a_second_process_under_a_live_agents_id_does_not_take_its_slot() {
    let mut e = Engine::new(manifest(1, ""), 1);
    let (h, _) = member(&mut e, "h", "helper", 1);
    let (_w, _) = member(&mut e, "w", "wanderer", 2);
    e.start(0);
    // Anyone can read the id "w" off the roster; naming it is no proof.
    let (reply, out) = e.join(join_req("w", Some("wanderer")), Secret([7; 32]), 0);
    assert_eq!(refusal(reply), RefusalReason::HolderAlive);
    assert!(out.is_empty(), "nothing changes in the world");
    // The real wanderer still acts, with its own secret.
    e.agent_msg(&h.agent, &h.action(0, Act::STAY, Emotion::Neutral));
    e.agent_msg(&_w.agent, &_w.action(0, Act::STAY, Emotion::Neutral));
    assert!(e.tick_complete());
    assert_eq!(e.stats().unauthorized, 0);
    // Once the old process is gone (its token vanished), a restart gets in.
    e.vanished(&_w.agent);
    let w = welcome(e.join(join_req("w", Some("wanderer")), Secret([8; 32]), 0).0);
    assert_eq!(w.slot.as_str(), "wanderer");
}

#[test]
fn the_process_holding_a_slot_takes_it_back_when_its_welcome_was_lost() {
    use protocol::join_chain::JoinChain;
    let mut e = Engine::new(manifest(1, ""), 1);
    e.set_world_key(WorldKey([9; 32]));
    let mut chain = JoinChain::new(|b| b.fill(5));
    let mut first = join_req("w", Some("wanderer"));
    first.nonce = chain.next_nonce();
    let lost = welcome(e.join(first, Secret([1; 32]), 0).0);
    // Its Welcome never arrived: it asks again with the next link, and
    // gets the slot back with a new secret, no authority needed.
    let mut again = join_req("w", Some("wanderer"));
    again.nonce = chain.next_nonce();
    let (reply, out) = e.join(again.clone(), Secret([2; 32]), 0);
    let w = welcome(reply);
    assert_eq!((w.slot.as_str(), w.secret.0), ("wanderer", [2; 32]));
    assert_ne!(w.secret, lost.secret);
    // Told to the roster as a restart; no notice signed with a secret the
    // process never had.
    assert_eq!(streams(&out), ["Roster".to_string()]);
    // A copy of that join (anyone who read it has its nonce) is not the
    // process: the nonce hashes only to links already used.
    assert_eq!(refusal(e.join(again, Secret([3; 32]), 0).0), RefusalReason::HolderAlive);
    let mut guess = join_req("w", Some("wanderer"));
    guess.nonce = JoinChain::new(|b| b.fill(6)).next_nonce();
    assert_eq!(refusal(e.join(guess, Secret([3; 32]), 0).0), RefusalReason::HolderAlive);
    // Another id with a following nonce is still someone else.
    let mut other = join_req("x", Some("wanderer"));
    other.nonce = chain.next_nonce();
    assert_eq!(refusal(e.join(other, Secret([3; 32]), 0).0), RefusalReason::SlotTaken);
}

#[test]
fn a_holder_that_never_proves_itself_an_agent_loses_its_slot() {
    let mut e = Engine::new(manifest(1, ""), 1);
    // A real agent: token and Ready.
    let (_h, _) = member(&mut e, "h", "helper", 1);
    // A raw join, never a token, never a Ready.
    welcome(e.join(join_req("x", Some("wanderer")), Secret([2; 32]), 1_000).0);
    let tokens = |a: &AgentId| a.as_str() == "h";
    assert!(e.expire_unproven(1_000 + TOKEN_GRACE_MS - 1, tokens).is_empty(), "within its grace");
    let out = e.expire_unproven(1_000 + TOKEN_GRACE_MS, tokens);
    let left: Vec<RosterEvent> =
        out.iter().filter(|o| o.stream == Stream::Roster).map(|o| decode(&o.bytes).expect("roster")).collect();
    assert_eq!(left.len(), 1);
    assert_eq!((left[0].agent.as_str(), &left[0].change), ("x", &RosterChange::Left(LeaveReason::Vanished)));
    // The honest wanderer gets the slot; the helper kept its own.
    let (_w, _) = member(&mut e, "w", "wanderer", 3);
    assert!(e.waiting_for().is_empty());
    // A token but no Ready: gone after the Ready grace.
    let mut e = Engine::new(manifest(1, ""), 1);
    welcome(e.join(join_req("y", Some("wanderer")), Secret([4; 32]), 0).0);
    let all = |_: &AgentId| true;
    assert!(e.expire_unproven(READY_GRACE_MS - 1, all).is_empty());
    let out = e.expire_unproven(READY_GRACE_MS, all);
    assert!(out.iter().any(|o| o.stream == Stream::Roster));
    assert_eq!(e.waiting_for().len(), 2, "both slots free again: {:?}", e.waiting_for());
}

#[test]
fn a_silent_holder_gives_its_slot_to_a_restart_whatever_its_token_says() {
    let mut e = Engine::new(manifest(1, ""), 1);
    let (w, _) = member(&mut e, "w", "wanderer", 1);
    let v = e.holders_version();
    // Heard at 1 s (its Ready, say): a second process is refused until the
    // holder has been silent for HOLDER_SILENT_MS.
    let beat = w.msg(AgentBody::Ready { telemetry: vec![] });
    e.agent_msg_admitted(&w.agent, &beat, v, 1_000);
    let silent = protocol::limits::HOLDER_SILENT_MS;
    let again = || join_req("w", Some("wanderer"));
    assert_eq!(refusal(e.join(again(), Secret([2; 32]), 1_000 + silent - 1).0), RefusalReason::HolderAlive);
    // A message that is not the holder's proves nothing.
    let forger = Member { agent: id("w"), secret: Secret([9; 32]) };
    e.agent_msg_admitted(&w.agent, &forger.msg(AgentBody::Ready { telemetry: vec![] }), v + 1, 1_000 + silent);
    let (reply, out) = e.join(again(), Secret([3; 32]), 1_000 + silent);
    assert_eq!(welcome(reply).secret, Secret([3; 32]));
    // The old process, if it lives after all, is told it lost the slot.
    assert!(out.iter().any(|o| o.stream == Stream::Notice(id("w"))));
}

#[test]
fn bad_messages_are_counted_and_dropped() {
    let mut e = Engine::new(manifest(1, ""), 1);
    let (h, _) = member(&mut e, "h", "helper", 1);
    let (_w, _) = member(&mut e, "w", "wanderer", 2);
    e.start(0);
    assert!(e.agent_msg(&h.agent, b"garbage").is_empty());
    assert_eq!(e.stats().malformed, 1);
    // a stranger, and someone forging the helper's action
    e.agent_msg(&id("x"), &h.action(0, Act::UP, Emotion::Neutral));
    assert_eq!(e.stats().unknown_agent, 1);
    let forger = Member { agent: id("h"), secret: Secret([9; 32]) };
    e.agent_msg(&h.agent, &forger.action(0, Act::UP, Emotion::Neutral));
    assert_eq!(e.stats().unauthorized, 1);
    // the wanderer cannot act for the helper by publishing on its key
    let w_as_h = Member { agent: id("h"), secret: Secret([2; 32]) };
    e.agent_msg(&h.agent, &w_as_h.action(0, Act::UP, Emotion::Neutral));
    assert_eq!(e.stats().unauthorized, 2);
    // stale and duplicate
    e.agent_msg(&h.agent, &h.action(5, Act::UP, Emotion::Neutral));
    assert_eq!(e.stats().stale, 1);
    e.agent_msg(&h.agent, &h.action(0, Act::UP, Emotion::Neutral));
    e.agent_msg(&h.agent, &h.action(0, Act::DOWN, Emotion::Neutral));
    assert_eq!((e.stats().accepted, e.stats().duplicate), (1, 1));
    assert!(!e.tick_complete(), "the wanderer has not acted");
}

#[test]
fn a_tick_waits_for_everyone_then_applies_and_emits() {
    let mut e = Engine::new(manifest(1, ""), 1);
    let (h, _) = member(&mut e, "h", "helper", 1);
    let (w, _) = member(&mut e, "w", "wanderer", 2);
    let out = e.start(0);
    assert_eq!(streams(&out)[..2], ["Session".to_string(), "Episode".to_string()]);
    let first = obs_for(&out, "h").expect("the helper is shown tick 0");
    assert_eq!((first.tick, first.step, first.done), (0, 0, false));
    e.agent_msg(&h.agent, &h.action(0, Act::UP, Emotion::Neutral));
    assert!(!e.tick_complete());
    e.agent_msg(&w.agent, &w.action(0, Act::STAY, Emotion::Negative));
    assert!(e.tick_complete());
    let out = e.advance();
    let s = streams(&out);
    assert!(s.contains(&"Shown(SlotName(\"helper\"))".to_string()), "{s:?}");
    assert_eq!(s.iter().filter(|x| x.starts_with("Obs")).count(), 2);
    assert_eq!(s.last().map(String::as_str), Some("Truth"));
    let next = obs_for(&out, "h").expect("tick 1");
    assert_eq!((next.tick, next.step, next.reward), (1, 1, -1.0));
    // the wanderer's shown expression reaches the helper unchanged
    let Some(View::Task(v)) = worlds::rescue::minds::view_of(&next) else { unreachable!("a rescue view") };
    assert_eq!(v.others[0].expression, Emotion::Negative);
}

#[test]
fn missing_actions_are_filled_then_the_silent_agent_loses_its_slot() {
    let mut e = Engine::new(manifest(1, "[timing]\nmissed_limit = 2\n"), 1);
    let (h, _) = member(&mut e, "h", "helper", 1);
    let (_w, _) = member(&mut e, "w", "wanderer", 2);
    e.start(0);
    for tick in 0..2 {
        e.agent_msg(&h.agent, &h.action(tick, Act::STAY, Emotion::Neutral));
        let out = e.advance(); // deadline passed without the wanderer
        let applied: Applied = decode(
            &out.iter()
                .find(|o| o.stream == Stream::Shown(SlotName::new("wanderer").expect("id")))
                .expect("applied")
                .bytes,
        )
        .expect("decode");
        assert_eq!((applied.source, applied.act), (ActSource::Missed, Act::STAY));
        if tick == 1 {
            let left = out.iter().find(|o| o.stream == Stream::Roster).expect("roster");
            let ev: RosterEvent = decode(&left.bytes).expect("decode");
            assert_eq!(ev.change, RosterChange::Left(LeaveReason::Unresponsive));
        }
    }
    assert_eq!(e.stats().missed, 2);
    // the world goes on without it: only the helper is awaited
    e.agent_msg(&h.agent, &h.action(2, Act::STAY, Emotion::Neutral));
    assert!(e.tick_complete());
    e.advance();
    assert_eq!(e.stats().vacant, 1);
    // and it can come back to its slot, awaited from the next tick
    let (back, _) = member(&mut e, "w", "wanderer", 3);
    e.agent_msg(&h.agent, &h.action(3, Act::STAY, Emotion::Neutral));
    assert!(e.tick_complete(), "a rejoined agent is not awaited mid-tick");
    let out = e.advance();
    assert!(obs_for(&out, "w").is_some());
    assert!(!e.tick_complete());
    e.agent_msg(&back.agent, &back.action(4, Act::STAY, Emotion::Neutral));
    e.agent_msg(&h.agent, &h.action(4, Act::STAY, Emotion::Neutral));
    assert!(e.tick_complete());
}

#[test]
fn a_vanished_agent_is_not_waited_for() {
    let mut e = Engine::new(manifest(1, ""), 1);
    let (h, _) = member(&mut e, "h", "helper", 1);
    let (w, _) = member(&mut e, "w", "wanderer", 2);
    e.start(0);
    e.agent_msg(&h.agent, &h.action(0, Act::STAY, Emotion::Neutral));
    let out = e.vanished(&w.agent);
    let ev: RosterEvent = decode(&roster_out(&out).bytes).expect("decode");
    assert_eq!(ev.change, RosterChange::Left(LeaveReason::Vanished));
    assert!(e.tick_complete());
}

fn roster_out(out: &[Out]) -> &Out {
    out.iter().find(|o| o.stream == Stream::Roster).expect("a roster event")
}

#[test]
fn an_agent_that_loses_its_slot_gets_a_notice_only_it_can_verify() {
    let mut e = Engine::new(manifest(1, "[timing]\nmissed_limit = 1\n"), 1);
    let (h, _) = member(&mut e, "h", "helper", 1);
    let (w, _) = member(&mut e, "w", "wanderer", 2);
    e.start(0);
    e.agent_msg(&h.agent, &h.action(0, Act::STAY, Emotion::Neutral));
    let out = e.advance(); // the wanderer missed its deadline: vacated
    let n = out.iter().find(|o| o.stream == Stream::Notice(w.agent.clone())).expect("a notice to the wanderer");
    let notice: protocol::Notice = decode(&n.bytes).expect("decode");
    let world = WorldId::new("t").expect("id");
    assert!(protocol::auth::verify_notice(&w.secret, &world, &w.agent, &notice));
    assert!(!protocol::auth::verify_notice(&h.secret, &world, &w.agent, &notice), "another secret cannot have made it");
    assert!(matches!(notice.body, protocol::NoticeBody::SlotLost { reason: LeaveReason::Unresponsive, .. }));
}

/// Runs a whole session in-process with the scripted brains.
fn run_session(episodes: u32) -> (Vec<Out>, Engine) {
    run_session_se(episodes, 0)
}

fn run_session_se(episodes: u32, se: u32) -> (Vec<Out>, Engine) {
    let mut e = Engine::new(manifest_se(episodes, "", se), 1);
    let (h, _) = member(&mut e, "h", "helper", 1);
    let (w, _) = member(&mut e, "w", "wanderer", 2);
    let mut hb = brain::build(&AgentSpec::ScriptedHelper {}, &Rescue, "helper", 1).expect("a helper");
    let mut wb = brain::build(&AgentSpec::Wanderer {}, &Rescue, "wanderer", 2).expect("a wanderer");
    let mut all = e.start(0);
    let mut last = all.clone();
    while e.state() == State::Running {
        // Every observation in order: a terminal one, then the next
        // episode's first, may come out of the same advance.
        for o in &last {
            let Stream::Obs(agent) = &o.stream else {
                continue;
            };
            let obs: Observation = decode(&o.bytes).expect("obs");
            let (m, b) = if agent == &h.agent { (&h, &mut hb) } else { (&w, &mut wb) };
            if obs.done {
                b.end_episode(&obs);
            } else {
                let d = b.act(&obs);
                e.agent_msg(&m.agent, &m.action(obs.tick, d.act, d.shown));
            }
        }
        assert!(e.tick_complete());
        last = e.advance();
        all.extend(last.iter().cloned());
    }
    (all, e)
}

#[test]
fn a_whole_session_runs_and_counts_what_it_published() {
    let (all, e) = run_session(5);
    assert_eq!(e.results().len(), 5);
    let end = all.last().expect("session end");
    let SessionEvent::End(end) = decode::<SessionEvent>(&end.bytes).expect("decode") else {
        panic!("the last message is the session end");
    };
    assert_eq!(end.reason, EndReason::Completed);
    assert_eq!(end.episodes, 5);
    let total: u64 = end.published.iter().map(|(_, n)| n).sum();
    assert_eq!(total as usize, all.len() - 1, "every message but the end is counted");
    // the scripted helper rescues whenever the wanderer was trapped in time
    // (and the check must have had such an episode to look at)
    let mut checked = 0;
    for s in e.results() {
        let m: RescueMetrics =
            worlds::part::decode("rescue", worlds::rescue::VERSION, s).expect("a rescue session has rescue results");
        if m.onset.is_some_and(|o| o + 2 < m.steps) {
            assert!(m.rescues >= 1 || !m.goal, "{m:?}");
            checked += 1;
        }
    }
    assert!(checked > 0, "no episode had the wanderer trapped in time: {:?}", e.results());
}

#[test]
fn self_experience_comes_first_and_is_not_a_result() {
    let (all, e) = run_session_se(3, 40);
    let episodes: Vec<EpisodeEvent> =
        all.iter().filter(|o| o.stream == Stream::Episode).map(|o| decode(&o.bytes).expect("episode event")).collect();
    let EpisodeEvent::Start(first) = &episodes[0] else { panic!("starts with a start") };
    assert_eq!(first.phase, Phase::SelfExperience);
    let EpisodeEvent::End(se_end) = &episodes[1] else { panic!("then its end") };
    assert_eq!((se_end.phase, se_end.steps), (Phase::SelfExperience, 40));
    let EpisodeSummary::SelfExperience(m) = &se_end.summary else { panic!("self-experience measures") };
    assert!(m.hurt_ticks[1] > 0, "the random walker got hurt: {m:?}");
    let EpisodeEvent::Start(task) = &episodes[2] else { panic!("then the task") };
    assert_eq!((task.phase, task.episode), (Phase::Task, 0));
    assert_eq!(e.results().len(), 3, "only task episodes are results");
}

#[test]
fn same_manifest_same_session() {
    let (a, _) = run_session(4);
    let (b, _) = run_session(4);
    assert_eq!(a, b);
}

#[test]
fn interrupt_ends_the_episode_and_the_session() {
    let mut e = Engine::new(manifest(3, ""), 1);
    member(&mut e, "h", "helper", 1);
    member(&mut e, "w", "wanderer", 2);
    e.start(0);
    let out = e.interrupt();
    let s = streams(&out);
    assert_eq!(
        s,
        ["Episode", "Notice(AgentId(\"h\"))", "Notice(AgentId(\"w\"))", "Session"].map(String::from).to_vec(),
        "every agent hears the end privately too"
    );
    assert_eq!(e.state(), State::Finished);
    assert!(e.results().is_empty(), "an interrupted episode is not a result");
    let (reply, _) = e.join(join_req("late", None), Secret([5; 32]), 0);
    assert_eq!(refusal(reply), RefusalReason::SessionOver);
}
