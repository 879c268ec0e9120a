//! Reads a recording back: every message in file order and the metadata
//! records. A file cut short (a recorder killed mid-write) reads up to its
//! last complete chunk, and says so.

use anyhow::{Context, Result};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// One recorded message.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedMessage {
    pub topic: String,
    pub log_time_ns: u64,
    pub data: Vec<u8>,
}

#[derive(Debug, Clone, Default)]
pub struct Recording {
    pub messages: Vec<RecordedMessage>,
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// `Some(reason)` when the file ends before its footer.
    pub truncated: Option<String>,
}

impl Recording {
    pub fn read(path: &Path) -> Result<Recording> {
        let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        Self::parse(&bytes).with_context(|| format!("{} is not a readable MCAP file", path.display()))
    }

    pub fn parse(bytes: &[u8]) -> Result<Recording> {
        let mut rec = Recording::default();
        let mut topics: HashMap<u16, String> = HashMap::new();
        let records = mcap::read::ChunkFlattener::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())?;
        let mut saw_end = false;
        let mut read_any = false;
        for r in records {
            let r = match r {
                Ok(r) => r,
                // Nothing readable at all is not a cut recording but no
                // recording (wrong magic, another format, an empty file).
                Err(e) if !read_any => anyhow::bail!("not an MCAP recording: {e}"),
                Err(e) => {
                    rec.truncated = Some(e.to_string());
                    break;
                }
            };
            read_any = true;
            match r {
                mcap::records::Record::Channel(c) => {
                    topics.insert(c.id, c.topic);
                }
                mcap::records::Record::Message { header, data } => {
                    let topic = topics
                        .get(&header.channel_id)
                        .cloned()
                        .with_context(|| format!("message on unknown channel {}", header.channel_id))?;
                    rec.messages.push(RecordedMessage { topic, log_time_ns: header.log_time, data: data.into_owned() });
                }
                mcap::records::Record::Metadata(m) => rec.metadata.push((m.name, m.metadata)),
                mcap::records::Record::DataEnd(_) => {
                    saw_end = true;
                    break;
                }
                _ => {}
            }
        }
        if !saw_end && rec.truncated.is_none() {
            rec.truncated = Some("the file ends before its data-end record".to_string());
        }
        Ok(rec)
    }

    /// The messages of one topic, in order.
    pub fn topic<'a>(&'a self, topic: &'a str) -> impl Iterator<Item = &'a RecordedMessage> + 'a {
        self.messages.iter().filter(move |m| m.topic == topic)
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
