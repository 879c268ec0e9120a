//! Where a world's key lives: a file only its owner can read (mode 0600),
//! written by the env-server when it starts. Processes of the same user find
//! it by default (`agent --replace`); another host gets it by copying the
//! file (`--world-key FILE`). Whoever can read it has operator authority
//! over the world: that is the point, and the limit, of this protection.

use crate::auth::WorldKey;
use crate::WorldId;
use std::io::Write;
use std::os::unix::fs::{OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// A key file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    #[error("the world key {}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error("the world key {} is {len} bytes, not 64 hex digits", path.display())]
    Malformed { path: PathBuf, len: usize },
    #[error("the world key {} can be read by others (mode {mode:o}); make it 0600", path.display())]
    Exposed { path: PathBuf, mode: u32 },
    #[error(
        "the key directory {} can be written by others (mode {mode:o}): anyone could plant or swap a key there; make it 0700, or give another with EMPATHY_KEY_DIR or --world-key",
        path.display()
    )]
    OpenDirectory { path: PathBuf, mode: u32 },
}

/// The directory of key files: `$EMPATHY_KEY_DIR`, else
/// `$XDG_RUNTIME_DIR/empathy`, else `$HOME/.cache/empathy/keys`, else the
/// system temporary directory's `empathy-keys`.
pub fn default_dir() -> PathBuf {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    var("EMPATHY_KEY_DIR")
        .or_else(|| var("XDG_RUNTIME_DIR").map(|d| d.join("empathy")))
        .or_else(|| var("HOME").map(|h| h.join(".cache/empathy/keys")))
        .unwrap_or_else(|| std::env::temp_dir().join("empathy-keys"))
}

/// The default key file of `world`.
pub fn default_path(world: &WorldId) -> PathBuf {
    default_dir().join(format!("{}.key", world.as_str()))
}

/// Writes `key` to `path` (its directory made 0700 if new), readable by its
/// owner only, replacing any older key atomically. A directory others can
/// write to is refused: they could plant a link where the temporary file
/// goes, or swap the key. The temporary file is created new (`O_EXCL`,
/// which follows no link) under a name nobody can guess in advance.
pub fn write(path: &Path, key: &WorldKey) -> Result<(), KeyError> {
    let io = |source| KeyError::Io { path: path.to_path_buf(), source };
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.exists() {
        std::fs::create_dir_all(dir).map_err(io)?;
        std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o700)).map_err(io)?;
    }
    let mode = std::fs::metadata(dir).map_err(io)?.permissions().mode() & 0o7777;
    if mode & 0o022 != 0 {
        return Err(KeyError::OpenDirectory { path: dir.to_path_buf(), mode });
    }
    let hex: String = key.0.iter().map(|b| format!("{b:02x}")).collect();
    let (tmp, mut f) = create_fresh(path).map_err(io)?;
    let written = (|| {
        f.write_all(hex.as_bytes())?;
        f.write_all(b"\n")?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(io)
}

/// A new file beside `path`, mode 0600, under a name not there before:
/// `<path>.tmp-<pid>-<random>`, made with `create_new` (a file or link
/// planted under the name makes it try another).
fn create_fresh(path: &Path) -> std::io::Result<(PathBuf, std::fs::File)> {
    let mut last = None;
    for attempt in 0u32..16 {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        // Hashed with the key file's path and the attempt: not guessable
        // from the pid and the second alone.
        let mut h = std::collections::hash_map::DefaultHasher::new();
        std::hash::Hash::hash(&(nanos, attempt, path, std::process::id()), &mut h);
        let tmp = PathBuf::from(format!(
            "{}.tmp-{}-{:016x}",
            path.display(),
            std::process::id(),
            std::hash::Hasher::finish(&h)
        ));
        match std::fs::OpenOptions::new().write(true).create_new(true).mode(0o600).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no fresh name for the key's temporary file")))
}

/// Reads the key at `path`, refusing a file others can read.
pub fn read(path: &Path) -> Result<WorldKey, KeyError> {
    let io = |source| KeyError::Io { path: path.to_path_buf(), source };
    let mode = std::fs::metadata(path).map_err(io)?.permissions().mode() & 0o777;
    if mode & 0o077 != 0 {
        return Err(KeyError::Exposed { path: path.to_path_buf(), mode });
    }
    let text = std::fs::read_to_string(path).map_err(io)?;
    let hex = text.trim();
    let malformed = || KeyError::Malformed { path: path.to_path_buf(), len: hex.len() };
    if hex.len() != 64 {
        return Err(malformed());
    }
    let mut key = [0u8; 32];
    for (i, b) in key.iter_mut().enumerate() {
        *b = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).map_err(|_| malformed())?;
    }
    Ok(WorldKey(key))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_round_trips_readable_by_its_owner_only() {
        let dir = std::env::temp_dir().join(format!("world-key-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("w.key");
        let key = WorldKey([0xab; 32]);
        write(&path, &key).expect("written");
        assert_eq!(std::fs::metadata(&path).expect("meta").permissions().mode() & 0o777, 0o600);
        assert_eq!(read(&path).expect("read"), key);
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).expect("chmod");
        assert!(matches!(read(&path), Err(KeyError::Exposed { .. })));
        std::fs::write(&path, "abc").expect("write");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).expect("chmod");
        assert!(matches!(read(&path), Err(KeyError::Malformed { .. })));
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_planted_link_is_not_followed_and_an_open_directory_is_refused() {
        let dir = std::env::temp_dir().join(format!("world-key-link-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).expect("chmod");
        let victim = dir.join("victim");
        std::fs::write(&victim, "precious").expect("write");
        let path = dir.join("w.key");
        // A link planted at the name the old code used (pid-named).
        std::os::unix::fs::symlink(&victim, dir.join(format!("w.key.tmp-{}", std::process::id()))).expect("link");
        write(&path, &WorldKey([1; 32])).expect("written");
        assert_eq!(std::fs::read_to_string(&victim).expect("read"), "precious", "the link's target is untouched");
        assert_eq!(read(&path).expect("read"), WorldKey([1; 32]));
        // A directory anyone can write to is refused.
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o777)).expect("chmod");
        assert!(matches!(write(&path, &WorldKey([2; 32])), Err(KeyError::OpenDirectory { mode: 0o777, .. })));
        let _ = std::fs::remove_dir_all(dir);
    }
}
