//! `recorder watch`: a live terminal view of a running world, or a replay
//! of a recording at a chosen speed.
//!
//! Live, it is read-only and invisible to the world: it declares no
//! liveliness token and proves nothing, so no world waits for it and it
//! holds no secret. It subscribes to the viewers' feed (`keys::view`): the
//! env-server's copies of what a view shows (session, roster, episodes,
//! truth, applied actions, telemetry — not the observations, most of a
//! world's traffic), batched at most ten times a second and sent with
//! dropping congestion control, so a slow or stopped view never holds the
//! world up. Its callback never blocks either: each batch goes into a
//! bounded queue with `try_send`, and when the view falls behind the
//! surplus is dropped and counted. Mid-session it asks for the session
//! start as the recorder does.
//!
//! [`state`] folds messages into what is shown (pure, tested without a
//! terminal); [`view`] draws it.

pub mod state;
pub mod view;

use protocol::keys;
use protocol::net::NetConfig;
use protocol::{ViewBatch, WorldId};
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};
use recorder::error::{Error, Result};
use state::WatchState;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, TrySendError};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Batches the live view holds before it drops (a few seconds' worth: the
/// env-server sends at most ten a second).
pub const QUEUE: usize = 64;
/// Redraws per second.
const FPS: u64 = 10;

#[derive(Debug, Clone)]
pub enum Source {
    Live { world: WorldId, net: NetConfig },
    Replay { file: PathBuf, speed: f64 },
}

/// One message of the world, its key and arrival time (ms since the view
/// started).
type Message = (String, Vec<u8>, u64);

fn now_ms(start: Instant) -> u64 {
    start.elapsed().as_millis() as u64
}

/// What the keys asked for.
enum Key {
    Quit,
    Pause,
    Faster,
    Slower,
    Other,
}

fn key(timeout: Duration) -> Result<Option<Key>> {
    let io = |e: std::io::Error| Error::Input(format!("the terminal: {e}"));
    if !event::poll(timeout).map_err(io)? {
        return Ok(None);
    }
    Ok(match event::read().map_err(io)? {
        Event::Key(k) if k.kind == KeyEventKind::Press => Some(match k.code {
            KeyCode::Char('q') | KeyCode::Esc => Key::Quit,
            KeyCode::Char('c') if k.modifiers.contains(KeyModifiers::CONTROL) => Key::Quit,
            KeyCode::Char(' ') => Key::Pause,
            KeyCode::Char('+') | KeyCode::Char('=') => Key::Faster,
            KeyCode::Char('-') => Key::Slower,
            _ => Key::Other,
        }),
        _ => Some(Key::Other),
    })
}

/// Runs the view until `q` (or Ctrl-C) is pressed.
pub fn run(source: Source) -> Result<()> {
    if !std::io::stdout().is_terminal() {
        return Err(Error::Input("recorder watch draws on a terminal: run it in one".to_string()));
    }
    match source {
        Source::Live { world, net } => live(world, net),
        Source::Replay { file, speed } => replay(file, speed),
    }
}

fn draw_loop(
    mut step: impl FnMut(&mut WatchState, &mut String, Option<Key>) -> bool,
    state: &mut WatchState,
) -> Result<()> {
    let mut terminal = terminal::Screen::take().map_err(|e| Error::Input(format!("the terminal: {e}")))?;
    let mut mode = String::new();
    let result = (|| -> Result<()> {
        loop {
            let pressed = key(Duration::from_millis(1000 / FPS))?;
            if matches!(pressed, Some(Key::Quit)) {
                return Ok(());
            }
            if !step(state, &mut mode, pressed) {
                return Ok(());
            }
            terminal.draw(|f| view::draw(f, state, &mode)).map_err(|e| Error::Input(format!("the terminal: {e}")))?;
        }
    })();
    drop(terminal);
    result
}

fn live(world: WorldId, net: NetConfig) -> Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .map_err(|e| Error::Input(format!("cannot start the runtime: {e}")))?;
    let start = Instant::now();
    let dropped = Arc::new(AtomicU64::new(0));
    let (tx, rx) = sync_channel::<Vec<Message>>(QUEUE);
    let zerr = |what: &'static str| move |source: zenoh::Error| Error::Zenoh { what, source };
    let (session, subscriber) = rt.block_on(async {
        let session = net.open().await?;
        let d = dropped.clone();
        let t = tx.clone();
        let sub = session
            .declare_subscriber(keys::view(&world))
            .callback(move |s| {
                let now = now_ms(start);
                let Ok(batch) = protocol::decode::<ViewBatch>(&s.payload().to_bytes()) else { return };
                let items: Vec<Message> =
                    batch.items.into_iter().map(|i| (i.key, i.data, now.saturating_sub(u64::from(i.ago_ms)))).collect();
                let n = items.len() as u64;
                // Never wait: a full queue loses this batch, its messages
                // counted.
                if let Err(TrySendError::Full(_)) = t.try_send(items) {
                    d.fetch_add(n, Ordering::Relaxed);
                }
            })
            .await
            .map_err(zerr("subscribe to the world's view feed"))?;
        Ok::<_, Error>((session, sub))
    })?;
    // A session already running: its start, asked of the env-server every
    // second until one is seen (the first ask may go out before the link
    // is up, or before the env-server runs).
    let started = Arc::new(std::sync::atomic::AtomicBool::new(false));
    {
        let (session, world, started, tx) = (session.clone(), world.clone(), started.clone(), tx.clone());
        rt.spawn(async move {
            while !started.load(Ordering::Relaxed) {
                if let Ok(replies) =
                    protocol::net::ask_all(&session, keys::session(&world)).timeout(Duration::from_millis(500)).await
                {
                    while let Ok(r) = replies.recv_async().await {
                        if let Ok(s) = r.result() {
                            let m = (s.key_expr().as_str().to_string(), s.payload().to_bytes().into_owned(), 0);
                            let _ = tx.try_send(vec![m]);
                        }
                    }
                }
                tokio::time::sleep(Duration::from_secs(1)).await;
            }
        });
    }
    let mut state = WatchState::new(Some(world));
    let drain = |state: &mut WatchState, rx: &Receiver<Vec<Message>>| {
        while let Ok(batch) = rx.try_recv() {
            for (topic, data, at) in batch {
                state.feed(&topic, &data, at);
            }
        }
    };
    let result = draw_loop(
        |state, mode, _| {
            drain(state, &rx);
            started.store(state.scenario.is_some(), Ordering::Relaxed);
            state.dropped = dropped.load(Ordering::Relaxed);
            *mode = "live".to_string();
            true
        },
        &mut state,
    );
    drop(subscriber);
    rt.block_on(async {
        let _ = session.close().await;
    });
    result
}

fn replay(file: PathBuf, speed: f64) -> Result<()> {
    let rec = recording::reader::Recording::read(&file)?;
    let mut messages: Vec<_> = rec.messages.iter().collect();
    messages.sort_by_key(|m| m.log_time_ns);
    let t0 = messages.first().map_or(0, |m| m.log_time_ns);
    let total = messages.len();
    let mut state = WatchState::new(rec.world());
    let mut next = 0;
    // Recording time (ns since its first message) reached so far.
    let mut at_ns = 0.0f64;
    let mut speed = speed;
    let mut paused = false;
    let mut last = Instant::now();
    draw_loop(
        |state, mode, pressed| {
            match pressed {
                Some(Key::Pause) => paused = !paused,
                Some(Key::Faster) => speed *= 2.0,
                Some(Key::Slower) => speed /= 2.0,
                _ => {}
            }
            let elapsed = last.elapsed();
            last = Instant::now();
            if !paused {
                at_ns += elapsed.as_nanos() as f64 * speed;
            }
            while next < total && (messages[next].log_time_ns - t0) as f64 <= at_ns {
                let m = messages[next];
                state.feed(&m.topic, &m.data, (m.log_time_ns - t0) / 1_000_000);
                next += 1;
            }
            *mode = format!(
                "replay ×{speed} {}{} ({next}/{total}; space pauses, +/- speed)",
                if paused { "paused " } else { "" },
                if next == total { "· over" } else { "" }
            );
            true
        },
        &mut state,
    )
}

#[cfg(test)]
mod tests {
    use super::state::WatchState;

    #[test]
    fn a_recorded_session_folds_into_the_view() {
        let dir = std::env::temp_dir().join(format!("watch-state-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/resonance.toml");
        let text = std::fs::read_to_string(&path).expect("scenario").replace("episodes = 300", "episodes = 3");
        let m = worlds::Manifest::parse(&text, &path).expect("manifest");
        let rec = dir.join("r.mcap");
        let cfg = local_engine::LocalConfig { manifest: m, recording: Some(rec.clone()), results_json: None };
        local_engine::run(&cfg, None, |_| {}).expect("session");
        let r = recording::reader::Recording::read(&rec).expect("recording");
        let mut s = WatchState::new(r.world());
        for (i, m) in r.messages.iter().enumerate() {
            s.feed(&m.topic, &m.data, i as u64);
        }
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(s.scenario.as_deref(), Some("resonance"));
        assert_eq!(s.slots.len(), 3);
        assert_eq!(s.slots[0].agent.as_deref(), Some("observer"));
        assert!(s.slots[0].kind.as_deref().is_some_and(|k| k.starts_with("empathic")));
        let gauges: Vec<u8> = s.picture().expect("a picture").gauges.iter().map(|g| g.0).collect();
        assert_eq!(gauges, [0, 1], "the two arms; the bender has none");
        assert!(!s.slots[0].da.is_empty() && s.slots[0].fe.is_some(), "the observer's DA and F_e");
        assert!(s.ended && s.log.iter().any(|l| l.contains("session over")), "{:?}", s.log);
        assert!(s.tick_rate().is_some());
    }
}
