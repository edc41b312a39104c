//! Wall time per phase of real steps (`harness bench ... --profile`): the phases of
//! `System::step` and every force term, accumulated while the system runs. Off by default, and
//! then a step pays one branch per phase.

use std::time::Instant;

#[derive(Clone, Debug)]
pub struct Profile {
    last: Instant,
    /// (phase, seconds) in the order phases first ran.
    pub phases: Vec<(&'static str, f64)>,
}

impl Default for Profile {
    fn default() -> Self {
        Profile {
            last: Instant::now(),
            phases: Vec::new(),
        }
    }
}

impl Profile {
    /// Starts timing from now (the time since the last mark is dropped).
    pub fn start(&mut self) {
        self.last = Instant::now();
    }

    /// Charges the time since the last mark to `phase`.
    pub fn mark(&mut self, phase: &'static str) {
        let now = Instant::now();
        let dt = (now - self.last).as_secs_f64();
        self.last = now;
        match self.phases.iter_mut().find(|(p, _)| *p == phase) {
            Some((_, t)) => *t += dt,
            None => self.phases.push((phase, dt)),
        }
    }
}
