//! Reads a recording back: every message in file order and the metadata
//! records. A file cut short (a recorder killed mid-write) reads up to its
//! last complete chunk, and says so.

use crate::error::{Error, Result};
use bytes::Bytes;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

pub use crate::recorded::{RecordedMessage, Recording};

/// Bytes that are not a recording.
#[derive(Debug, thiserror::Error)]
pub enum ParseError {
    #[error("not an MCAP recording: {0}")]
    Mcap(mcap::McapError),
    #[error("a message on channel {0}, which was never declared")]
    UnknownChannel(u16),
    #[error("a chunk claims {0} bytes uncompressed, more than any recording holds ({MAX_CHUNK_BYTES} at most)")]
    ChunkTooBig(u64),
    #[error("the chunks claim {claimed} bytes uncompressed, more than {most} for a file of this size")]
    TooMuch { claimed: u64, most: u64 },
    #[error("the file is damaged (its checksums do not match: {0}); it is not read")]
    Damaged(mcap::McapError),
    #[error(transparent)]
    Unreadable(#[from] crate::upgrade::Unreadable),
}

/// Whether a read error is a checksum's: damage, not a cut.
fn is_checksum(e: &mcap::McapError) -> bool {
    matches!(
        e,
        mcap::McapError::BadChunkCrc { .. }
            | mcap::McapError::BadDataCrc { .. }
            | mcap::McapError::BadAttachmentCrc { .. }
            | mcap::McapError::BadSummaryCrc { .. }
    )
}

/// How many times its size a file may decompress to (ours: 5 to 10).
pub const MAX_RATIO: u64 = 200;

/// The records of an MCAP file, chunks decompressed, every record's length
/// bounded (mcap's own chunk flattener bounds none inside a chunk, so a
/// corrupt length there could ask for any amount of memory).
struct Records<'a> {
    buf: &'a [u8],
    reader: mcap::sans_io::LinearReader,
}

impl<'a> Records<'a> {
    fn new(buf: &'a [u8]) -> Self {
        // Every chunk's checksum is checked before any of its messages is
        // taken, and the data section's at its end: a flipped bit is a
        // damaged file, never a message that reads differently.
        let options = mcap::sans_io::LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_record_length_limit(MAX_CHUNK_BYTES as usize);
        Self { buf, reader: mcap::sans_io::LinearReader::new_with_options(options) }
    }

    fn next(&mut self) -> Option<mcap::McapResult<mcap::records::Record<'static>>> {
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(mcap::sans_io::LinearReadEvent::ReadRequest(need)) => {
                    let len = need.min(self.buf.len());
                    self.reader.insert(len).copy_from_slice(&self.buf[..len]);
                    self.reader.notify_read(len);
                    self.buf = &self.buf[len..];
                }
                Ok(mcap::sans_io::LinearReadEvent::Record { data, opcode }) => {
                    return Some(mcap::parse_record(opcode, data).map(|r| r.into_owned()));
                }
                Err(e) => return Some(Err(e)),
            }
        }
        None
    }
}

/// The largest chunk a recording may claim. mcap sizes its buffer from the
/// chunk's header before decompressing, so a corrupt or hostile header
/// would otherwise ask for any amount of memory; our writer's chunks are
/// about 1 MiB.
pub const MAX_CHUNK_BYTES: u64 = 64 << 20;

impl Recording {
    pub fn read(path: &Path) -> Result<Recording> {
        let bytes =
            std::fs::read(path).map_err(|source| Error::Io { what: "read", path: path.to_path_buf(), source })?;
        Self::parse(&bytes)
            .map_err(|reason| Error::NotARecording { path: path.to_path_buf(), reason: reason.to_string() })
    }

    /// Parses a recording from its bytes; `Err` says why they are none.
    pub fn parse(bytes: &[u8]) -> std::result::Result<Recording, ParseError> {
        // A first pass that reads chunk headers only, without
        // decompressing: refuse a chunk, or a file, that claims more than a
        // recording of ours can hold (mcap sizes its buffers from these).
        let mut claimed: u64 = 0;
        if let Ok(linear) =
            mcap::read::LinearReader::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into())
        {
            for r in linear {
                match r {
                    Ok(mcap::records::Record::Chunk { header, .. }) => {
                        if header.uncompressed_size > MAX_CHUNK_BYTES {
                            return Err(ParseError::ChunkTooBig(header.uncompressed_size));
                        }
                        claimed = claimed.saturating_add(header.uncompressed_size);
                    }
                    Ok(_) => {}
                    // The second pass reports (or keeps up to) a cut.
                    Err(_) => break,
                }
            }
        }
        let most = (bytes.len() as u64).saturating_mul(MAX_RATIO).max(MAX_CHUNK_BYTES);
        if claimed > most {
            return Err(ParseError::TooMuch { claimed, most });
        }
        let mut rec = Recording::default();
        let mut topics: HashMap<u16, Arc<str>> = HashMap::new();
        let mut records = Records::new(bytes);
        let mut saw_end = false;
        let mut read_any = false;
        let mut channels_say: Option<u8> = None;
        // Payloads go back to back into one buffer; messages get their
        // slices of it once it is complete.
        let mut arena: Vec<u8> = Vec::with_capacity(bytes.len().saturating_mul(4));
        let mut spans: Vec<(Arc<str>, u64, usize, usize)> = Vec::new();
        while let Some(r) = records.next() {
            let r = match r {
                Ok(r) => r,
                // Nothing readable at all is not a cut recording but no
                // recording (wrong magic, another format, an empty file).
                Err(e) if is_checksum(&e) => return Err(ParseError::Damaged(e)),
                Err(e) if !read_any => return Err(ParseError::Mcap(e)),
                Err(e) => {
                    rec.truncated = Some(e.to_string());
                    break;
                }
            };
            read_any = true;
            match r {
                mcap::records::Record::Channel(c) => {
                    // Every channel says which protocol its writer spoke.
                    if let Some(v) = c.metadata.get("protocol").and_then(|v| v.parse::<u8>().ok()) {
                        channels_say = Some(channels_say.map_or(v, |w: u8| w.max(v)));
                    }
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
        crate::upgrade::upgrade(&mut rec, channels_say)?;
        Ok(rec)
    }
}
