//! The batch scripts. Directive values are checked words (`quote::check_*`) and every value the
//! shell reads is a single-quoted word (`quote::sh`); no manifest string is written into a script
//! at all: a task finds its run id in `index.json` by its array and task index.

use super::quote::{sh, sh_path};
use std::path::Path;

/// The `#SBATCH` directives every script of a submission shares.
#[derive(Clone, Debug, Default)]
pub struct Directives {
    pub partition: Option<String>,
    pub time: Option<String>,
    pub cpus_per_task: u32,
    pub mem: Option<String>,
    pub account: Option<String>,
    /// Extra `#SBATCH` lines, verbatim.
    pub extra: Vec<String>,
    /// Seconds before the time limit at which a task is sent SIGUSR1 (0: not at all); only the
    /// array scripts ask for it.
    pub signal_lead: u32,
}

impl Directives {
    fn lines(&self) -> String {
        let mut s = format!("#SBATCH --cpus-per-task={}\n", self.cpus_per_task);
        for (flag, v) in [
            ("partition", &self.partition),
            ("time", &self.time),
            ("mem", &self.mem),
            ("account", &self.account),
        ] {
            if let Some(v) = v {
                s.push_str(&format!("#SBATCH --{flag}={v}\n"));
            }
        }
        for e in &self.extra {
            s.push_str(&format!("#SBATCH {}\n", e.trim()));
        }
        s
    }
}

/// Where the scripts run and what they call; all absolute.
pub struct Paths<'a> {
    pub harness: &'a Path,
    pub cwd: &'a Path,
    pub submission: &'a Path,
}

/// The `--array` value: tasks `0..n`, at most `max_parallel` at once.
pub fn array_spec(n: usize, max_parallel: Option<u32>) -> String {
    let throttle = max_parallel.map_or(String::new(), |k| format!("%{k}"));
    format!("0-{}{throttle}", n.saturating_sub(1))
}

/// Array `k` of a submission: task i simulates `index.arrays[k][i]`.
pub fn array(
    experiment: &str,
    k: usize,
    n_tasks: usize,
    max_parallel: Option<u32>,
    d: &Directives,
    p: &Paths,
) -> String {
    format!(
        "#!/bin/bash
# cellsph: experiment {experiment}, array {k} of the submission in this folder. Task i simulates
# the run arrays[{k}][i] of index.json through `harness slurm-task` (threads: SLURM_CPUS_PER_TASK).
# sbatch is run from this folder, so logs/ is here.
#SBATCH --job-name=cellsph-{experiment}
#SBATCH --array={array}
#SBATCH --output=logs/%A_%a.out
{signal}{directives}set -eu
cd -- {cwd}
exec {harness} slurm-task {submission} --array {k}
",
        array = array_spec(n_tasks, max_parallel),
        // to the batch shell, which `exec` makes the harness: it checkpoints and ends
        signal = if d.signal_lead > 0 {
            format!("#SBATCH --signal=B:USR1@{}\n", d.signal_lead)
        } else {
            String::new()
        },
        directives = d.lines(),
        cwd = sh_path(p.cwd),
        harness = sh_path(p.harness),
        submission = sh_path(p.submission),
    )
}

/// The report job: `harness report` over the experiment once the arrays have ended (it is
/// submitted with `--dependency=afterany:<arrays>`).
pub fn report(
    experiment: &str,
    manifest: &str,
    reports: &Path,
    data: &Path,
    out: &Path,
    d: &Directives,
    p: &Paths,
) -> String {
    format!(
        "#!/bin/bash
# cellsph: experiment {experiment}: `harness report` once the arrays of this submission ended.
#SBATCH --job-name=cellsph-{experiment}-report
#SBATCH --output=logs/report-%j.out
{directives}set -eu
cd -- {cwd}
exec {harness} report {manifest} --out {out} --reports {reports} --data {data}
",
        directives = d.lines(),
        cwd = sh_path(p.cwd),
        harness = sh_path(p.harness),
        manifest = sh(manifest),
        out = sh_path(out),
        reports = sh_path(reports),
        data = sh_path(data),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_spec_counts_from_zero_and_throttles() {
        assert_eq!(array_spec(12, Some(4)), "0-11%4");
        assert_eq!(array_spec(1, None), "0-0");
    }

    #[test]
    fn scripts_quote_every_path_and_list_the_directives() {
        let d = Directives {
            partition: Some("short".into()),
            time: Some("1:00:00".into()),
            cpus_per_task: 4,
            mem: None,
            account: None,
            extra: vec!["--qos=low".into()],
            signal_lead: 90,
        };
        let p = Paths {
            harness: Path::new("/opt/bin/harness"),
            cwd: Path::new("/home/me/it's $(here)"),
            submission: Path::new("/home/me/runs/x/slurm/1"),
        };
        let s = array("x", 0, 5, Some(2), &d, &p);
        for line in [
            "#SBATCH --array=0-4%2\n",
            "#SBATCH --cpus-per-task=4\n",
            "#SBATCH --partition=short\n",
            "#SBATCH --time=1:00:00\n",
            "#SBATCH --qos=low\n",
            "#SBATCH --signal=B:USR1@90\n",
            "cd -- '/home/me/it'\\''s $(here)'\n",
            "exec '/opt/bin/harness' slurm-task '/home/me/runs/x/slurm/1' --array 0\n",
        ] {
            assert!(s.contains(line), "{line} not in\n{s}");
        }
        assert!(!s.contains("--mem"));
        let r = report(
            "x",
            "a b.toml",
            Path::new("/r"),
            Path::new("/d"),
            Path::new("/o"),
            &d,
            &p,
        );
        assert!(
            r.contains("report 'a b.toml' --out '/o' --reports '/r' --data '/d'\n"),
            "{r}"
        );
        // the report job has no run to checkpoint: no signal for it
        assert!(!r.contains("--signal"), "{r}");
    }
}
