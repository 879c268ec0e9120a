//! A recording as read: every message in file order, the metadata
//! records, and where the file was cut or which protocol it was upgraded
//! from ([`crate::reader`] parses a file into it; [`crate::upgrade`] brings
//! an older one up to date).

use bytes::Bytes;
use std::collections::BTreeMap;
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
    /// The protocol version the file was written in, when it was older
    /// than this build's and its messages were upgraded as they were read
    /// ([`crate::upgrade`]; the file itself is never rewritten).
    pub upgraded_from: Option<u8>,
}

impl Recording {
    /// The messages of one topic, in order.
    pub fn topic<'a>(&'a self, topic: &'a str) -> impl Iterator<Item = &'a RecordedMessage> + 'a {
        self.messages.iter().filter(move |m| &*m.topic == topic)
    }

    /// Which world the session ran, as its `session` metadata names it.
    pub fn scenario(&self) -> Option<&str> {
        self.meta("session").and_then(|m| m.get("scenario")).map(String::as_str)
    }

    /// The module of the world the session ran (`None`: not named, or no
    /// world of this build), which reads the world's own parts.
    pub fn def(&self) -> Option<&'static dyn worlds::WorldDef> {
        self.scenario().and_then(worlds::find)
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
