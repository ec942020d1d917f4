//! Reading the input files a user passes (study files, material sets, calibration
//! targets): regular files of a bounded size only, refused by name otherwise.

use std::path::Path;

/// Largest input file read (study, material and targets files are a few kB).
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// Reads an input file (study, material set, calibration targets): a regular file of at
/// most [`MAX_INPUT_BYTES`], so that a path to a device or a huge file is refused before
/// anything is read; the error names the path.
pub fn read_input(path: &Path) -> Result<String, crate::StudyError> {
    let meta =
        std::fs::metadata(path).map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))?;
    if !meta.is_file() {
        return Err(format!("{}: not a regular file", path.display()).into());
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(format!(
            "{}: {} bytes; an input file may have at most {MAX_INPUT_BYTES} bytes",
            path.display(),
            meta.len()
        )
        .into());
    }
    std::fs::read_to_string(path).map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))
}
