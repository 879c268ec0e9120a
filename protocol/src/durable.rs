//! Writing a file so that a crash or a failed write never leaves it half
//! written: the bytes go to a temporary file beside it, are synced to disk,
//! and only then renamed over the old one (an atomic step on POSIX file
//! systems); the directory is synced so the rename itself survives a
//! crash. On any failure the old file is untouched and the temporary one
//! removed.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Replaces `path` with `bytes`, durably; see the module docs.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::OpenOptions::new().write(true).create(true).truncate(true).open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        // The rename is durable once the directory is.
        std::fs::File::open(&dir)?.sync_all()
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Whether files can be created in `dir` (created if missing): a file is
/// written, synced and removed. Checked before a process promises to write
/// there (the recorder, before it declares itself present).
pub fn check_writable(dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let probe = dir.join(format!(".writable-{}", std::process::id()));
    let mut f = std::fs::File::create(&probe)?;
    let r = f.write_all(b"probe").and_then(|_| f.sync_all());
    let _ = std::fs::remove_file(&probe);
    r
}

/// Whether a file can be written at `path` (its directory made if
/// missing), without touching `path` itself: for outputs written only at
/// the end of a run, checked at its start.
pub fn check_writable_file(path: &Path) -> std::io::Result<()> {
    if path.is_dir() {
        return Err(std::io::Error::other("it is a directory"));
    }
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    check_writable(dir)
}

/// Whether a file could be written at `path`, making nothing that is not
/// there: the nearest directory above it that exists must take a file (a
/// probe made and removed). For a static check (`env-server check`).
pub fn check_could_write(path: &Path) -> std::io::Result<()> {
    if path.is_dir() {
        return Err(std::io::Error::other("it is a directory"));
    }
    let mut dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    while !dir.exists() {
        dir = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
    if !dir.is_dir() {
        return Err(std::io::Error::other(format!("{} is not a directory", dir.display())));
    }
    check_writable(dir)
}

/// Where a file that cannot be written at `path` goes instead: the system
/// temporary directory, under a name with the original's and the pid.
pub fn fallback_path(path: &Path) -> std::path::PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "unnamed".into());
    std::env::temp_dir().join(format!("unsaved-{}-{name}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("durable-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("dir");
        d
    }

    #[test]
    fn replaces_whole_and_leaves_no_temporary() {
        let d = scratch("replace");
        let p = d.join("b.brain");
        write_atomic(&p, b"old").expect("first");
        write_atomic(&p, b"new").expect("second");
        assert_eq!(std::fs::read(&p).expect("read"), b"new");
        assert_eq!(std::fs::read_dir(&d).expect("dir").count(), 1, "no temporary left");
        let _ = std::fs::remove_dir_all(d);
    }

    #[test]
    fn a_failed_write_keeps_the_old_file() {
        let d = scratch("fail");
        let p = d.join("b.brain");
        write_atomic(&p, b"old").expect("first");
        // A directory where the temporary would go makes the write fail.
        let tmp = d.join(format!(".b.brain.tmp-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).expect("block");
        assert!(write_atomic(&p, b"new").is_err());
        assert_eq!(std::fs::read(&p).expect("read"), b"old");
        let _ = std::fs::remove_dir_all(d);
    }

    #[test]
    fn writability_is_checked() {
        let d = scratch("writable");
        assert!(check_writable(&d.join("sub")).is_ok());
        let file = d.join("plain");
        std::fs::write(&file, b"x").expect("file");
        assert!(check_writable(&file.join("under-a-file")).is_err());
        let _ = std::fs::remove_dir_all(d);
    }
}
