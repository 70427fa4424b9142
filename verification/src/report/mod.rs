//! Report infrastructure shared by every study: gates, the report of one study and its writer
//! (`reports/<study>/README.md`, `metrics.json`, PNG + SVG plots), and the index
//! `reports/README.md` over all studies.

#[macro_use]
mod canvas;
mod convergence;
mod heatmap;
mod particles;
mod plot;
mod self_convergence;
mod table;
mod template;
mod work_precision;
mod write;

pub use canvas::viridis;
pub use convergence::{order_of_differences, SelfConvergence, MAX_FINEST_ERROR, MIN_ORDER};
pub use heatmap::{Cell, ColumnGroup, HeatMap};
pub use particles::ParticlePlot;
pub use plot::{pressure_picture, Curve, LogLogPlot, Plot, Series, XyPlot};
pub use self_convergence::{rms_difference, self_convergence_series, self_convergence_table};
pub use table::{col, table_of, Column, Table};
pub use template::{fill, Template};
pub use work_precision::{WorkLine, WorkPrecisionPlot};
pub use write::{write_atomic, write_index, write_study, WHOLE_RUN};

use serde::Serialize;

/// A pass/fail criterion with its measured value and limit.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Gate {
    pub name: String,
    pub value: f64,
    pub limit: f64,
    /// `"<="` (value must not exceed the limit) or `">="`.
    pub comparison: &'static str,
    pub pass: bool,
}

impl Gate {
    /// Passes when `value ≤ limit` (a NaN value fails).
    pub fn at_most(name: impl Into<String>, value: f64, limit: f64) -> Self {
        Self {
            name: name.into(),
            value,
            limit,
            comparison: "<=",
            pass: value <= limit,
        }
    }

    /// Passes when `value ≥ limit` (a NaN value fails).
    pub fn at_least(name: impl Into<String>, value: f64, limit: f64) -> Self {
        Self {
            name: name.into(),
            value,
            limit,
            comparison: ">=",
            pass: value >= limit,
        }
    }
}

/// One line per failing gate: name, value, comparison and limit (empty when all pass).
pub fn failing_gates(gates: &[Gate]) -> Vec<String> {
    gates
        .iter()
        .filter(|g| !g.pass)
        .map(|g| {
            format!(
                "{}: {} (limit {} {})",
                g.name, g.value, g.comparison, g.limit
            )
        })
        .collect()
}

/// How much of a study to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Level {
    /// The resolutions `cargo test` runs: seconds.
    Quick,
    /// What `galsph report` runs: minutes on two cores.
    Default,
    /// `galsph report --full`: the heavier resolutions.
    Full,
}

impl Level {
    /// The level of the command line's `--quick` and `--full` flags (`--full` wins).
    pub fn from_flags(quick: bool, full: bool) -> Self {
        if full {
            Level::Full
        } else if quick {
            Level::Quick
        } else {
            Level::Default
        }
    }
}

/// Where a report collected from the records of a plan's tasks came from (`--collect DIR`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Collected {
    /// The plan directory.
    pub plan_dir: String,
    pub plan_hash: String,
    pub tasks: usize,
    /// The tasks without a record, left out (`--allow-missing`).
    pub missing: Vec<usize>,
    /// The largest wall time of one task (s), and their sum.
    pub longest_task_seconds: f64,
    pub task_seconds: f64,
    /// From the first task's start to the last one's end (s): the sweep's wall time.
    pub elapsed_seconds: f64,
}

impl Collected {
    /// One sentence for a report: where it was collected from, and what is missing.
    pub fn sentence(&self) -> String {
        let mut s = format!(
            "Collected from the records of {} tasks of the plan in `{}` (plan {}); the tasks \
             ran as separate processes, so each wall time depends on how many ran at once. The \
             longest task took {} s, all of them {} s, and the sweep {} s from its first task's \
             start to its last one's end.",
            self.tasks,
            self.plan_dir,
            &self.plan_hash[..self.plan_hash.len().min(12)],
            fmt_num(self.longest_task_seconds),
            fmt_num(self.task_seconds),
            fmt_num(self.elapsed_seconds)
        );
        if !self.missing.is_empty() {
            s += &format!(
                " **Partial collection** (`--allow-missing`): tasks {} have no record and are \
                 left out.",
                self.missing
                    .iter()
                    .map(|n| n.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        s
    }
}

/// Everything one study produced, ready to be written.
#[derive(Clone, Debug)]
pub struct StudyReport {
    pub name: &'static str,
    pub title: &'static str,
    /// One paragraph: what the study checks and how.
    pub summary: String,
    pub level: Level,
    pub parameters: serde_json::Value,
    pub gates: Vec<Gate>,
    /// Markdown sections after the gate table (tables, discussion); plots are appended.
    pub body: String,
    pub plots: Vec<Plot>,
    /// Machine-readable results beside the gates in metrics.json.
    pub results: serde_json::Value,
    /// Wall time of the study (s), for the reader; never asserted.
    pub wall_seconds: f64,
}

impl StudyReport {
    /// True when the study has gates and every one passes (a study that judges nothing does
    /// not pass).
    pub fn passed(&self) -> bool {
        !self.gates.is_empty() && self.gates.iter().all(|g| g.pass)
    }
}

/// Gate name → pass, for snapshot tests: verdicts should not move without a reason, whereas
/// the values behind them are asserted against bounds.
pub fn verdicts(gates: &[Gate]) -> std::collections::BTreeMap<String, bool> {
    gates.iter().map(|g| (g.name.clone(), g.pass)).collect()
}

/// Formats a number for a table: 3 significant digits, scientific outside [1e-3, 1e4).
pub fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e4).contains(&a) {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.2e}")
    }
}

/// The largest of `values`; NaN if any is NaN (a failed run must not pass a gate by being left
/// out) and NaN for none (a gate over no values judged nothing, and must not pass).
pub fn worst(values: impl IntoIterator<Item = f64>) -> f64 {
    values
        .into_iter()
        .fold(None, |a: Option<f64>, b| {
            Some(match a {
                Some(a) if a.is_nan() || b.is_nan() => f64::NAN,
                Some(a) => a.max(b),
                None => b,
            })
        })
        .unwrap_or(f64::NAN)
}

/// The least of `values`; NaN if any is NaN, and for none.
pub fn least(values: impl IntoIterator<Item = f64>) -> f64 {
    -worst(values.into_iter().map(|v| -v))
}

/// Rounds to `sig` significant digits, for snapshot summaries.
pub fn round_sig(x: f64, sig: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(sig - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// How many of the (dx, error) pairs [`fit_order`] uses: those with a finite, positive error.
/// A table whose fit used fewer points than it was given says so ([`fit_note`]).
pub fn fit_points(err: &[f64]) -> usize {
    err.iter().filter(|e| **e > 0.0 && e.is_finite()).count()
}

/// "" when a fit used all `given` points, otherwise " (k of n points)".
pub fn fit_note(used: usize, given: usize) -> String {
    if used < given {
        format!(" ({used} of {given} points)")
    } else {
        String::new()
    }
}

/// The least-squares slope of y against x over `pts` (NaN for fewer than two points or no
/// spread in x).
pub fn slope(pts: &[(f64, f64)]) -> f64 {
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if pts.len() < 2 {
        f64::NAN
    } else {
        sxy / sxx
    }
}

/// Least-squares fit of log(error) against log(dx): returns (order, intercept, r²). Errors that
/// are not finite and positive are left out; [`fit_points`] counts the rest.
pub fn fit_order(dx: &[f64], err: &[f64]) -> (f64, f64, f64) {
    let pts: Vec<(f64, f64)> = dx
        .iter()
        .zip(err)
        .filter(|(_, e)| **e > 0.0 && e.is_finite())
        .map(|(d, e)| (d.ln(), e.ln()))
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let slope = sxy / sxx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    (slope, my - slope * mx, r2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_a_power_law() {
        let dx = [0.1, 0.05, 0.025, 0.0125];
        let err: Vec<f64> = dx.iter().map(|d: &f64| 3.0 * d.powf(1.7)).collect();
        let (order, c, r2) = fit_order(&dx, &err);
        assert!((order - 1.7).abs() < 1e-12);
        assert!((c - 3f64.ln()).abs() < 1e-12);
        assert!((r2 - 1.0).abs() < 1e-12);
    }

    /// A NaN anywhere in a fold, first, inside or last, makes it NaN, and so does an empty
    /// fold: a gate over them fails.
    #[test]
    fn folds_are_nan_safe_and_empty_folds_fail() {
        for values in [
            vec![f64::NAN, 1.0, 2.0],
            vec![1.0, f64::NAN, 2.0],
            vec![1.0, 2.0, f64::NAN],
        ] {
            assert!(worst(values.clone()).is_nan(), "{values:?}");
            assert!(least(values.clone()).is_nan(), "{values:?}");
        }
        assert!(worst([]).is_nan() && least([]).is_nan());
        assert!(!Gate::at_most("over no runs", worst([]), 1.0).pass);
        assert!(!Gate::at_least("over no runs", least([]), 1.0).pass);
        assert_eq!(
            (worst([3.0, -1.0, 2.0]), least([3.0, -1.0, 2.0])),
            (3.0, -1.0)
        );
        assert_eq!(worst([-5.0]), -5.0);
    }

    #[test]
    fn gates_fail_on_nan() {
        assert!(!Gate::at_most("x", f64::NAN, 1.0).pass);
        assert!(!Gate::at_least("x", f64::NAN, 1.0).pass);
        assert!(Gate::at_least("x", 2.0, 1.0).pass);
    }

    #[test]
    fn fits_say_how_many_points_they_used() {
        let err = [1e-2, f64::NAN, 2.5e-3, 0.0];
        assert_eq!(fit_points(&err), 2);
        assert_eq!(fit_note(2, 4), " (2 of 4 points)");
        assert_eq!(fit_note(4, 4), "");
    }

    #[test]
    fn number_formatting() {
        assert_eq!(fmt_num(0.012345), "0.0123");
        assert_eq!(fmt_num(1.0e-13), "1.00e-13");
        assert_eq!(fmt_num(2.0), "2.00");
        assert_eq!(round_sig(0.0123456, 3), 0.0123);
    }
}
