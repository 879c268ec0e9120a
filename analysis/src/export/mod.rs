//! `recorder export`: recordings as tidy tables for pandas, polars or R —
//! `steps`, `episodes` and `sessions` ([`rows`]), one file each in the
//! output directory, every input file's rows together (a sweep directory
//! at once), as Parquet or CSV ([`write`]); or each recording copied with
//! JSON messages and their JSON Schemas for MCAP viewers ([`mcap_json`]).

pub mod mcap_json;
pub mod rows;
pub mod table;
pub mod write;

use recorder::error::{Error, Result};
use std::path::{Path, PathBuf};
pub use write::Format;

/// What an export wrote: each file with how many rows (tables) or
/// messages (MCAP copies) it holds.
#[derive(Debug, Clone)]
pub struct Written {
    pub files: Vec<(PathBuf, usize)>,
    pub unit: &'static str,
    pub recordings: usize,
}

/// Reads every recording (on every core) and writes the three tables to
/// `out`.
pub fn export(recordings: &[PathBuf], format: Format, out: &Path) -> Result<Written> {
    std::fs::create_dir_all(out).map_err(Error::io("create", out))?;
    if format == Format::McapJson {
        let files = crate::report::read_all_as("export", recordings, |p| mcap_json::write(p, out))?;
        return Ok(Written { files, unit: "messages", recordings: recordings.len() });
    }
    let read = crate::report::read_all_as("export", recordings, |p| {
        let name = p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned());
        rows::tables(p, &name)
    })?;
    let recordings = read.len();
    let mut read = read.into_iter();
    // The first file's tables are taken as they are; the others' rows are
    // appended (columns joined by name).
    let rows::Tables { mut steps, mut episodes, mut sessions } = read.next().unwrap_or_default();
    for t in read {
        steps.append(&t.steps);
        episodes.append(&t.episodes);
        sessions.append(&t.sessions);
    }
    let mut files = Vec::new();
    for (name, t) in [("steps", &steps), ("episodes", &episodes), ("sessions", &sessions)] {
        let path = out.join(format!("{name}.{}", format.extension()));
        write::write(t, format, &path)?;
        files.push((path, t.rows()));
    }
    Ok(Written { files, unit: "rows", recordings })
}
