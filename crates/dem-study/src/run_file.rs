//! A finished run's file `runs/<id>.json`: sealed like dem-core's checkpoints (a header line
//! with the payload's length and checksum, then the JSON), written atomically, so a truncated,
//! corrupted or half-written file is never read as a finished run; it is recomputed instead.

use dem_core::files::{is_sealed, seal, unseal, write_atomic};
use serde::{de::DeserializeOwned, Serialize};
use std::path::Path;

/// Format name of run files.
pub const RUN_FORMAT: &str = "ceramdem-run";
/// Version of the run file format.
pub const RUN_VERSION: u32 = 1;

/// The run stored at `path`, if it is complete and intact. Unsealed run files of earlier
/// versions are read as plain JSON (a damaged one does not parse and is recomputed).
pub fn read<T: DeserializeOwned>(path: &Path) -> Option<T> {
    let text = std::fs::read_to_string(path).ok()?;
    let json = if is_sealed(&text) { unseal(path, &text, RUN_FORMAT, RUN_VERSION).ok()? } else { &text[..] };
    serde_json::from_str(json).ok()
}

/// Writes `run` to `path`, sealed, through a flushed temporary file and a rename.
pub fn write<T: Serialize>(path: &Path, run: &T) -> Result<(), crate::StudyError> {
    let json = serde_json::to_string_pretty(run).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    write_atomic(path, seal(RUN_FORMAT, RUN_VERSION, &json).as_bytes())
        .map_err(|e| crate::StudyError::Failed(e.to_string()))
}

/// Writes `text` to `path` atomically (a flushed temporary file named after the process,
/// then a rename), so concurrent shards never write into each other's temporary files; the
/// error names the path.
pub fn write_text(path: &Path, text: &str) -> Result<(), crate::StudyError> {
    dem_core::files::write_atomic_shared(path, text.as_bytes())
        .map_err(|e| crate::StudyError::Failed(e.to_string()))
}
