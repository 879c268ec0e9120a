//! A terminal closed under a running [`terminal::Screen`] (a killed tmux
//! pane, a dropped ssh session): giving it back must neither panic nor
//! abort. The test runs itself again as the helper, inside a pseudo-terminal
//! of its own (util-linux `script`), then kills `script`, which closes that
//! terminal under the helper's screen.

use ratatui::widgets::Paragraph;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Set in the helper's environment: where it writes how far it got.
const HELPER: &str = "TERMINAL_CLOSED_TEST_STATE";
const NAME: &str = "a_screen_whose_terminal_closes_is_given_back_without_a_panic";

#[test]
fn a_screen_whose_terminal_closes_is_given_back_without_a_panic() {
    if let Some(state) = std::env::var_os(HELPER) {
        return helper(Path::new(&state));
    }
    let dir = std::env::temp_dir().join(format!("terminal-closed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let state = dir.join("state");
    let exe = std::env::current_exe().expect("this test's binary");
    let cmd = format!("{} --exact {NAME} --nocapture --test-threads=1", exe.display());
    let mut script = Command::new("script")
        .args(["-q", "-f", "-e", "-c", &cmd, "/dev/null"])
        .env(HELPER, &state)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("util-linux `script`, for a pseudo-terminal");
    let taken = wait_for(&state, "taken", Duration::from_secs(30));
    let helper_pid = taken.as_deref().and_then(|s| s.split_whitespace().nth(1)).map(str::to_string);
    // The terminal goes: its master side closes with `script`.
    let _ = script.kill();
    let _ = script.wait();
    let given_back = wait_for(&state, "given back", Duration::from_secs(30));
    if let Some(pid) = &helper_pid {
        // Whatever happened, it must not outlive the test.
        let _ = Command::new("kill").args(["-9", pid]).status();
    }
    let last = std::fs::read_to_string(&state).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(taken.is_some(), "the helper never took its terminal (state: {last:?})");
    assert!(
        given_back.is_some(),
        "the helper did not give back its closed terminal: it panicked or aborted (last state: {last:?})"
    );
}

/// The state file once it starts with `word`, or `None` after `limit`.
fn wait_for(state: &Path, word: &str, limit: Duration) -> Option<String> {
    let until = Instant::now() + limit;
    while Instant::now() < until {
        if let Ok(s) = std::fs::read_to_string(state) {
            if s.starts_with(word) {
                return Some(s);
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    None
}

/// In the pseudo-terminal: take it, draw until it has gone, give it back.
fn helper(state: &Path) {
    let write = |s: &str| std::fs::write(PathBuf::from(state), s).expect("the state file");
    // What is tested is a closed terminal's writes, not its hangup signal
    // (a player's agent handles SIGHUP itself, by saying Leave).
    // SAFETY: ignoring a signal installs no handler code.
    unsafe { nix::sys::signal::signal(nix::sys::signal::Signal::SIGHUP, nix::sys::signal::SigHandler::SigIgn) }
        .expect("ignore SIGHUP");
    let mut screen = terminal::Screen::take().expect("a terminal");
    write(&format!("taken {}", std::process::id()));
    let until = Instant::now() + Duration::from_secs(30);
    let mut frame = 0u64;
    // Every frame differs, so every draw writes to the terminal.
    while screen.draw(|f| f.render_widget(Paragraph::new(format!("frame {frame}")), f.area())).is_ok() {
        frame += 1;
        if Instant::now() > until {
            write("never closed");
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    write("closed");
    drop(screen);
    terminal::restore();
    write("given back");
}
