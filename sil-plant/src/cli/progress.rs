//! Progress of long analyses on standard error: silent for the first second, then at most one
//! line a second, and a closing line with the elapsed time if anything was shown.

use std::io::Write;
use std::time::{Duration, Instant};

/// Time before the first report and between reports.
pub const REPORT_INTERVAL: Duration = Duration::from_secs(1);

/// A throttled progress reporter for one analysis.
pub struct Progress {
    label: &'static str,
    start: Instant,
    last: Option<Instant>,
}

impl Progress {
    /// Starts the clock of the analysis `label` (e.g. `"flutter"`).
    pub fn new(label: &'static str) -> Self {
        Self {
            label,
            start: Instant::now(),
            last: None,
        }
    }

    /// Reports `line` if the analysis has run for [`REPORT_INTERVAL`] and the previous report is
    /// as old; a failed write to standard error is ignored (progress is not output).
    pub fn report(&mut self, line: impl FnOnce() -> String) {
        let now = Instant::now();
        let due = match self.last {
            None => now - self.start >= REPORT_INTERVAL,
            Some(t) => now - t >= REPORT_INTERVAL,
        };
        if due {
            self.last = Some(now);
            let elapsed = (now - self.start).as_secs_f64();
            let _ = writeln!(
                std::io::stderr(),
                "{}: {} ({elapsed:.0} s)",
                self.label,
                line()
            );
        }
    }

    /// Reports `line` now if a report was shown before or one is due: the start of a stage
    /// that itself reports nothing (a long eigen-decomposition).
    pub fn milestone(&mut self, line: impl FnOnce() -> String) {
        if self.last.is_some() {
            self.last = Some(Instant::now() - REPORT_INTERVAL);
        }
        self.report(line);
    }

    /// Closing line, only if a report was shown.
    pub fn finish(&self) {
        if self.last.is_some() {
            let _ = writeln!(
                std::io::stderr(),
                "{}: done in {:.1} s",
                self.label,
                self.start.elapsed().as_secs_f64()
            );
        }
    }
}
