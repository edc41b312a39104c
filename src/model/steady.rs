//! Steady-state test (docs/model.md 2.15, amended by 0.6 item 8): over a sliding window (2 us by
//! default) the relative drift of the enclosed volume and of the wall's radius of gyration must
//! both stay below a bound per microsecond (least-squares slope over the window), and, while water
//! still crosses the wall, the window-mean pressure must be within a tolerance of the osmotic
//! pressure. A kinetic-energy test is not used: particle jitter sets a floor it never passes.

use std::collections::VecDeque;

#[derive(Clone, Copy, Debug)]
pub struct WindowSample {
    pub t: f64,
    pub volume: f64,
    pub rg: f64,
    pub pressure: f64,
}

#[derive(Clone, Debug)]
pub struct SteadyTest {
    pub window: f64,
    /// Largest relative drift per microsecond.
    pub drift_per_us: f64,
    pub pressure_tol: f64,
    samples: VecDeque<WindowSample>,
}

impl SteadyTest {
    pub fn new(window: f64, drift_per_us: f64, pressure_tol: f64) -> SteadyTest {
        SteadyTest {
            window,
            drift_per_us,
            pressure_tol,
            samples: VecDeque::new(),
        }
    }

    /// A test whose window holds `samples` (a checkpoint's: the samples it held then).
    pub fn with_samples(
        window: f64,
        drift_per_us: f64,
        pressure_tol: f64,
        samples: Vec<WindowSample>,
    ) -> SteadyTest {
        SteadyTest {
            samples: samples.into(),
            ..SteadyTest::new(window, drift_per_us, pressure_tol)
        }
    }

    /// The samples of the window, oldest first.
    pub fn samples(&self) -> &VecDeque<WindowSample> {
        &self.samples
    }

    pub fn clear(&mut self) {
        self.samples.clear();
    }

    /// Adds a sample and drops the oldest ones no longer needed: the window keeps the newest
    /// sample at least `window` older than `s`, so that it spans the whole window whatever the
    /// sampling interval. (Dropping every sample older than `window` left a span one interval
    /// short of it whenever the window is not a whole number of intervals, e.g. 75 ns at
    /// dt = 3 ns, and `full` never held: no state of such a run could become steady.) When the
    /// window is a whole number of intervals, as at the default 4 ns x 25, this keeps exactly
    /// the samples within the window, as before.
    pub fn push(&mut self, s: WindowSample) {
        self.samples.push_back(s);
        while self
            .samples
            .get(1)
            .is_some_and(|g| s.t - g.t >= self.window * (1.0 - 1e-9))
        {
            self.samples.pop_front();
        }
    }

    /// Whether the window is full (spans the whole window length).
    pub fn full(&self) -> bool {
        match (self.samples.front(), self.samples.back()) {
            (Some(a), Some(b)) => {
                b.t - a.t >= self.window * (1.0 - 1e-6) && self.samples.len() >= 5
            }
            _ => false,
        }
    }

    /// Relative drift per microsecond of a quantity over the window (least-squares slope / mean).
    fn drift(&self, get: impl Fn(&WindowSample) -> f64) -> f64 {
        let n = self.samples.len() as f64;
        let tm = self.samples.iter().map(|s| s.t).sum::<f64>() / n;
        let ym = self.samples.iter().map(&get).sum::<f64>() / n;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for s in &self.samples {
            sxy += (s.t - tm) * (get(s) - ym);
            sxx += (s.t - tm) * (s.t - tm);
        }
        if sxx == 0.0 || ym == 0.0 {
            return f64::INFINITY;
        }
        (sxy / sxx / ym).abs() * 1e-6
    }

    pub fn volume_drift(&self) -> f64 {
        self.drift(|s| s.volume)
    }
    pub fn rg_drift(&self) -> f64 {
        self.drift(|s| s.rg)
    }
    pub fn mean_pressure(&self) -> f64 {
        self.samples.iter().map(|s| s.pressure).sum::<f64>() / self.samples.len().max(1) as f64
    }

    /// The test; `osmotic` is Some(pi) while the flux is on.
    pub fn steady(&self, osmotic: Option<f64>) -> bool {
        if !self.full() {
            return false;
        }
        let geometry =
            self.volume_drift() < self.drift_per_us && self.rg_drift() < self.drift_per_us;
        let pressure = osmotic
            .is_none_or(|pi| (self.mean_pressure() - pi).abs() <= self.pressure_tol * pi.abs());
        geometry && pressure
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fill(test: &mut SteadyTest, f: impl Fn(f64) -> (f64, f64)) {
        for i in 0..=40 {
            let t = i as f64 * 0.1e-6;
            let (v, p) = f(t);
            test.push(WindowSample {
                t,
                volume: v,
                rg: 1.0,
                pressure: p,
            });
        }
    }

    #[test]
    fn a_constant_signal_is_steady_and_a_drifting_one_is_not() {
        let mut s = SteadyTest::new(2e-6, 1e-4, 5e-3);
        fill(&mut s, |_| (1.0, 2e5));
        assert!(s.full());
        assert!(s.steady(Some(2e5)));
        assert!(
            !s.steady(Some(2.2e5)),
            "pressure 10 % off the osmotic pressure"
        );
        let mut d = SteadyTest::new(2e-6, 1e-4, 5e-3);
        // 2e-4 per us relative drift
        fill(&mut d, |t| (1.0 + 2e-4 * t * 1e6, 2e5));
        assert!(
            (d.volume_drift() - 2e-4).abs() < 2e-5,
            "{}",
            d.volume_drift()
        );
        assert!(!d.steady(None));
    }

    #[test]
    fn the_window_slides() {
        let mut s = SteadyTest::new(1e-6, 1e-4, 5e-3);
        fill(&mut s, |t| {
            (if t < 2e-6 { 1.0 + t * 1e6 } else { 3.0 }, 0.0)
        });
        assert!(s.steady(None), "the early ramp has left the window");
    }

    #[test]
    fn a_window_that_is_not_a_whole_number_of_sampling_intervals_fills() {
        // 75 ns samples (dt = 3 ns, every 25 steps) in a 2 us window: 26.7 intervals
        let mut s = SteadyTest::new(2e-6, 1e-4, 5e-3);
        let mut spans = Vec::new();
        for i in 0..=100 {
            s.push(WindowSample {
                t: i as f64 * 75e-9,
                volume: 1.0,
                rg: 1.0,
                pressure: 2e5,
            });
            let span = s.samples.back().unwrap().t - s.samples.front().unwrap().t;
            spans.push(span);
        }
        assert!(s.full() && s.steady(Some(2e5)));
        // once full, the window spans at least 2 us and less than 2 us + one interval
        for span in &spans[27..] {
            assert!(*span >= 2e-6 && *span < 2e-6 + 75e-9, "{span}");
        }
        // at 100 ns samples it holds exactly the 21 samples 0..2 us back
        let mut d = SteadyTest::new(2e-6, 1e-4, 5e-3);
        for i in 0..=60 {
            d.push(WindowSample {
                t: i as f64 * 1e-7,
                volume: 1.0,
                rg: 1.0,
                pressure: 0.0,
            });
        }
        assert_eq!(d.samples.len(), 21);
    }
}
