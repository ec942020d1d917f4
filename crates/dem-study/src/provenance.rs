//! What produced a result (package version, git commit, wall time) and the summary file
//! each study writes with it.

use std::path::Path;

/// The committed records' folder (`records::DEFAULT_DIR`, which a test keeps equal; this
/// module sits below `records`, so it does not import it): data, left out of the dirt check.
pub(crate) const RECORDS_DIR: &str = "studies/results";

/// What produced a result: the package version, the git commit of the checkout (`-dirty`
/// with uncommitted changes to tracked files outside the committed records; `unknown`
/// outside a git checkout) and the wall time of this invocation so far.
pub(crate) fn provenance() -> serde_json::Value {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(crate::checkout_root())
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    // Changes to the committed records are data, not code: a campaign that writes records
    // into its own checkout stays clean.
    let status = git(&["status", "--porcelain", "-uno", "--", ".", &format!(":(exclude){RECORDS_DIR}")]);
    let commit = match (git(&["rev-parse", "--short=12", "HEAD"]), status) {
        (Some(c), Some(changes)) if !changes.is_empty() => format!("{c}-dirty"),
        (Some(c), _) => c,
        _ => "unknown".into(),
    };
    serde_json::json!({
        "package": env!("CARGO_PKG_VERSION"),
        "git_commit": commit,
        "wall_seconds": crate::started().elapsed().as_secs_f64(),
    })
}

/// Writes `<dir>/summary.json` atomically with the [`provenance`] under `code_version`.
pub(crate) fn write_summary(dir: &Path, mut summary: serde_json::Value) -> Result<(), crate::StudyError> {
    if let Some(map) = summary.as_object_mut() {
        map.insert("code_version".into(), provenance());
    }
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    crate::run_file::write_text(&dir.join("summary.json"), &text)
}
