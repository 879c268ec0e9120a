//! `recorder watch` under tmux (send-keys and capture-pane): the live view
//! of a launched world, from another "terminal", then the replay of its
//! recording. `.ci/run` installs tmux when a fresh machine lacks it.

use integration_tests::*;
use std::process::Command;
use std::time::{Duration, Instant};

fn tmux(args: &[&str]) -> std::process::Output {
    Command::new("tmux").args(args).output().expect("tmux must be installed (.ci/run installs it)")
}

fn screen(name: &str) -> String {
    String::from_utf8_lossy(&tmux(&["capture-pane", "-p", "-t", name]).stdout).into_owned()
}

/// Waits until the pane shows what `ok` wants; returns that screen.
fn wait_for(name: &str, what: &str, ok: impl Fn(&str) -> bool, timeout: Duration) -> String {
    let until = Instant::now() + timeout;
    loop {
        let s = screen(name);
        if ok(&s) {
            return s;
        }
        assert!(Instant::now() < until, "the view never showed {what}:\n{s}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// The tick the header shows.
fn tick(screen: &str) -> Option<u64> {
    let rest = screen.split("· tick ").nth(1)?;
    rest.split_whitespace().next()?.parse().ok()
}

/// Starts `cmd` in a detached tmux session of a fixed size.
fn start(name: &str, cmd: &str) {
    let out = tmux(&["new-session", "-d", "-s", name, "-x", "160", "-y", "40", cmd]);
    assert!(out.status.success(), "tmux: {}", String::from_utf8_lossy(&out.stderr));
}

fn quit(name: &str) {
    tmux(&["send-keys", "-t", name, "q"]);
    let until = Instant::now() + Duration::from_secs(10);
    while tmux(&["has-session", "-t", name]).status.success() {
        assert!(Instant::now() < until, "q did not end the view:\n{}", screen(name));
        std::thread::sleep(Duration::from_millis(100));
    }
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
