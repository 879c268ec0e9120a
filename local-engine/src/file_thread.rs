//! The in-process session's recording, written on a thread of its own.
//!
//! A tick hands its batch of the engine's messages over (moved, not
//! copied) with the wall-clock time it stamped them with, and goes on; the
//! thread writes them into the [`SessionFile`] in the order they came, so
//! the file is byte for byte the one a write on the tick's own thread made.
//! Why: the MCAP writer (its zstd stream, the message index, the file's
//! writes) cost about 8 µs of a 15 µs rescue tick, twice the brains
//! (docs/benchmarks.md); on a thread of its own it runs beside the next
//! tick's brains. The channel is bounded, so a writer that falls behind
//! (a slow disk) slows the session instead of growing its memory.

use crate::error::LocalError;
use engine::Out;
use protocol::keys::Stream;
use protocol::WorldId;
use recording::session_file::SessionFile;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// Handovers the writer may fall behind by before a tick waits for it
/// [ours: with [`TICKS_PER_HANDOVER`], about 16 000 ticks, a few
/// megabytes].
pub const QUEUE_HANDOVERS: usize = 256;

/// Ticks handed over at once [ours: waking the writer costs a few
/// microseconds, as much as the tick it would take; 64 ticks make it
/// noise, and a killed session loses no more than it did before, when an
/// episode's end was the flush].
pub const TICKS_PER_HANDOVER: usize = 64;

/// One tick's messages and the time they were stamped with.
#[derive(Debug)]
struct Batch {
    outs: Vec<Out>,
    log_time_ns: u64,
}

/// A [`SessionFile`] owned by its writing thread.
#[derive(Debug)]
pub struct FileThread {
    /// Ticks not yet handed over.
    held: Vec<Batch>,
    tx: Option<SyncSender<Vec<Batch>>>,
    /// Handovers written, sent back to be freed here: freed on the writer's
    /// thread, every allocation of the tick's thread would miss its
    /// allocator's thread cache (measured: a tenth of the tick).
    written: Receiver<Vec<Batch>>,
    writer: Option<JoinHandle<Result<SessionFile, recording::error::Error>>>,
}

impl FileThread {
    /// Moves `file` onto a thread of its own; messages are filed under
    /// their keys in `world`.
    pub fn spawn(file: SessionFile, world: WorldId) -> Result<Self, LocalError> {
        let (tx, rx) = sync_channel::<Vec<Batch>>(QUEUE_HANDOVERS);
        let (back, written) = sync_channel::<Vec<Batch>>(QUEUE_HANDOVERS);
        let path = file.path().to_path_buf();
        let spawned = std::thread::Builder::new().name("recording".into()).spawn(move || {
            let mut file = file;
            let mut keys: HashMap<Stream, String> = HashMap::new();
            for handover in rx {
                for b in &handover {
                    for o in &b.outs {
                        let key = keys.entry(o.stream.clone()).or_insert_with(|| o.stream.key(&world));
                        file.write(key, Some(&o.stream), &o.bytes, b.log_time_ns)?;
                    }
                }
                // Freed by the tick's thread; if it has gone, here.
                let _ = back.try_send(handover);
            }
            Ok(file)
        });
        let writer = spawned.map_err(|source| LocalError::Write { path, source })?;
        Ok(Self { held: Vec::with_capacity(TICKS_PER_HANDOVER), tx: Some(tx), written, writer: Some(writer) })
    }

    /// Hands a tick's messages to the writer (every
    /// [`TICKS_PER_HANDOVER`] ticks). If the writer has stopped (a write
    /// failed), its error.
    pub fn send(&mut self, outs: Vec<Out>, log_time_ns: u64) -> Result<(), LocalError> {
        if !outs.is_empty() {
            self.held.push(Batch { outs, log_time_ns });
        }
        if self.held.len() < TICKS_PER_HANDOVER {
            return Ok(());
        }
        self.hand_over()
    }

    fn hand_over(&mut self) -> Result<(), LocalError> {
        if self.held.is_empty() {
            return Ok(());
        }
        let Some(tx) = &self.tx else { return Err(LocalError::WriterGone) };
        while self.written.try_recv().is_ok() {}
        let held = std::mem::replace(&mut self.held, Vec::with_capacity(TICKS_PER_HANDOVER));
        if tx.send(held).is_err() {
            // The thread returned early: only an error does that.
            self.join()?;
            return Err(LocalError::WriterGone);
        }
        Ok(())
    }

    /// Waits for every message handed over to be written and takes the
    /// file back.
    fn join(&mut self) -> Result<SessionFile, LocalError> {
        let handed = self.hand_over();
        self.tx = None;
        let Some(writer) = self.writer.take() else { return Err(LocalError::WriterGone) };
        let file = writer.join().map_err(|_| LocalError::WriterGone)??;
        handed.map(|()| file)
    }

    /// Writes what is queued, then closes the file with its `recording-end`
    /// record ([`SessionFile::finish`]).
    pub fn finish(mut self, reason: &str) -> Result<(PathBuf, u64), LocalError> {
        Ok(self.join()?.finish(reason)?)
    }
}

impl Drop for FileThread {
    /// Dropped without [`FileThread::finish`] (an error on the way): what
    /// was queued is still written and the file closed readable, without
    /// the `recording-end` record that says how the session ended.
    fn drop(&mut self) {
        let _ = self.join();
    }
}

#[cfg(test)]
mod tests {
    use crate::Stepper;
    use recording::reader::Recording;
    use worlds::Manifest;

    fn demo() -> Manifest {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let text = std::fs::read_to_string(dir.join("rescue-demo.toml")).expect("rescue-demo.toml");
        Manifest::parse(&text, &dir.join("rescue-demo.toml")).expect("the manifest")
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let n: u64 = rand::random();
        std::env::temp_dir().join(format!("empathy-file-thread-{name}-{}-{n:016x}.mcap", std::process::id()))
    }

    /// Messages per tick in the file, for the ticks played: a session
    /// finished and one dropped half-way (an error on the way) both leave
    /// every tick handed over in the file, and the same ones.
    #[test]
    fn every_tick_handed_over_is_in_the_file_finished_or_dropped() {
        let ticks = 3 * super::TICKS_PER_HANDOVER as u64 + 5;
        let mut counts = Vec::new();
        for finish in [true, false] {
            let path = scratch(if finish { "finished" } else { "dropped" });
            let mut st = Stepper::start(&demo(), &[], Some(&path)).expect("the session");
            for _ in 0..ticks {
                st.advance().expect("a tick");
            }
            if finish {
                st.finish().expect("closed");
            } else {
                drop(st);
            }
            let r = Recording::read(&path).expect("readable");
            let _ = std::fs::remove_file(&path);
            let obs = r.messages.iter().filter(|m| m.topic.contains("/obs/")).count();
            assert!(obs as u64 >= ticks, "{obs} observations for {ticks} ticks");
            let ended = r.metadata.iter().any(|(name, _)| name == "recording-end");
            assert_eq!(ended, finish, "only a finished session says how it ended");
            counts.push(obs);
        }
        assert_eq!(counts[0], counts[1], "the dropped session lost a handed-over tick");
    }
}
