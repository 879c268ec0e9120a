//! Reads a recording back: every message in file order and the metadata
//! records. A file cut short (a recorder killed mid-write) reads up to its
//! last complete chunk, and says so.

use crate::error::{Error, Result};
use bytes::Bytes;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use std::sync::Arc;

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedMessage {
    /// Shared by every message of its channel (a recording holds millions).
    pub topic: Arc<str>,
    pub log_time_ns: u64,
    /// The payload: a slice of one buffer holding every payload of the
    /// file (one allocation per recording, not per message).
    pub data: Bytes,
}

#[derive(Debug, Clone, Default)]
pub struct Recording {
    pub messages: Vec<RecordedMessage>,
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// `Some(reason)` when the file ends before its footer.
    pub truncated: Option<String>,
}

/// Bytes that are not a recording.
#[derive(Debug, thiserror::Error)]
pub enum ParseError {
    #[error("not an MCAP recording: {0}")]
    Mcap(mcap::McapError),
    #[error("a message on channel {0}, which was never declared")]
    UnknownChannel(u16),
}

impl Recording {
    pub fn read(path: &Path) -> Result<Recording> {
        let bytes =
            std::fs::read(path).map_err(|source| Error::Io { what: "read", path: path.to_path_buf(), source })?;
        Self::parse(&bytes)
            .map_err(|reason| Error::NotARecording { path: path.to_path_buf(), reason: reason.to_string() })
    }

    /// Parses a recording from its bytes; `Err` says why they are none.
    pub fn parse(bytes: &[u8]) -> std::result::Result<Recording, ParseError> {
        let mut rec = Recording::default();
        let mut topics: HashMap<u16, Arc<str>> = HashMap::new();
        let records = mcap::read::ChunkFlattener::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())
            .map_err(ParseError::Mcap)?;
        let mut saw_end = false;
        let mut read_any = false;
        // Payloads go back to back into one buffer; messages get their
        // slices of it once it is complete.
        let mut arena: Vec<u8> = Vec::with_capacity(bytes.len().saturating_mul(4));
        let mut spans: Vec<(Arc<str>, u64, usize, usize)> = Vec::new();
        for r in records {
            let r = match r {
                Ok(r) => r,
                // Nothing readable at all is not a cut recording but no
                // recording (wrong magic, another format, an empty file).
                Err(e) if !read_any => return Err(ParseError::Mcap(e)),
                Err(e) => {
                    rec.truncated = Some(e.to_string());
                    break;
                }
            };
            read_any = true;
            match r {
                mcap::records::Record::Channel(c) => {
                    topics.insert(c.id, Arc::from(c.topic.as_str()));
                }
                mcap::records::Record::Message { header, data } => {
                    let topic =
                        topics.get(&header.channel_id).cloned().ok_or(ParseError::UnknownChannel(header.channel_id))?;
                    spans.push((topic, header.log_time, arena.len(), data.len()));
                    arena.extend_from_slice(&data);
                }
                mcap::records::Record::Metadata(m) => rec.metadata.push((m.name, m.metadata)),
                mcap::records::Record::DataEnd(_) => {
                    saw_end = true;
                    break;
                }
                _ => {}
            }
        }
        let arena = Bytes::from(arena);
        rec.messages = spans
            .into_iter()
            .map(|(topic, log_time_ns, at, len)| RecordedMessage {
                topic,
                log_time_ns,
                data: arena.slice(at..at + len),
            })
            .collect();
        if !saw_end && rec.truncated.is_none() {
            rec.truncated = Some("the file ends before its data-end record".to_string());
        }
        Ok(rec)
    }

    /// The messages of one topic, in order.
    pub fn topic<'a>(&'a self, topic: &'a str) -> impl Iterator<Item = &'a RecordedMessage> + 'a {
        self.messages.iter().filter(move |m| &*m.topic == topic)
    }

    /// The world the recording's `session` metadata names.
    pub fn world(&self) -> Option<protocol::WorldId> {
        self.meta("session").and_then(|m| m.get("world")).and_then(|w| protocol::WorldId::new(w.clone()).ok())
    }

    /// The first metadata record called `name`.
    pub fn meta(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata.iter().find(|(n, _)| n == name).map(|(_, m)| m)
    }
}
