//! How a protocol's run ended: done, ended by a monitor or a budget, or stopped. Its own module
//! so that the watch (watch.rs) and the protocols (inflation.rs, drying.rs) both use it without
//! importing each other.

use serde::Serialize;

#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Status {
    Done,
    /// A monitor saw the run go wrong (monitors.rs).
    Unstable {
        monitor: String,
        detail: String,
        step: u64,
        t_s: f64,
        /// The state it happened in (0: the inflation to fresh).
        state: usize,
    },
    /// A state used up its step or wall-clock budget (`state-step-budget`, `state-wall-budget`).
    BudgetExceeded {
        /// `steps` or `wall_clock`.
        budget: String,
        detail: String,
        step: u64,
        t_s: f64,
        state: usize,
    },
    /// The observer asked to stop (an interrupt).
    Stopped {
        reason: String,
        step: u64,
        t_s: f64,
    },
}
