//! The zenoh shell of `recorder record`: subscribe to a world's whole key
//! space, declare presence, and hand every sample to one writer thread.
//!
//! Samples go through a bounded channel whose send blocks: a slow disk
//! pushes back through zenoh onto the env-server (which publishes with
//! blocking congestion control) instead of dropping data.
//!
//! Policy: one session per run, or with `follow` every session of the
//! world, each in its own file. A file opens at its session's start and
//! closes at its end, when the env-server vanishes (marked `server-lost`,
//! exit 3) or on Ctrl-C (marked `interrupted`). Following, the recorder
//! then waits for the world's next session (a restarted env-server's). What was published before
//! the start (joins while the world waited) is not recorded: the session
//! start lists who holds each slot, and the env-server counts messages from
//! the start on, which is what proves a file complete.

use crate::error::{Error, Result};
use protocol::keys::{self, Stream};
use protocol::net::NetConfig;
use protocol::{decode, SessionEvent, SessionStart, WorldId};
use recording::session_file::{self, EngineKind, SessionFile};
use std::collections::HashMap;
use std::future::Future;
use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use zenoh::sample::SampleKind;

#[derive(Debug, Clone)]
pub struct RecordConfig {
    pub world: WorldId,
    pub net: NetConfig,
    /// The file to write; `None`: `<dir>/<world>-<UTC time>.mcap`.
    pub file: Option<PathBuf>,
    pub dir: PathBuf,
    /// This recorder's id in its liveliness token.
    pub id: String,
    /// Longest time between flushes to disk.
    pub flush_every: Duration,
    /// Give up when no session starts within this time (`None`: wait).
    pub wait: Option<Duration>,
    /// The world key, to tell the env-server's messages from forgeries
    /// (`None`: the default path, `protocol::world_key`).
    pub world_key: Option<PathBuf>,
    /// After a session ends or its env-server is lost, record the world's
    /// next session too, into a new file; `wait` then bounds each gap.
    pub follow: bool,
}

/// How recording ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordEnd {
    SessionEnded,
    ServerLost,
    Interrupted,
    NoSession,
}

/// How a run ended, and its last file (following: the last session's;
/// `sessions` counts the files written).
#[derive(Debug)]
pub struct RecordReport {
    pub end: RecordEnd,
    pub path: Option<PathBuf>,
    pub messages: u64,
    pub sessions: u32,
}

enum Event {
    /// Key, payload, receive time, zenoh attachment (the server's tag).
    Sample(String, Vec<u8>, u64, Option<Vec<u8>>),
    /// The reply to our session query: we joined an ongoing session.
    Ongoing(SessionStart),
    ServerAlive(bool),
    Shutdown,
}

fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// Records one session of `cfg.world`.
pub async fn run(cfg: RecordConfig, shutdown: impl Future<Output = ()>) -> Result<RecordReport> {
    // Before anything declares this recorder present: a world that waits
    // for a recorder must not start on one that cannot write.
    let dir = match &cfg.file {
        Some(f) => f.parent().filter(|p| !p.as_os_str().is_empty()).map_or_else(|| PathBuf::from("."), PathBuf::from),
        None => cfg.dir.clone(),
    };
    protocol::durable::check_writable(&dir).map_err(Error::io("write recordings in", &dir))?;
    let session = cfg.net.open().await?;
    let (tx, rx) = sync_channel::<Event>(1 << 16);
    let zerr = |what: &'static str| move |source: zenoh::Error| Error::Zenoh { what, source };

    let t = tx.clone();
    let _data = session
        .declare_subscriber(keys::world_space(&cfg.world))
        .callback(move |s| {
            // Blocks when the writer is behind: back-pressure, not loss.
            let _ = t.send(Event::Sample(
                s.key_expr().as_str().to_string(),
                s.payload().to_bytes().into_owned(),
                now_ns(),
                s.attachment().map(|a| a.to_bytes().into_owned()),
            ));
        })
        .await
        .map_err(zerr("subscribe to the world"))?;
    // One watch of the env-server's token for the writer and both tasks
    // below (the tasks see only its latest state, so a flapping token,
    // which anyone may declare, queues nothing).
    let t = tx.clone();
    let (seen_tx, seen) = tokio::sync::watch::channel(false);
    let _server = session
        .liveliness()
        .declare_subscriber(keys::alive_server(&cfg.world))
        .history(true)
        .callback(move |s| {
            let up = s.kind() == SampleKind::Put;
            // Every appearance is news, a second one (a new server) too:
            // `send_replace` wakes the receivers even when `up` is the same.
            seen_tx.send_replace(up);
            let _ = t.send(Event::ServerAlive(up));
        })
        .await
        .map_err(zerr("watch the env-server"))?;
    // After the subscription, on the same link: when the server sees this
    // token, our subscription is already in place.
    let _token = session
        .liveliness()
        .declare_token(keys::alive_recorder(&cfg.world, &cfg.id))
        .await
        .map_err(zerr("declare the recorder's liveliness token"))?;
    let key_path = cfg.world_key.clone().unwrap_or_else(|| protocol::world_key::default_path(&cfg.world));
    // A token anyone can declare; the world counts this recorder once it
    // proves, with the world key, that it is the operator's.
    let hello = tokio::spawn(prove_presence(
        session.clone(),
        cfg.world.clone(),
        cfg.id.clone(),
        key_path.clone(),
        seen.clone(),
    ));
    // A session may be running already (we were restarted, or our link
    // came up after it started): ask at every appearance of a server.
    let ongoing = tokio::spawn(ask_for_ongoing(session.clone(), cfg.world.clone(), key_path, tx.clone(), seen));

    let writer_cfg = cfg.clone();
    let writer = std::thread::Builder::new()
        .name("recorder-writer".into())
        .spawn(move || write_loop(writer_cfg, rx))
        .map_err(|e| Error::Writer(format!("cannot start: {e}")))?;
    let done = tokio::task::spawn_blocking(move || writer.join());
    tokio::pin!(done);
    tokio::pin!(shutdown);
    let joined = tokio::select! {
        j = &mut done => j,
        _ = &mut shutdown => {
            let _ = tx.send(Event::Shutdown);
            done.await
        }
    };
    drop(tx);
    let report = joined
        .map_err(|e| Error::Writer(format!("its task failed: {e}")))?
        .map_err(|_| Error::Writer("it panicked".to_string()))??;
    hello.abort();
    ongoing.abort();
    // The file is finished and its end decided: a close that cannot flush
    // (a link gone dead, zenoh times the close out) changes neither.
    if let Err(e) = session.close().await {
        tracing::warn!(event = "close_failed", "the zenoh session did not close cleanly: {e}");
    }
    Ok(report)
}

struct Open {
    file: SessionFile,
    last_flush: Instant,
}

fn write_loop(cfg: RecordConfig, rx: Receiver<Event>) -> Result<RecordReport> {
    let mut give_up = cfg.wait.map(|w| Instant::now() + w);
    let mut w = Writer {
        verifier: Verifier::new(cfg.world_key.clone().unwrap_or_else(|| protocol::world_key::default_path(&cfg.world))),
        cfg,
        open: None,
        forged: 0,
        replayed: 0,
        unverified: 0,
        sessions: 0,
        last: None,
        ended: None,
    };
    loop {
        let ev = match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(ev) => ev,
            Err(RecvTimeoutError::Timeout) => {
                if let Some(o) = w.open.as_mut() {
                    o.flush_if_due(w.cfg.flush_every)?;
                } else if give_up.is_some_and(|t| Instant::now() >= t) {
                    let world = &w.cfg.world;
                    // Following, the run's end is its last session's.
                    if let Some(last) = w.last.take() {
                        tracing::info!(event = "no_next_session", world = %world, sessions = w.sessions, "no next session of world {world} within the wait; stopping");
                        return Ok(last);
                    }
                    tracing::error!(event = "no_session", world = %world, "no session of world {world} started in time");
                    return Ok(RecordReport { end: RecordEnd::NoSession, path: None, messages: 0, sessions: 0 });
                }
                continue;
            }
            Err(RecvTimeoutError::Disconnected) => return w.close("interrupted", RecordEnd::Interrupted),
        };
        let ended = match ev {
            Event::Shutdown => {
                tracing::warn!(event = "interrupted", "interrupted; closing the recording");
                Some(w.close("interrupted", RecordEnd::Interrupted)?)
            }
            Event::ServerAlive(true) => None,
            Event::ServerAlive(false) if w.open.is_some() => {
                let world = &w.cfg.world;
                tracing::warn!(
                    event = "server_gone",
                    world = %world,
                    "the env-server of world {world} is gone; closing the recording (marked server-lost)"
                );
                Some(w.close("server-lost", RecordEnd::ServerLost)?)
            }
            Event::ServerAlive(false) => None,
            Event::Ongoing(start) => {
                // An answer that crossed its session's end must not open
                // a file for a session already over.
                if w.open.is_none() && w.ended != Some(start.session) {
                    let world = &w.cfg.world;
                    tracing::warn!(
                        event = "joined_late",
                        world = %world,
                        "joined world {world}'s session late; the file will be marked incomplete"
                    );
                    w.open = Some(w.start_file(&start, true)?);
                }
                None
            }
            Event::Sample(key, data, t, tag) => w.on_sample(key, data, t, tag)?,
        };
        if let Some(report) = ended {
            if !w.cfg.follow || report.end == RecordEnd::Interrupted {
                return Ok(report);
            }
            let world = &w.cfg.world;
            tracing::info!(event = "following", world = %world, sessions = w.sessions, "waiting for world {world}'s next session");
            w.last = Some(report);
            give_up = w.cfg.wait.map(|t| Instant::now() + t);
        }
    }
}

impl Open {
    /// The file flushes itself at every episode end; the clock bounds the
    /// time between flushes in the middle of one.
    fn flush_if_due(&mut self, every: Duration) -> Result<()> {
        if self.last_flush.elapsed() >= every {
            self.file.flush()?;
            self.last_flush = Instant::now();
        }
        Ok(())
    }
}

/// The writer thread's state: the open file (if a session is being
/// recorded), the check of who sent what, and what it refused or could
/// not verify (noted in the file's end record).
struct Writer {
    cfg: RecordConfig,
    open: Option<Open>,
    verifier: Verifier,
    forged: u64,
    replayed: u64,
    unverified: u64,
    /// Files opened so far (the next one's number, following).
    sessions: u32,
    /// Following: how the last session ended, while waiting for the next.
    last: Option<RecordReport>,
    /// The last session whose end was recorded.
    ended: Option<u64>,
}

impl Writer {
    /// Closes the open file noting `reason` (if one is open), as a run that
    /// ended with `end`.
    fn close(&mut self, reason: &str, end: RecordEnd) -> Result<RecordReport> {
        match self.open.take() {
            Some(o) => {
                let (path, messages) = self.finish(o, reason)?;
                Ok(RecordReport { end, path: Some(path), messages, sessions: self.sessions })
            }
            None => match self.last.take() {
                // Interrupted between two sessions: the last one's file.
                Some(last) => Ok(RecordReport { end, ..last }),
                None => Ok(RecordReport { end, path: None, messages: 0, sessions: self.sessions }),
            },
        }
    }

    fn finish(&self, o: Open, reason: &str) -> Result<(PathBuf, u64)> {
        let counts = [("forged", self.forged), ("replayed", self.replayed), ("unverified", self.unverified)];
        Ok(o.file.finish_noting(reason, &counts)?)
    }

    /// One message of the world's key space: verified, written to the open
    /// file (a session start opens one; another session's start closes
    /// the old one), and the run's end when it is this session's end.
    fn on_sample(&mut self, key: String, data: Vec<u8>, t: u64, tag: Option<Vec<u8>>) -> Result<Option<RecordReport>> {
        let stream = keys::parse(&self.cfg.world, &key);
        match self.verifier.check(&key, stream.as_ref(), &data, tag.as_deref()) {
            Verdict::Genuine => {}
            Verdict::Unverified => self.unverified += 1,
            Verdict::Agents => return Ok(None),
            Verdict::Replayed => {
                // The env-server's, but said before: never written twice.
                self.replayed += 1;
                let total = self.replayed;
                if total <= 5 || total.is_multiple_of(100) {
                    tracing::warn!(event = "replayed", key = %key, total, "refused a replay of an env-server message");
                }
                return Ok(None);
            }
            Verdict::Forged => {
                // Not the env-server's: never in the file, never acted on
                // (a forged session end must not close it).
                self.forged += 1;
                let total = self.forged;
                if total <= 5 || total.is_multiple_of(100) {
                    tracing::warn!(event = "forged", key = %key, total, "refused a message not from the env-server");
                }
                return Ok(None);
            }
        }
        let session_event = match stream {
            Some(Stream::Session) => decode::<SessionEvent>(&data).ok(),
            _ => None,
        };
        if let Some(SessionEvent::Start(start)) = &session_event {
            if self.open.as_ref().is_some_and(|o| o.file.session() != start.session) {
                // The server restarted under us: that is another session.
                if let Some(o) = self.open.take() {
                    let _ = self.finish(o, "server-restarted");
                }
            }
            if self.open.is_none() {
                self.open = Some(self.start_file(start, false)?);
            }
        }
        let Some(o) = self.open.as_mut() else { return Ok(None) };
        o.file.write(&key, stream.as_ref(), &data, t)?;
        o.flush_if_due(self.cfg.flush_every)?;
        let Some(SessionEvent::End(end)) = session_event else { return Ok(None) };
        if end.session != o.file.session() {
            return Ok(None);
        }
        self.ended = Some(end.session);
        let report = self.close("session-ended", RecordEnd::SessionEnded)?;
        let (messages, path) = (report.messages, report.path.clone().unwrap_or_default());
        tracing::info!(
            event = "session_over",
            messages,
            path = %path.display(),
            "session over; wrote {messages} messages to {}",
            path.display()
        );
        Ok(Some(report))
    }
}

/// Asks the world's env-server for its running session each time one
/// appears (its liveliness token, with history: one already up counts), and
/// hands a genuine answer to the writer. A link that comes up after the
/// session started brings the token, and with it this question. Zenoh may
/// deliver the token before the server's queryable, so a silent answer is
/// asked again a few times; a server between sessions answers nothing.
async fn ask_for_ongoing(
    session: zenoh::Session,
    world: WorldId,
    key_path: PathBuf,
    tx: std::sync::mpsc::SyncSender<Event>,
    mut seen: tokio::sync::watch::Receiver<bool>,
) {
    while seen.changed().await.is_ok() {
        if !*seen.borrow_and_update() {
            continue;
        }
        for pause_ms in ONGOING_RETRIES_MS {
            tokio::time::sleep(Duration::from_millis(pause_ms)).await;
            if let Some(start) = ask_once(&session, &world, &key_path).await {
                if tx.send(Event::Ongoing(start)).is_err() {
                    return;
                }
                break;
            }
        }
    }
}

/// Pauses before each question to a server that just appeared.
const ONGOING_RETRIES_MS: [u64; 3] = [0, 300, 1000];

/// One question for the running session. With the world key only the
/// env-server's answer (its tag) is taken; the key is read afresh (a
/// restarted env-server has a new one).
async fn ask_once(session: &zenoh::Session, world: &WorldId, key_path: &std::path::Path) -> Option<SessionStart> {
    let key = protocol::world_key::read(key_path).ok();
    let replies =
        protocol::net::ask_all(session, keys::session(world)).timeout(Duration::from_millis(500)).await.ok()?;
    while let Ok(r) = replies.recv_async().await {
        let Ok(s) = r.result() else { continue };
        let payload = s.payload().to_bytes();
        let att = s.attachment().map(|a| a.to_bytes().into_owned()).unwrap_or_default();
        let genuine = key.as_ref().is_none_or(|k| {
            protocol::auth::read_attachment(&att).is_some_and(|t| {
                protocol::auth::verify_publication(&k.0, s.key_expr().as_str(), t.seq, &payload, t.world)
            })
        });
        if !genuine {
            tracing::warn!(event = "forged", key = %s.key_expr(), "refused an answer to the session query not from the env-server");
            continue;
        }
        if let Ok(SessionEvent::Start(start)) = decode::<SessionEvent>(&payload) {
            return Some(start);
        }
    }
    None
}

/// Proves this recorder to the world's env-server with the world key
/// (which that server wrote before it declared itself), as soon as one is
/// up and then every `RECORDER_PROOF_EVERY_MS` while it is: the server
/// counts a recorder only while its proofs keep coming. Says so when it
/// cannot prove itself for a few seconds.
async fn prove_presence(
    session: zenoh::Session,
    world: WorldId,
    id: String,
    key_path: PathBuf,
    mut seen: tokio::sync::watch::Receiver<bool>,
) {
    let Ok(id) = protocol::AgentId::new(id) else { return };
    let every = Duration::from_millis(protocol::limits::RECORDER_PROOF_EVERY_MS);
    let retry = Duration::from_millis(250);
    // Per appearance of a server: whether it was told it counts us yet,
    // and since when the proofs fail.
    let mut up = false;
    let mut counted = false;
    let mut failing_since: Option<Instant> = None;
    let mut warned = false;
    loop {
        let pause = if failing_since.is_some() { retry } else { every };
        let changed = if up {
            tokio::select! {
                c = seen.changed() => Some(c),
                _ = tokio::time::sleep(pause) => None,
            }
        } else {
            Some(seen.changed().await)
        };
        match changed {
            Some(Err(_)) => return,
            Some(Ok(())) => {
                up = *seen.borrow_and_update();
                (counted, failing_since, warned) = (false, None, false);
                if !up {
                    continue;
                }
            }
            None => {}
        }
        match prove_once(&session, &world, &id, &key_path).await {
            Ok(()) => {
                if !counted {
                    tracing::info!(event = "counted", "the env-server counts this recorder");
                }
                (counted, failing_since) = (true, None);
            }
            Err(why) => {
                let since = *failing_since.get_or_insert_with(Instant::now);
                if !warned && since.elapsed() >= Duration::from_secs(5) {
                    warned = true;
                    tracing::warn!(
                        event = "not_counted",
                        "the env-server does not count this recorder ({why}); a world that requires a recorder will not start on it (give --world-key)"
                    );
                }
            }
        }
    }
}

/// One proof: a hello with a fresh authority made with the world key as
/// its file holds it now (a restarted env-server has a new one).
async fn prove_once(
    session: &zenoh::Session,
    world: &WorldId,
    id: &protocol::AgentId,
    key_path: &std::path::Path,
) -> std::result::Result<(), String> {
    let key = protocol::world_key::read(key_path).map_err(|e| e.to_string())?;
    let now = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64);
    let hello = protocol::RecorderHello {
        id: id.clone(),
        authority: protocol::auth::authorize(&key, world, id, "recorder", now),
    };
    let replies = protocol::net::ask_all(session, keys::recorder_hello(world))
        .payload(protocol::encode(&hello))
        .timeout(Duration::from_secs(2))
        .await
        .map_err(|e| e.to_string())?;
    let mut why = "the env-server did not answer".to_string();
    while let Ok(r) = replies.recv_async().await {
        match r.result().map(|s| decode::<protocol::RecorderWelcome>(&s.payload().to_bytes())) {
            Ok(Ok(protocol::RecorderWelcome::Counted)) => return Ok(()),
            Ok(Ok(protocol::RecorderWelcome::Refused(r))) => why = r,
            _ => {}
        }
    }
    Err(why)
}

/// What a message on the world's keys is.
enum Verdict {
    /// Tagged by the env-server with the world key.
    Genuine,
    /// Not the env-server's (no tag, a wrong one, an unknown key).
    Forged,
    /// The env-server's, with a sequence number not above the last one on
    /// its key: a replay.
    Replayed,
    /// Kept without a check: the world key could not be read.
    Unverified,
    /// An agent's own `act` message: not the world's, and not recorded.
    /// What the world made of it is on `shown/` and `brain/`; leaving it
    /// out makes a recording the same whether the network carries agents'
    /// messages to the recorder (through a router it does, in the peer
    /// star it does not).
    Agents,
}

/// Checks messages with the world key, read when first needed (the
/// env-server writes it when it starts, which may be after the recorder)
/// and again while it cannot be read, or when a message fails (a restarted
/// env-server has a new key).
struct Verifier {
    path: PathBuf,
    key: Option<[u8; 32]>,
    last_try: Option<Instant>,
    /// The key file's modification time when it was last read.
    key_mtime: Option<SystemTime>,
    /// The last sequence number seen per key, under the current key (one
    /// entry per key the env-server publishes on: only a genuine message
    /// adds one).
    last_seq: HashMap<String, u64>,
}

impl Verifier {
    fn new(path: PathBuf) -> Self {
        Self { path, key: None, last_try: None, key_mtime: None, last_seq: HashMap::new() }
    }

    fn check(&mut self, key: &str, stream: Option<&Stream>, data: &[u8], tag: Option<&[u8]>) -> Verdict {
        if matches!(stream, Some(Stream::Act(_))) {
            return Verdict::Agents;
        }
        if stream.is_none() || matches!(stream, Some(Stream::Join)) {
            return Verdict::Forged;
        }
        // While the key is missing, look for it before every message (a
        // failed open is cheap, and there are few messages before an
        // env-server runs): it writes the key before it declares anything,
        // so from its first message on everything is checked.
        if self.key.is_none() {
            self.last_try = Some(Instant::now());
            self.key_mtime = std::fs::metadata(&self.path).and_then(|m| m.modified()).ok();
            self.key = protocol::world_key::read(&self.path).ok().map(|k| k.0);
        }
        let tags = tag.and_then(protocol::auth::read_attachment);
        let genuine = |k: &[u8; 32]| {
            tags.filter(|t| protocol::auth::verify_publication(k, key, t.seq, data, t.world)).map(|t| t.seq)
        };
        let Some(k) = self.key else { return Verdict::Unverified };
        let mut seq = genuine(&k);
        // A restarted env-server has a new key: read it again before
        // calling a message forged, whenever the file changed since it was
        // last read (a stat; a flood of forgeries costs no more), and once
        // a second besides. A throttle alone could refuse a short new
        // session's every message, its start included, as forged.
        let mtime = if seq.is_none() { std::fs::metadata(&self.path).and_then(|m| m.modified()).ok() } else { None };
        let changed = mtime != self.key_mtime;
        if seq.is_none() && (changed || self.last_try.is_none_or(|t| t.elapsed() >= Duration::from_secs(1))) {
            self.last_try = Some(Instant::now());
            self.key_mtime = mtime;
            if let Ok(fresh) = protocol::world_key::read(&self.path) {
                if fresh.0 != k {
                    // Another env-server: its numbers start again.
                    self.key = Some(fresh.0);
                    self.last_seq.clear();
                    seq = genuine(&fresh.0);
                }
            }
        }
        let Some(seq) = seq else { return Verdict::Forged };
        match self.last_seq.get_mut(key) {
            Some(last) if seq <= *last => Verdict::Replayed,
            Some(last) => {
                *last = seq;
                Verdict::Genuine
            }
            None => {
                self.last_seq.insert(key.to_string(), seq);
                Verdict::Genuine
            }
        }
    }
}

impl Writer {
    /// Opens the file of the next session: `--file`'s path, else the
    /// default name (the session's start time and id); if that is taken
    /// (an earlier session's file when following, or this session's from
    /// before a restart of this recorder), the same with `-2`, `-3`, ...
    /// before its extension.
    fn start_file(&mut self, start: &SessionStart, late: bool) -> Result<Open> {
        self.sessions += 1;
        self.last = None;
        let wanted = match &self.cfg.file {
            Some(f) => f.clone(),
            None => session_file::default_path(&self.cfg.dir, start),
        };
        open_file(&self.cfg, &free_path(&wanted), start, late)
    }
}

/// `path` if nothing is there, else `<stem>-<n>.<ext>` for the first free
/// n from 2: a file is never overwritten.
fn free_path(path: &std::path::Path) -> PathBuf {
    if !path.exists() {
        return path.to_path_buf();
    }
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    (2u32..)
        .map(|k| path.with_file_name(format!("{stem}-{k}{ext}")))
        .find(|p| !p.exists())
        .unwrap_or_else(|| path.to_path_buf())
}

fn open_file(cfg: &RecordConfig, path: &std::path::Path, start: &SessionStart, late: bool) -> Result<Open> {
    let path = path.to_path_buf();
    let file = SessionFile::open(&path, start, late, EngineKind::Zenoh)?;
    tracing::info!(
        event = "recording",
        world = %cfg.world,
        path = %path.display(),
        "recording world {} to {}",
        cfg.world,
        path.display()
    );
    Ok(Open { file, last_flush: Instant::now() })
}
