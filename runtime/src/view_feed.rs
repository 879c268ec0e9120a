//! The live viewers' feed (`keys::view`): the watched streams' messages,
//! copied in publication order and sent as one [`ViewBatch`] at most every
//! [`PERIOD`], only while a viewer listens. One publication per batch
//! instead of one per message is what keeps a `recorder watch` from slowing
//! a big world down (see `protocol::messages::view`).
//!
//! [`Batcher`] is the pure part (what goes in a batch, and when one is due);
//! [`ViewFeed`] adds the publisher, with dropping congestion control: a slow
//! viewer loses batches, the world never waits for it.

use crate::error::{Error, Result};
use protocol::keys::{self, Stream};
use protocol::{encode, ViewBatch, ViewItem, WorldId};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use zenoh::qos::CongestionControl;

/// The most often a batch goes out (the view redraws ten times a second).
pub const PERIOD: Duration = Duration::from_millis(100);
/// A batch goes out early when it holds this much (a quarter of
/// `limits::MAX_MESSAGE_BYTES`, so a batch is never refused for its size).
pub const MAX_BATCH_BYTES: usize = protocol::limits::MAX_MESSAGE_BYTES / 4;

/// Messages waiting for the next batch.
#[derive(Debug)]
pub struct Batcher {
    items: Vec<(String, Instant, Vec<u8>)>,
    bytes: usize,
    /// A session or roster event waits: send it now, not at the period.
    urgent: bool,
    last_sent: Instant,
}

impl Batcher {
    pub fn new(now: Instant) -> Self {
        Self { items: Vec::new(), bytes: 0, urgent: false, last_sent: now }
    }

    /// Keeps a copy of one publication if its stream is one a view shows.
    pub fn push(&mut self, stream: &Stream, key: &str, data: &[u8], now: Instant) {
        if !keys::watched(stream) {
            return;
        }
        self.urgent |= matches!(stream, Stream::Session | Stream::Roster);
        self.bytes += key.len() + data.len();
        self.items.push((key.to_string(), now, data.to_vec()));
    }

    /// A batch is due: something waits, and the period has passed, or it is
    /// big, or it holds a session or roster event.
    pub fn due(&self, now: Instant) -> bool {
        !self.items.is_empty()
            && (self.urgent || self.bytes >= MAX_BATCH_BYTES || now.duration_since(self.last_sent) >= PERIOD)
    }

    /// The waiting messages as a batch, sent at `now`.
    pub fn take(&mut self, now: Instant) -> ViewBatch {
        self.bytes = 0;
        self.urgent = false;
        self.last_sent = now;
        let items = std::mem::take(&mut self.items)
            .into_iter()
            .map(|(key, at, data)| {
                let ago_ms = u32::try_from(now.duration_since(at).as_millis()).unwrap_or(u32::MAX);
                ViewItem { key, ago_ms, data }
            })
            .collect();
        ViewBatch { items }
    }

    /// Forgets what waits (nobody is listening any more).
    pub fn clear(&mut self) {
        self.items.clear();
        self.bytes = 0;
        self.urgent = false;
    }
}

/// The feed's publisher, whether a viewer listens, and its batcher.
#[derive(Debug)]
pub struct ViewFeed {
    key: String,
    publisher: zenoh::pubsub::Publisher<'static>,
    listening: Arc<AtomicBool>,
    batcher: Batcher,
}

impl ViewFeed {
    pub async fn declare(session: &zenoh::Session, world: &WorldId) -> Result<Self> {
        let key = keys::view(world);
        let publisher = session
            .declare_publisher(key.clone())
            .congestion_control(CongestionControl::Drop)
            .await
            .map_err(Error::zenoh(format!("declare the publisher {key}")))?;
        let listening = Arc::new(AtomicBool::new(false));
        let l = listening.clone();
        publisher
            .matching_listener()
            .callback(move |s| l.store(s.matching(), Ordering::Relaxed))
            .background()
            .await
            .map_err(Error::zenoh(format!("watch for viewers of {key}")))?;
        Ok(Self { key, publisher, listening, batcher: Batcher::new(Instant::now()) })
    }

    /// Whether a viewer listens (nothing is copied otherwise).
    pub fn listening(&self) -> bool {
        self.listening.load(Ordering::Relaxed)
    }

    pub fn push(&mut self, stream: &Stream, key: &str, data: &[u8], now: Instant) {
        self.batcher.push(stream, key, data, now);
    }

    /// Sends a batch if one is due, tagged with the world key under the
    /// next of the env-server's sequence numbers (`seq`), like every
    /// publication of it.
    pub async fn flush(&mut self, now: Instant, world_key: &[u8; 32], seq: &mut u64) -> Result<()> {
        if !self.listening() {
            self.batcher.clear();
            return Ok(());
        }
        if !self.batcher.due(now) {
            return Ok(());
        }
        let bytes = encode(&self.batcher.take(now));
        *seq += 1;
        let tag = protocol::auth::attachment(world_key, None, &self.key, *seq, &bytes);
        self.publisher.put(bytes).attachment(tag).await.map_err(Error::zenoh(format!("publish on {}", self.key)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::{AgentId, SlotName};

    #[test]
    fn only_watched_streams_are_batched_in_order_with_their_age() {
        let t0 = Instant::now();
        let mut b = Batcher::new(t0);
        let a = AgentId::new("a").expect("id");
        b.push(&Stream::Obs(a.clone()), "obs", &[1], t0);
        b.push(&Stream::Truth, "truth", &[2], t0);
        b.push(&Stream::Shown(SlotName::new("s").expect("id")), "shown", &[3], t0 + Duration::from_millis(30));
        b.push(&Stream::Act(a), "act", &[4], t0);
        assert!(!b.due(t0 + Duration::from_millis(50)), "before the period, nothing urgent");
        let now = t0 + PERIOD;
        assert!(b.due(now));
        let batch = b.take(now);
        let got: Vec<(&str, u32, &[u8])> =
            batch.items.iter().map(|i| (i.key.as_str(), i.ago_ms, &i.data[..])).collect();
        assert_eq!(got, vec![("truth", 100, &[2u8][..]), ("shown", 70, &[3u8][..])]);
        assert!(!b.due(now + PERIOD), "empty after a batch");
    }

    #[test]
    fn roster_events_and_big_batches_go_out_at_once() {
        let t0 = Instant::now();
        let mut b = Batcher::new(t0);
        b.push(&Stream::Roster, "roster", &[1], t0);
        assert!(b.due(t0));
        b.take(t0);
        b.push(&Stream::Truth, "truth", &vec![0; MAX_BATCH_BYTES], t0);
        assert!(b.due(t0));
        b.take(t0);
        b.push(&Stream::Truth, "truth", &[0], t0);
        b.clear();
        assert!(!b.due(t0 + PERIOD));
    }
}
