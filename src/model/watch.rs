//! What ends a run early, checked once a step inside a state's loop (the inflation to fresh, or
//! one dryness state): the stability monitors of monitors.rs at their cadences (the cheap ones
//! every `monitor-every` steps, the self-intersection search every `self-intersection-every`),
//! then the state's budgets of steps and wall-clock time. The first that fires becomes the run's
//! status, naming the monitor or budget, the step, the simulated time and the state.

use crate::model::monitors::{self, Instability, Thresholds};
use crate::model::status::Status;
use crate::model::system::System;
use std::time::Instant;

pub struct Watch<'a> {
    th: &'a Thresholds,
    /// State index (0: the inflation to fresh) and, for a dryness state, its target X/X0.
    state: usize,
    x_target: Option<f64>,
    clock: Instant,
}

impl<'a> Watch<'a> {
    /// Starts watching a state now (its wall-clock budget counts from here).
    pub fn start(th: &'a Thresholds, state: usize, x_target: Option<f64>) -> Watch<'a> {
        Watch {
            th,
            state,
            x_target,
            clock: Instant::now(),
        }
    }

    /// Watches a state that has already run `elapsed` seconds of wall-clock time (a run resumed
    /// inside it: its budget counts on from there).
    pub fn resume(
        th: &'a Thresholds,
        state: usize,
        x_target: Option<f64>,
        elapsed: f64,
    ) -> Watch<'a> {
        let mut w = Watch::start(th, state, x_target);
        let back = std::time::Duration::try_from_secs_f64(elapsed).unwrap_or_default();
        w.clock = w.clock.checked_sub(back).unwrap_or(w.clock);
        w
    }

    /// Wall-clock time since the state started [s].
    pub fn elapsed(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    fn where_(&self) -> String {
        match self.x_target {
            Some(x) => format!("dryness state {}, X/X0 {x}", self.state),
            None => "inflation to fresh".into(),
        }
    }

    /// The status that ends the run, if something says it must; `steps_done` counts the state's
    /// steps so far.
    pub fn check(&self, sys: &System, steps_done: u64) -> Option<Status> {
        let th = self.th;
        let (s, topo) = (&sys.state, &sys.topo);
        let every = |n: usize| steps_done.is_multiple_of(n as u64);
        let bad = if every(th.monitor_every) {
            monitors::check(s, topo, &sys.nb, th)
                .or_else(|| monitors::flux_oscillation(&sys.flux, th.flux_flips_max))
        } else {
            None
        };
        let bad = bad.or_else(|| {
            every(th.self_intersection_every)
                .then(|| monitors::self_intersection(s, topo, th.self_intersection_max))
                .flatten()
        });
        if let Some(Instability { monitor, detail }) = bad {
            return Some(Status::Unstable {
                monitor: monitor.to_string(),
                detail: format!("{detail} ({})", self.where_()),
                step: s.step,
                t_s: s.t,
                state: self.state,
            });
        }
        let over = |budget: &str, detail: String| Status::BudgetExceeded {
            budget: budget.into(),
            detail: format!("{detail} ({})", self.where_()),
            step: s.step,
            t_s: s.t,
            state: self.state,
        };
        if th.state_step_budget > 0 && steps_done >= th.state_step_budget {
            return Some(over(
                "steps",
                format!(
                    "the state's budget of {} steps is used up",
                    th.state_step_budget
                ),
            ));
        }
        if th.state_wall_budget_s > 0.0 && every(th.monitor_every) {
            let used = self.clock.elapsed().as_secs_f64();
            if used > th.state_wall_budget_s {
                return Some(over(
                    "wall_clock",
                    format!(
                        "{used:.3} s of wall-clock time, past the state's budget of {} s",
                        th.state_wall_budget_s
                    ),
                ));
            }
        }
        None
    }
}
