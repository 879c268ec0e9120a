//! `recorder watch` under tmux (send-keys and capture-pane): the live view
//! of a launched world, from another "terminal", then the replay of its
//! recording (tmux: `integration_tests::tmux`).

use integration_tests::tmux::{keys, wait_for, wait_gone};
use integration_tests::*;
use std::time::Duration;

/// The tick the header shows.
fn tick(screen: &str) -> Option<u64> {
    let rest = screen.split("· tick ").nth(1)?;
    rest.split_whitespace().next()?.parse().ok()
}

fn start(name: &str, cmd: &str) {
    integration_tests::tmux::start(name, cmd, (160, 40));
}

fn quit(name: &str) {
    keys(name, "q");
    wait_gone(name, "q", Duration::from_secs(10));
}

#[test]
fn the_live_view_follows_a_launched_world_and_the_replay_plays_its_recording() {
    let s = Scratch::new("watch");
    let world = world("watch");
    let port = free_port();
    let manifest = demo_manifest(&s, &world, port, 40, "pace_ms = 20");
    let rec = s.path("watched.mcap");
    let mut launch = Proc::spawn(
        &s,
        "launch",
        "env-server",
        &["launch", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
    );
    let watcher = bin("recorder");
    let live = format!("live-{world}");
    start(&live, &format!("{} watch --world {world} --connect tcp/127.0.0.1:{port}", watcher.display()));
    let first = wait_for(
        &live,
        "the world's slots and ticks",
        |s| {
            s.contains("(rescue)")
                && s.contains("helper")
                && s.contains("scripted-helper")
                && tick(s).is_some_and(|t| t > 0)
        },
        Duration::from_secs(30),
    );
    assert!(first.contains("ticks/s") && first.contains("live"), "{first}");
    // An agent standing on T or H hides the letter for a while (the helper
    // stands on H to rescue): the board must show both at some tick.
    wait_for(
        &live,
        "time going on, and the board's T and H",
        |s| tick(s) > tick(&first) && s.contains('T') && s.contains('H'),
        Duration::from_secs(20),
    );
    quit(&live);
    launch.succeed(Duration::from_secs(60));

    let replay = format!("replay-{world}");
    start(&replay, &format!("{} watch {} --speed 50", watcher.display(), rec.display()));
    let end = wait_for(
        &replay,
        "the replay played to its end",
        |s| s.contains("replay") && s.contains("· over") && s.contains("session over"),
        Duration::from_secs(60),
    );
    assert!(end.contains("helper") && end.contains("wanderer"), "{end}");
    quit(&replay);
}
