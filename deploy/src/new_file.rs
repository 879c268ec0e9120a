//! Files that must not exist yet (certificates, keys, credentials): a
//! command that issues secrets never overwrites one.

use crate::error::{Error, Result};
use std::path::Path;

/// Writes `contents` to `path`, which must not exist; `private` files are
/// readable by their owner only.
pub fn create(path: &Path, contents: &str, private: bool) -> Result<()> {
    use std::io::Write;
    use std::os::unix::fs::OpenOptionsExt;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(if private { 0o600 } else { 0o644 })
        .open(path)
        .map_err(Error::io("create", path))?;
    f.write_all(contents.as_bytes()).map_err(Error::io("write", path))
}
