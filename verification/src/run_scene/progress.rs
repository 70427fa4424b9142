//! The progress of `galsph run`: a bar on a terminal, else a line every 10 % or 30 s (for logs
//! and batch jobs).

use galsph::simulation::Simulation;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

pub(super) struct ProgressLine {
    end: f64,
    start: Instant,
    bar: Option<ProgressBar>,
    last_line: Instant,
    last_percent: u64,
}

impl ProgressLine {
    /// Progress towards `end` (s) of a run that started at `start`.
    pub fn new(end: f64, start: Instant) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(1000);
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:40} {percent:>3}% t = {msg} [{elapsed_precise} < {eta_precise}]",
                )
                .expect("progress template"),
            );
            bar
        });
        Self {
            end,
            start,
            bar,
            last_line: Instant::now(),
            last_percent: 0,
        }
    }

    /// After each step.
    pub fn update(&mut self, s: &Simulation) {
        let frac = (s.time / self.end).clamp(0.0, 1.0);
        if let Some(bar) = &self.bar {
            if s.steps.is_multiple_of(10) {
                bar.set_position((frac * 1000.0) as u64);
                bar.set_message(format!("{:.4e} s, step {}", s.time, s.steps));
            }
            return;
        }
        let percent = (frac * 100.0) as u64;
        if percent >= self.last_percent + 10 || self.last_line.elapsed().as_secs() >= 30 {
            eprintln!(
                "galsph: t = {:.4e} s ({percent}%), step {}, dt = {:.3e} s, {:.0} s elapsed",
                s.time,
                s.steps,
                s.dt_prev,
                self.start.elapsed().as_secs_f64()
            );
            self.last_percent = percent - percent % 10;
            self.last_line = Instant::now();
        }
    }

    /// Clears the bar at the end of the run.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
