//! Durable files: atomic write-then-rename, and a sealed format (a one-line JSON header with
//! the payload's length and FNV-1a 64 checksum, then the payload) so that a truncated or
//! corrupted checkpoint is refused with a message naming the file, never silently read.

use crate::error::{CoreError, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The temporary sibling `<path>.tmp` used by [`write_atomic`]: a fixed name, so a run that
/// resumes after being killed mid-write overwrites the leftover instead of leaving it.
pub fn temp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

fn file_error(path: &Path, reason: impl std::fmt::Display) -> CoreError {
    CoreError::File { path: path.display().to_string(), reason: reason.to_string() }
}

/// Writes `bytes` to `<path>.tmp`, flushes it to disk, then renames it over `path`: readers
/// see either the old file or the whole new one, also after a crash or `SIGKILL`. For a file
/// that one process writes at a time (checkpoints, snapshots, run files).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_through(path, &temp_path(path), bytes)
}

/// As [`write_atomic`] through `<path>.<pid>.tmp`, for files that several processes may write
/// at once with the same content (e.g. cluster shards packing the same specimen): each writes
/// its own temporary file, and the last rename wins.
pub fn write_atomic_shared(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(format!(".{}.tmp", std::process::id()));
    write_through(path, &path.with_file_name(name), bytes)
}

fn write_through(path: &Path, tmp: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let mut f = std::fs::File::create(tmp).map_err(|e| file_error(tmp, e))?;
    f.write_all(bytes).map_err(|e| file_error(tmp, e))?;
    f.sync_all().map_err(|e| file_error(tmp, e))?;
    drop(f);
    std::fs::rename(tmp, path).map_err(|e| file_error(path, e))
}

/// FNV-1a 64-bit hash of `bytes` (a fast checksum against accidental corruption, not a
/// cryptographic one).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Header line of a sealed file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SealHeader {
    /// What the payload is, e.g. `"ceramdem-lab-checkpoint"`.
    pub format: String,
    /// Version of that format.
    pub version: u32,
    /// Length of the payload in bytes.
    pub payload_bytes: u64,
    /// FNV-1a 64 of the payload, 16 hex digits.
    pub fnv1a64: String,
}

/// A sealed file's text: the header line, `\n`, then `payload`.
pub fn seal(format: &str, version: u32, payload: &str) -> String {
    let header = SealHeader {
        format: format.into(),
        version,
        payload_bytes: payload.len() as u64,
        fnv1a64: format!("{:016x}", fnv1a64(payload.as_bytes())),
    };
    let mut text = serde_json::to_string(&header).expect("a header always serialises");
    text.push('\n');
    text.push_str(payload);
    text
}

/// True if `text` starts like a sealed file (a header line with a `format` field).
pub fn is_sealed(text: &str) -> bool {
    text.starts_with("{\"format\":")
}

/// Checks a sealed file's text read from `path` and returns its payload. Errors name the file
/// and say what is wrong: not a sealed file, another format or version, truncated (with the
/// byte counts), or a checksum mismatch (corrupted).
pub fn unseal<'a>(path: &Path, text: &'a str, format: &str, version: u32) -> Result<&'a str> {
    let (head, payload) = text
        .split_once('\n')
        .ok_or_else(|| file_error(path, "truncated or not a sealed file: no header line"))?;
    let header: SealHeader = serde_json::from_str(head)
        .map_err(|e| file_error(path, format!("unreadable header line ({e}); not a {format} file")))?;
    if header.format != format {
        return Err(file_error(path, format!("is a '{}' file, expected '{format}'", header.format)));
    }
    if header.version != version {
        return Err(file_error(
            path,
            format!(
                "{format} version {} is not supported (this build reads version {version})",
                header.version
            ),
        ));
    }
    let found = payload.len() as u64;
    if found < header.payload_bytes {
        return Err(file_error(
            path,
            format!(
                "truncated: the header announces {} payload bytes, the file holds {found}",
                header.payload_bytes
            ),
        ));
    }
    if found > header.payload_bytes {
        return Err(file_error(
            path,
            format!("corrupted: {found} payload bytes where the header announces {}", header.payload_bytes),
        ));
    }
    let sum = format!("{:016x}", fnv1a64(payload.as_bytes()));
    if sum != header.fnv1a64 {
        return Err(file_error(
            path,
            format!("corrupted: payload checksum {sum} does not match the header's {}", header.fnv1a64),
        ));
    }
    Ok(payload)
}

/// Reads `path` as UTF-8 text; the error names the file.
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| file_error(path, e))?;
    String::from_utf8(bytes).map_err(|e| file_error(path, format!("corrupted: not UTF-8 text ({e})")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("x.ckpt")
    }

    #[test]
    fn round_trip_and_every_kind_of_damage_is_named() {
        let text = seal("demo", 1, "{\"a\":1.5}");
        assert_eq!(unseal(p(), &text, "demo", 1).unwrap(), "{\"a\":1.5}");
        let msg = |t: &str| unseal(p(), t, "demo", 1).unwrap_err().to_string();
        assert!(msg(&text[..text.len() - 2]).contains("truncated"), "{}", msg(&text[..text.len() - 2]));
        assert!(msg(&text.replace("1.5", "1.6")).contains("checksum"));
        assert!(msg(&format!("{text} ")).contains("corrupted"));
        assert!(msg(&text[..10]).contains("no header line"));
        assert!(msg("{\"a\":1}\n{}").contains("unreadable header"));
        assert!(unseal(p(), &text, "other", 1).unwrap_err().to_string().contains("expected 'other'"));
        assert!(unseal(p(), &text, "demo", 2).unwrap_err().to_string().contains("version 1"));
        assert!(msg(&text[..10]).contains("x.ckpt"), "the message names the file");
    }

    #[test]
    fn fnv_matches_reference_values() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn atomic_write_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("dem-core-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.json");
        write_atomic(&f, b"one").unwrap();
        write_atomic(&f, b"two").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"two");
        assert!(!temp_path(&f).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
