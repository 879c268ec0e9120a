//! Terminal programs under tmux (`recorder watch`, `agent human`): a
//! detached session of a fixed size is the terminal, `send-keys` the
//! person, `capture-pane` what they see. `.ci/run` installs tmux when a
//! fresh machine lacks it.

use std::process::Command;
use std::time::{Duration, Instant};

pub fn tmux(args: &[&str]) -> std::process::Output {
    Command::new("tmux").args(args).output().expect("tmux must be installed (.ci/run installs it)")
}

/// What the pane shows now.
pub fn screen(name: &str) -> String {
    String::from_utf8_lossy(&tmux(&["capture-pane", "-p", "-t", name]).stdout).into_owned()
}

/// Waits until the pane shows what `ok` wants; returns that screen.
pub fn wait_for(name: &str, what: &str, ok: impl Fn(&str) -> bool, timeout: Duration) -> String {
    let until = Instant::now() + timeout;
    loop {
        let s = screen(name);
        if ok(&s) {
            return s;
        }
        assert!(Instant::now() < until, "the pane never showed {what}:\n{s}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Starts `cmd` in a detached tmux session of `w` × `h` characters.
pub fn start(name: &str, cmd: &str, (w, h): (u16, u16)) {
    let (w, h) = (w.to_string(), h.to_string());
    let out = tmux(&["new-session", "-d", "-s", name, "-x", &w, "-y", &h, cmd]);
    assert!(out.status.success(), "tmux: {}", String::from_utf8_lossy(&out.stderr));
}

/// Types `keys` (tmux key names: `q`, `Enter`, `C-c`).
pub fn keys(name: &str, keys: &str) {
    tmux(&["send-keys", "-t", name, keys]);
}

/// Whether the session still runs.
pub fn alive(name: &str) -> bool {
    tmux(&["has-session", "-t", name]).status.success()
}

/// Waits up to `timeout` for the session's program to end.
pub fn wait_gone(name: &str, why: &str, timeout: Duration) {
    let until = Instant::now() + timeout;
    while alive(name) {
        assert!(Instant::now() < until, "{why} did not end the program:\n{}", screen(name));
        std::thread::sleep(Duration::from_millis(100));
    }
}
