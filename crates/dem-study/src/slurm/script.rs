//! The two batch scripts of a Slurm campaign: a job array whose task `i` runs shard `i/n`
//! of the study into the shared output directory, and a merge job that summarises the runs.
//! Pure text rendering, testable without Slurm.

use crate::test_kind::TestKind;
use std::path::{Path, PathBuf};

/// Everything the scripts say.
#[derive(Debug, Clone)]
pub struct ScriptSpec {
    /// Study name or absolute path of the study file, as passed to `study`.
    pub study: String,
    /// Label used in job names and file names (the study's name).
    pub label: String,
    /// Scale name.
    pub scale: String,
    /// Seed-count override.
    pub seeds: Option<usize>,
    /// Table 1 studies: only these material sets (`--sets`).
    pub sets: Option<Vec<String>>,
    /// Table 1 studies: only these tests (`--tests`).
    pub tests: Option<Vec<TestKind>>,
    /// Absolute output directory (`--out`).
    pub out: PathBuf,
    /// Absolute path of the release binary the jobs run.
    pub binary: PathBuf,
    /// Workspace root, named in the message when the binary is missing.
    pub root: PathBuf,
    /// Array tasks (shards).
    pub array_size: usize,
    /// CPUs per array task (the shard's `--jobs`).
    pub cpus_per_task: usize,
    /// Partition, if any.
    pub partition: Option<String>,
    /// Time limit per task, if any.
    pub time: Option<String>,
    /// Directory of the scripts; logs go to `<dir>/logs/`.
    pub dir: PathBuf,
}

/// Quotes `s` for a POSIX shell (single quotes).
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty() && s.bytes().all(|b| b.is_ascii_alphanumeric() || b"/._-+:=,@%".contains(&b)) {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn quote_path(p: &Path) -> String {
    shell_quote(&p.to_string_lossy())
}

impl ScriptSpec {
    /// The `#SBATCH` lines shared by both scripts.
    fn header(&self, job_name: &str, cpus: usize, log: &str) -> String {
        let mut h = String::from("#!/bin/bash\n");
        h.push_str(&format!("#SBATCH --job-name={job_name}\n"));
        h.push_str(&format!("#SBATCH --cpus-per-task={cpus}\n"));
        h.push_str("#SBATCH --ntasks=1\n");
        if let Some(t) = &self.time {
            h.push_str(&format!("#SBATCH --time={t}\n"));
        }
        if let Some(p) = &self.partition {
            h.push_str(&format!("#SBATCH --partition={p}\n"));
        }
        h.push_str(&format!("#SBATCH --output={}\n", self.dir.join("logs").join(log).display()));
        h
    }

    /// The checks both scripts make before running the binary.
    fn preamble(&self) -> String {
        format!(
            "set -euo pipefail\nBIN={bin}\nif [ ! -x \"$BIN\" ]; then\n  echo \"error: the study binary $BIN is missing or not executable; build it with 'cargo build --release -p xtask' in {root} and resubmit\" >&2\n  exit 2\nfi\n",
            bin = quote_path(&self.binary),
            root = quote_path(&self.root),
        )
    }

    /// The study options shared by the shard and merge commands.
    fn study_options(&self) -> String {
        let mut s = format!("--scale {}", shell_quote(&self.scale));
        if let Some(k) = self.seeds {
            s.push_str(&format!(" --seeds {k}"));
        }
        // The shards must see the job list the submission planned, so the subset options
        // travel with them.
        let tests: Option<Vec<String>> =
            self.tests.as_ref().map(|t| t.iter().map(|t| t.name().to_string()).collect());
        for (flag, names) in [("--sets", &self.sets), ("--tests", &tests)] {
            if let Some(names) = names {
                s.push_str(&format!(" {flag} {}", shell_quote(&names.join(","))));
            }
        }
        s.push_str(&format!(" --out {}", quote_path(&self.out)));
        s
    }

    /// The job-array script: task `$SLURM_ARRAY_TASK_ID` runs that shard of `array_size`.
    pub fn array_script(&self) -> String {
        let n = self.array_size;
        let mut s =
            self.header(&format!("ceramdem-{}", self.label), self.cpus_per_task, "shard-%a-job-%A.out");
        s.push_str(&format!("#SBATCH --array=0-{}\n", n.saturating_sub(1)));
        s.push_str(&format!(
            "# Shard $SLURM_ARRAY_TASK_ID of {n} of study {}, written by `cargo xtask study --slurm`.\n",
            self.label
        ));
        s.push_str(&self.preamble());
        s.push_str(
            ": \"${SLURM_ARRAY_TASK_ID:?run this script as a Slurm array job (sbatch), not directly}\"\n",
        );
        s.push_str(&format!(
            "exec \"$BIN\" study {} {} --jobs {} --shard \"$SLURM_ARRAY_TASK_ID/{n}\"\n",
            shell_quote(&self.study),
            self.study_options(),
            self.cpus_per_task
        ));
        s
    }

    /// The merge script: summarises every run of the shared output directory.
    pub fn merge_script(&self) -> String {
        let mut s = self.header(&format!("ceramdem-{}-merge", self.label), 1, "merge-job-%j.out");
        s.push_str(&format!(
            "# Merge of the {} shards of study {}, written by `cargo xtask study --slurm`.\n",
            self.array_size, self.label
        ));
        s.push_str(&self.preamble());
        s.push_str(&format!(
            "exec \"$BIN\" study merge {} {}\n",
            shell_quote(&self.study),
            self.study_options()
        ));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> ScriptSpec {
        ScriptSpec {
            study: "/data/my studies/e.json".into(),
            label: "e".into(),
            scale: "quick".into(),
            seeds: Some(3),
            sets: None,
            tests: None,
            out: "/scratch/out".into(),
            binary: "/home/u/ceramdem/target/release/xtask".into(),
            root: "/home/u/ceramdem".into(),
            array_size: 4,
            cpus_per_task: 2,
            partition: Some("short".into()),
            time: Some("01:30:00".into()),
            dir: "/scratch/out/e/slurm".into(),
        }
    }

    #[test]
    fn array_script_runs_its_shard_of_n_with_the_study_options() {
        let s = spec().array_script();
        assert!(s.starts_with("#!/bin/bash\n"));
        for line in [
            "#SBATCH --array=0-3\n",
            "#SBATCH --cpus-per-task=2\n",
            "#SBATCH --time=01:30:00\n",
            "#SBATCH --partition=short\n",
            "#SBATCH --job-name=ceramdem-e\n",
            "#SBATCH --output=/scratch/out/e/slurm/logs/shard-%a-job-%A.out\n",
            "BIN=/home/u/ceramdem/target/release/xtask\n",
            "exec \"$BIN\" study '/data/my studies/e.json' --scale quick --seeds 3 --out /scratch/out --jobs 2 --shard \"$SLURM_ARRAY_TASK_ID/4\"\n",
        ] {
            assert!(s.contains(line), "missing {line:?} in\n{s}");
        }
        // The binary check comes before the run.
        assert!(s.find("[ ! -x \"$BIN\" ]").unwrap() < s.find("exec ").unwrap());
        assert!(s.contains("cargo build --release -p xtask' in /home/u/ceramdem"));
    }

    #[test]
    fn the_shards_and_the_merge_get_the_subset_of_sets_and_tests() {
        let mut sp = spec();
        sp.sets = Some(vec!["table2".into(), "my set".into()]);
        sp.tests = Some(vec![TestKind::ThreePointBending, TestKind::Senb]);
        let opts = "--scale quick --seeds 3 --sets 'table2,my set' --tests 3pb,senb --out /scratch/out";
        assert!(sp.array_script().contains(&format!("e.json' {opts} --jobs 2")), "{}", sp.array_script());
        assert!(sp.merge_script().contains(&format!("e.json' {opts}\n")), "{}", sp.merge_script());
    }

    #[test]
    fn merge_script_merges_into_the_same_directory() {
        let mut sp = spec();
        sp.partition = None;
        sp.time = None;
        let s = sp.merge_script();
        assert!(s.contains("#SBATCH --cpus-per-task=1\n"));
        assert!(!s.contains("--array"), "the merge is a single job:\n{s}");
        assert!(!s.contains("--partition") && !s.contains("--time"), "no options that were not given:\n{s}");
        assert!(s.contains(
            "exec \"$BIN\" study merge '/data/my studies/e.json' --scale quick --seeds 3 --out /scratch/out\n"
        ));
    }

    #[test]
    fn the_scripts_run_in_bash_and_fail_fast_without_the_binary() {
        let dir = std::env::temp_dir().join(format!("ceramdem-script-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut sp = spec();
        sp.binary = dir.join("no-such-xtask");
        let path = dir.join("array.sh");
        std::fs::write(&path, sp.array_script()).unwrap();
        let out = std::process::Command::new("bash")
            .arg(&path)
            .env("SLURM_ARRAY_TASK_ID", "1")
            .output()
            .expect("bash runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "stderr: {err}");
        assert!(err.contains("no-such-xtask is missing"), "stderr: {err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn quoting_survives_spaces_and_quotes() {
        assert_eq!(shell_quote("plain/path-1.json"), "plain/path-1.json");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
    }
}
