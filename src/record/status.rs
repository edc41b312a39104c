//! How a run ended (`RunStatus`, the `status` of run.json) and the state of a run as its folder
//! shows it (`RunState`). These are the only places the status words are spelled: `harness
//! status`, the Slurm view, the analysis tables and the exit code all take them from here.

use serde::{Deserialize, Serialize};

/// How a run ended: the `status` of its run.json.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    Done,
    /// A stability monitor ended it; the records up to then are kept.
    Unstable,
    /// A state used up its step or wall-clock budget: the records up to then are kept.
    BudgetExceeded,
    /// An error or a panic: no result.
    Failed,
    /// Stopped by an interrupt before it finished.
    Stopped,
}

impl RunStatus {
    /// Every status, in the order `harness status` lists them.
    pub const ALL: [RunStatus; 5] = [
        RunStatus::Done,
        RunStatus::Unstable,
        RunStatus::BudgetExceeded,
        RunStatus::Failed,
        RunStatus::Stopped,
    ];

    /// The word run.json, `harness status` and the tables use (serde's spelling, checked by a test).
    pub const fn name(self) -> &'static str {
        match self {
            RunStatus::Done => "done",
            RunStatus::Unstable => "unstable",
            RunStatus::BudgetExceeded => "budget_exceeded",
            RunStatus::Failed => "failed",
            RunStatus::Stopped => "stopped",
        }
    }
}

/// The state of one run as its folder shows it.
#[derive(Clone, Debug, PartialEq)]
pub enum RunState {
    /// Never started (no folder, or an empty one).
    Pending,
    /// A process started it and is gone: it will be redone.
    Interrupted,
    /// A live process is running it: it holds the run's lock (any host sharing the folder), or,
    /// for a binary from before the locks, it is alive on this host. Its pid (0 if unknown).
    Running(u32),
    /// Its run.json exists but does not read as a record of this version (the reason): it is
    /// redone like an interrupted run.
    Unreadable(String),
    /// It ended with this status, and the reason when it did not end done.
    Ended(RunStatus, Option<String>),
}

impl RunState {
    /// Every state word, in the order `harness status` counts them.
    pub const NAMES: [&'static str; 9] = [
        "pending",
        "interrupted",
        "unreadable",
        "running",
        RunStatus::ALL[0].name(),
        RunStatus::ALL[1].name(),
        RunStatus::ALL[2].name(),
        RunStatus::ALL[3].name(),
        RunStatus::ALL[4].name(),
    ];

    pub fn name(&self) -> &'static str {
        match self {
            RunState::Pending => "pending",
            RunState::Interrupted => "interrupted",
            RunState::Unreadable(_) => "unreadable",
            RunState::Running(_) => "running",
            RunState::Ended(s, _) => s.name(),
        }
    }

    /// Whether the run ended with a record (done or not).
    pub fn ended(&self) -> Option<RunStatus> {
        match self {
            RunState::Ended(s, _) => Some(*s),
            _ => None,
        }
    }

    /// The reason of a run that ended without being done, or why its record is unreadable.
    pub fn reason(&self) -> Option<&str> {
        match self {
            RunState::Ended(_, r) => r.as_deref(),
            RunState::Unreadable(r) => Some(r),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_words_are_serdes_and_listed_once() {
        for s in RunStatus::ALL {
            let json = serde_json::to_value(s).unwrap();
            assert_eq!(json, serde_json::Value::String(s.name().into()));
            let back: RunStatus = serde_json::from_value(json).unwrap();
            assert_eq!(back, s);
            assert!(RunState::NAMES.contains(&s.name()));
            assert_eq!(RunState::Ended(s, None).name(), s.name());
        }
        let mut names = RunState::NAMES.to_vec();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), RunState::NAMES.len());
    }
}
