//! One session's MCAP file: a channel per key expression (topic = key),
//! postcard payloads exactly as they crossed the wire, the session's
//! manifest, seeds and versions as metadata, zstd chunks flushed at every
//! episode end and at least once a second — so a recording cut short by
//! `kill -9` is readable up to its last flush.

use crate::error::{Error, Result};
use protocol::keys::Stream;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Schema names are `empathy.<Type>`; the schema data says where the type
/// is defined, since postcard is not self-describing.
pub const SCHEMA_ENCODING: &str = "postcard";
/// The channel message encoding.
pub const MESSAGE_ENCODING: &str = "postcard";

pub struct RecordingWriter {
    path: PathBuf,
    w: mcap::Writer<BufWriter<File>>,
    /// Per key: its channel, the last sequence number, the messages written.
    channels: HashMap<String, Channel>,
    unflushed: bool,
    /// The same file, to sync what was written to disk.
    sync: File,
}

#[derive(Debug, Clone, Copy)]
struct Channel {
    id: u16,
    sequence: u32,
    count: u64,
}

impl std::fmt::Debug for RecordingWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordingWriter").field("path", &self.path).finish_non_exhaustive()
    }
}

impl RecordingWriter {
    /// Creates `path` (never overwriting a file that exists).
    pub fn create(path: &Path) -> Result<Self> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| Error::Io {
                what: "create the directory",
                path: dir.to_path_buf(),
                source,
            })?;
        }
        let file = std::fs::OpenOptions::new().write(true).create_new(true).open(path).map_err(|source| Error::Io {
            what: "create the recording",
            path: path.to_path_buf(),
            source,
        })?;
        let sync = file.try_clone().map_err(|source| Error::Io { what: "open", path: path.to_path_buf(), source })?;
        let w = mcap::WriteOptions::new()
            .profile("empathy")
            .library(format!("empathy-recorder {}", protocol::SOFTWARE_VERSION))
            .compression(Some(mcap::Compression::Zstd))
            // Compress on the writing thread: mcap's default spawns a pool
            // per file, which a sweep of in-process sessions (one file per
            // core) turns into contention, for chunks of about 1 MiB that
            // one thread compresses in a few milliseconds.
            .compression_threads(0)
            .compression_level(1)
            .create(BufWriter::new(file))
            .map_err(|source| Error::Mcap { path: path.to_path_buf(), source })?;
        Ok(Self { path: path.to_path_buf(), w, channels: HashMap::new(), unflushed: false, sync })
    }

    fn mcap_error(&self, source: mcap::McapError) -> Error {
        Error::Mcap { path: self.path.clone(), source }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Messages written per key.
    pub fn counts(&self) -> BTreeMap<String, u64> {
        self.channels.iter().map(|(k, c)| (k.clone(), c.count)).collect()
    }

    fn add_channel(&mut self, key: &str, stream: Option<&Stream>) -> Result<Channel> {
        let type_name = stream.map_or("Unknown", |s| s.message_type());
        let path = self.path.clone();
        let mcap = move |source| Error::Mcap { path: path.clone(), source };
        let schema = self
            .w
            .add_schema(
                &format!("empathy.{type_name}"),
                SCHEMA_ENCODING,
                format!(
                    "protocol v{}: the Rust type protocol::{type_name}, postcard-encoded after one version byte",
                    protocol::PROTOCOL_VERSION
                )
                .as_bytes(),
            )
            .map_err(&mcap)?;
        let mut meta = BTreeMap::new();
        meta.insert("protocol".to_string(), protocol::PROTOCOL_VERSION.to_string());
        let id = self.w.add_channel(schema, key, MESSAGE_ENCODING, &meta).map_err(&mcap)?;
        let c = Channel { id, sequence: 0, count: 0 };
        self.channels.insert(key.to_string(), c);
        Ok(c)
    }

    /// Writes one message as received at `log_time_ns` (wall clock).
    pub fn write(&mut self, key: &str, stream: Option<&Stream>, data: &[u8], log_time_ns: u64) -> Result<()> {
        if !self.channels.contains_key(key) {
            self.add_channel(key, stream)?;
        }
        // Present now; looked up without allocating, as this runs per message.
        let Some(c) = self.channels.get_mut(key) else { return Ok(()) };
        c.sequence += 1;
        c.count += 1;
        let header = mcap::records::MessageHeader {
            channel_id: c.id,
            sequence: c.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.w.write_to_known_channel(&header, data).map_err(|source| self.mcap_error(source))?;
        self.unflushed = true;
        Ok(())
    }

    /// Writes a metadata record.
    pub fn metadata(&mut self, name: &str, fields: BTreeMap<String, String>) -> Result<()> {
        let m = mcap::records::Metadata { name: name.to_string(), metadata: fields };
        self.w.write_metadata(&m).map_err(|source| self.mcap_error(source))?;
        self.unflushed = true;
        Ok(())
    }

    /// Ends the current chunk and pushes it to disk.
    pub fn flush(&mut self) -> Result<()> {
        if self.unflushed {
            self.w.flush().map_err(|source| self.mcap_error(source))?;
            self.unflushed = false;
        }
        Ok(())
    }

    /// Flushes, then waits until the file's data is on disk (so it
    /// survives the machine, not only the process). Costs a disk sync: the
    /// recorder does it on its timer, not per message.
    pub fn sync(&mut self) -> Result<()> {
        self.flush()?;
        self.sync.sync_data().map_err(|source| Error::Io { what: "sync", path: self.path.clone(), source })
    }

    /// Writes the summary and footer.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.w.finish().map_err(|source| Error::Mcap { path: self.path.clone(), source })?;
        self.sync.sync_all().map_err(|source| Error::Io { what: "sync", path: self.path.clone(), source })?;
        Ok(self.path)
    }
}
