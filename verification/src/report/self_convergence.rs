//! Self-convergence against the finest run, shared by the studies without an exact solution:
//! for each metric, (resolution, difference to the finest) of every coarser run, as a table
//! with the observed orders and as log-log series against dx over the length that sets the
//! resolution.

use super::{fit_order, fmt_num, Series, Table};
use std::iter::once;

/// The RMS over the outputs where both are finite of `a − reference` (NaN where there is
/// none): a run's difference to the finest, whose outputs are at the same times (the longer
/// series' extra outputs are left out).
pub fn rms_difference(a: &[f64], reference: &[f64]) -> f64 {
    let d: Vec<f64> = a
        .iter()
        .zip(reference)
        .map(|(x, r)| x - r)
        .filter(|d| d.is_finite())
        .collect();
    if d.is_empty() {
        return f64::NAN;
    }
    (d.iter().map(|d| d * d).sum::<f64>() / d.len() as f64).sqrt()
}

/// Per metric: its name and (resolution, difference to the finest run) of every coarser run.
pub type Differences = Vec<(&'static str, Vec<(f64, f64)>)>;

fn cell(x: f64) -> String {
    if x.is_finite() {
        fmt_num(x)
    } else {
        "—".into()
    }
}

/// The markdown table (a row per coarser resolution, then the observed orders) and the note on
/// what the order means; `resolution` heads the first column (e.g. "D/dx").
pub fn self_convergence_table(resolution: &str, diffs: &Differences) -> String {
    let mut t = Table::new(
        once(resolution.to_string())
            .chain(diffs.iter().map(|(n, _)| n.to_string()))
            .collect::<Vec<_>>(),
    );
    if let Some((_, first)) = diffs.first() {
        for (k, &(n, _)) in first.iter().enumerate() {
            t.row(once(fmt_num(n)).chain(diffs.iter().map(|(_, p)| cell(p[k].1))));
        }
        t.row(
            once("observed order".to_string()).chain(diffs.iter().map(|(_, p)| {
                let (dx, e): (Vec<f64>, Vec<f64>) = p.iter().map(|q| (1.0 / q.0, q.1)).unzip();
                cell(fit_order(&dx, &e).0)
            })),
        );
    }
    t.to_markdown()
        + "\nWith only the finest as the reference, the observed order is that of the difference \
           between runs, and two coarser resolutions give one slope.\n"
}

/// The differences as log-log series against 1/resolution, each with its fitted order.
pub fn self_convergence_series(diffs: Differences) -> Vec<Series> {
    diffs
        .into_iter()
        .map(|(name, p)| {
            let pts: Vec<(f64, f64)> = p.iter().map(|q| (1.0 / q.0, q.1)).collect();
            let (dx, e): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            let (order, c, _) = fit_order(&dx, &e);
            Series {
                label: name.into(),
                points: pts,
                fit: order.is_finite().then_some((order, c)),
            }
        })
        .collect()
}
