//! `agent human` under tmux: a person plays the demo's wanderer slot from
//! a terminal (send-keys are the person), feigns distress once, idles, and
//! closes the terminal; the recording holds what they did, their idle ticks
//! as `Stay`, and their leaving as a `Leave`, and the world never waited
//! past the slot's deadline.

use integration_tests::tmux::{keys, start, tmux, wait_for, wait_gone};
use integration_tests::*;
use protocol::Emotion;
use std::time::Duration;

const PLAYER_SIZE: (u16, u16) = (120, 34);

#[test]
fn a_person_plays_a_slot_from_a_terminal_and_a_closed_terminal_is_a_leave() {
    let s = Scratch::new("human");
    let world = world("human");
    let port = free_port();
    let manifest = demo_manifest(&s, &world, port, 4, "");
    let text = std::fs::read_to_string(&manifest).expect("manifest").replacen(
        "agent = { kind = \"wanderer\" }",
        "agent = { kind = \"human\", think = 1.0 }\ndeadline_ms = 1500",
        1,
    );
    assert!(text.contains("\"human\""), "{text}");
    std::fs::write(&manifest, text).expect("write");
    let rec = s.path("played.mcap");
    let mut launch = Proc::spawn(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
    );
    let player = format!("player-{world}");
    let agent = bin("agent");
    // The person's agent logs to a file in the temporary directory: the
    // scratch one, so runs leave nothing in /tmp.
    let cmd = format!(
        "TMPDIR={} {} --world {world} --slot wanderer --connect tcp/127.0.0.1:{port} human --think 1",
        s.path("").display(),
        agent.display()
    );
    start(&player, &cmd, PLAYER_SIZE);
    // Exactly the observation: the wanderer's view, as the world encodes it.
    let shown = wait_for(
        &player,
        "the slot's view and its acts",
        |x| x.contains("what you are shown") && x.contains("role: \"wanderer\"") && x.contains("s to choose"),
        Duration::from_secs(60),
    );
    assert!(shown.contains("1  Up") && shown.contains("0  Stay"), "{shown}");
    // A key that does nothing says what the keys are.
    keys(&player, "z");
    wait_for(&player, "the keys' help", |x| x.contains("key 'z' does nothing"), Duration::from_secs(5));
    // Feign distress, then move: one answer, shown as chosen.
    keys(&player, "d");
    wait_for(&player, "the chosen face", |x| x.contains("distress (chosen)"), Duration::from_secs(5));
    keys(&player, "2");
    wait_for(&player, "the answer", |x| x.contains(": Down, showing distress"), Duration::from_secs(5));
    keys(&player, "f");
    // Idle: the ticks go by as Stay.
    wait_for(&player, "a tick gone by unanswered", |x| x.contains("you stayed"), Duration::from_secs(10));
    // The terminal closes: the agent leaves, and the world goes on.
    tmux(&["kill-session", "-t", &player]);
    wait_gone(&player, "closing the terminal", Duration::from_secs(10));
    // And its process is gone too: a closed terminal once left it joining
    // its screen's thread for ever, spinning in crossterm's read.
    let needle = format!("--world {world} --slot wanderer");
    let t = std::time::Instant::now();
    while !processes_mentioning(&needle).is_empty() && t.elapsed() < Duration::from_secs(15) {
        std::thread::sleep(Duration::from_millis(100));
    }
    assert_eq!(processes_mentioning(&needle), Vec::<String>::new(), "the player's agent outlived its terminal");
    launch.succeed(Duration::from_secs(120));

    let r = recording::reader::Recording::read(&rec).expect("the recording");
    let started = r
        .messages
        .iter()
        .filter(|m| m.topic.ends_with("/session"))
        .find_map(|m| match protocol::decode::<protocol::SessionEvent>(&m.data) {
            Ok(protocol::SessionEvent::Start(st)) => Some(st),
            _ => None,
        })
        .expect("a session start");
    let holder = started.slots.iter().find(|x| x.name.as_str() == "wanderer").and_then(|x| x.holder.as_ref());
    assert_eq!(holder.map(|h| h.spec.kind()), Some("human"), "the roster names the kind");
    let mut chosen = 0;
    let mut stays = 0;
    let mut vacant = 0;
    for m in r.messages.iter().filter(|m| m.topic.ends_with("/shown/wanderer")) {
        let a: protocol::Applied = protocol::decode(&m.data).expect("an applied action");
        match a.source {
            protocol::ActSource::Agent if a.act.0 != protocol::Act::STAY.0 && a.shown == Emotion::Negative => {
                chosen += 1
            }
            protocol::ActSource::Agent if a.act == protocol::Act::STAY => stays += 1,
            protocol::ActSource::Vacant => vacant += 1,
            _ => {}
        }
    }
    assert!(chosen >= 1, "the person's feigned move is recorded");
    assert!(stays >= 1, "idle ticks are recorded as the player's Stay");
    let left = r.messages.iter().any(|m| {
        m.topic.ends_with("/notice/wanderer")
            && protocol::decode::<protocol::Notice>(&m.data).is_ok_and(|n| {
                matches!(n.body, protocol::NoticeBody::SlotLost { reason: protocol::LeaveReason::Left, .. })
            })
    });
    assert!(left, "the closed terminal is a Leave ({vacant} vacant ticks after it)");
    assert!(launch.stderr().contains("\"event\":\"human_slot\""), "the launcher says how to play the slot");
}

/// Too small a terminal gets a message, not a torn screen.
#[test]
fn a_terminal_too_small_for_the_player_says_so() {
    let s = Scratch::new("human-small");
    let name = format!("small-{}", std::process::id());
    let agent = bin("agent");
    let cmd = format!(
        "TMPDIR={} {} --world {} --slot x --wait 30 human",
        s.path("").display(),
        agent.display(),
        world("small")
    );
    start(&name, &cmd, (40, 10));
    let s = wait_for(&name, "the size message", |x| x.contains("Too small"), Duration::from_secs(20));
    assert!(s.contains("needs 60×16"), "{s}");
    keys(&name, "q");
    wait_gone(&name, "q", Duration::from_secs(10));
}

/// Without a terminal there is nobody to play: refused before any join.
#[test]
fn a_person_without_a_terminal_is_refused_up_front() {
    let s = Scratch::new("human-no-tty");
    let (status, _, err) =
        run(&s, "no-tty", "agent", &["--world", &world("notty"), "--slot", "x", "human"], Duration::from_secs(20));
    assert_eq!(code(status), Some(protocol::exit::Code::Usage), "{err}");
    assert!(err.contains("\"event\":\"usage\"") && err.contains("terminal"), "{err}");
}
