//! Talking to Slurm: finding `sbatch` on PATH, submitting a script with `--parsable` and
//! reading the job id, asking `squeue` what is still queued, `scancel` of a stale job.

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The executable `program` in the directories of `path` (a PATH value), if any.
pub fn find_on_path(program: &str, path: Option<&OsStr>) -> Option<PathBuf> {
    std::env::split_paths(path?).map(|d| d.join(program)).find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    p.metadata().map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0).unwrap_or(false)
}

/// `sbatch` from this process's PATH, or an error saying what to do without it.
pub fn require_sbatch() -> Result<PathBuf, crate::StudyError> {
    let path = std::env::var_os("PATH");
    find_on_path("sbatch", path.as_deref()).ok_or_else(|| {
        crate::StudyError::from(format!(
            "--submit needs Slurm's `sbatch`, which is not on PATH ({}); on the cluster's login node load Slurm \
             (e.g. `module load slurm`), or drop --submit to only write the scripts and print the sbatch commands",
            path.map(|p| p.to_string_lossy().into_owned()).unwrap_or_else(|| "PATH is unset".into())
        ))
    })
}

/// Runs `sbatch --parsable <args> <script>` and returns the job id (without a `;cluster`).
pub fn submit(sbatch: &Path, args: &[String], script: &Path) -> Result<String, crate::StudyError> {
    let out = Command::new(sbatch)
        .arg("--parsable")
        .args(args)
        .arg(script)
        .output()
        .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", sbatch.display())))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(format!(
            "sbatch {} {} failed ({}): {}",
            args.join(" "),
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )
        .into());
    }
    parse_job_id(&stdout)
        .ok_or_else(|| crate::StudyError::Failed(format!("sbatch printed no job id: '{}'", stdout.trim())))
}

/// The job id of `sbatch --parsable` output (`<id>` or `<id>;<cluster>`).
pub fn parse_job_id(stdout: &str) -> Option<String> {
    let id = stdout.lines().map(str::trim).rfind(|l| !l.is_empty())?.split(';').next()?.trim();
    (!id.is_empty() && id.bytes().all(|b| b.is_ascii_digit())).then(|| id.to_string())
}

/// Ids of the tasks of `job` still pending or running, per `squeue` (None without squeue).
pub fn queued(job: &str) -> Option<Vec<String>> {
    let squeue = find_on_path("squeue", std::env::var_os("PATH").as_deref())?;
    let out = Command::new(squeue).args(["-h", "-o", "%i", "-j", job]).output().ok()?;
    // squeue fails for ids that left the controller's memory: nothing queued then.
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(|l| l.trim().to_string())
            .filter(|l| !l.is_empty())
            .collect(),
    )
}

/// Cancels `job` (best effort; reports whether scancel succeeded).
pub fn cancel(job: &str) -> bool {
    find_on_path("scancel", std::env::var_os("PATH").as_deref())
        .and_then(|s| Command::new(s).arg(job).status().ok())
        .is_some_and(|s| s.success())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_parsable_output() {
        assert_eq!(parse_job_id("1234\n").as_deref(), Some("1234"));
        assert_eq!(parse_job_id("77;cluster\n").as_deref(), Some("77"));
        assert_eq!(parse_job_id("warning: x\n88\n").as_deref(), Some("88"));
        assert_eq!(parse_job_id(""), None);
        assert_eq!(parse_job_id("Submitted batch job 5"), None);
    }

    #[test]
    fn finds_programs_only_where_path_says() {
        let dir = std::env::temp_dir().join(format!("ceramdem-path-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fake = dir.join("sbatch");
        std::fs::write(&fake, "#!/bin/sh\necho 42\n").unwrap();
        assert_eq!(find_on_path("sbatch", Some(dir.as_os_str())), None, "not executable yet");
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
        assert_eq!(find_on_path("sbatch", Some(dir.as_os_str())), Some(fake.clone()));
        assert_eq!(find_on_path("sbatch", Some(OsStr::new("/nonexistent-dir"))), None);
        assert_eq!(find_on_path("sbatch", None), None);
        assert_eq!(submit(&fake, &["--array=1,3".into()], Path::new("x.sh")).unwrap(), "42");
        std::fs::remove_dir_all(&dir).ok();
    }
}
