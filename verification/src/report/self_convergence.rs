//! Self-convergence tables and plots, shared by the studies without an exact solution: for
//! each quantity ([`SelfConvergence`]) the RMS difference between successive resolutions, the
//! observed order of the finest three and the Richardson estimate of the finest run's error,
//! as a table and as log-log series against dx over the length that sets the resolution.

use super::convergence::{SelfConvergence, MAX_FINEST_ERROR, MIN_ORDER};
use super::{fmt_num, Series, Table};
use std::iter::once;

/// The RMS over the outputs where both are finite of `a − reference` (NaN where there is
/// none): a run's difference to another, whose outputs are at the same times (the longer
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

fn cell(x: f64) -> String {
    if x.is_finite() {
        fmt_num(x)
    } else if x == f64::INFINITY {
        "∞".into()
    } else {
        "—".into()
    }
}

/// The markdown table (a row per pair of successive resolutions, then the observed order and
/// the finest run's estimated error) and the note on what they mean; `resolution` names the
/// resolution (e.g. "D/dx").
pub fn self_convergence_table(resolution: &str, quantities: &[SelfConvergence]) -> String {
    let mut t = Table::new(
        once(resolution.to_string())
            .chain(quantities.iter().map(|q| q.name.to_string()))
            .collect::<Vec<_>>(),
    );
    if let Some(first) = quantities.first() {
        for (k, w) in first.resolutions.windows(2).enumerate() {
            t.row(
                once(format!("{} → {}", fmt_num(w[0]), fmt_num(w[1])))
                    .chain(quantities.iter().map(|q| cell(q.successive[k]))),
            );
        }
        t.row(
            once("RMS of the finest run".to_string())
                .chain(quantities.iter().map(|q| cell(q.magnitude))),
        );
        t.row(
            once("observed order (finest three)".to_string())
                .chain(quantities.iter().map(|q| cell(q.order()))),
        );
        t.row(
            once("finest run's error (Richardson) / RMS".to_string())
                .chain(quantities.iter().map(|q| cell(q.finest_error()))),
        );
    }
    t.to_markdown()
        + &format!(
            "\nEach row above the last three is the RMS over the outputs of the difference \
             between two successive resolutions. The observed order p solves (h₁ᵖ − h₂ᵖ) / \
             (h₂ᵖ − h₃ᵖ) = d₁₂ / d₂₃ for the finest three; a quantity converges when p ≥ \
             {MIN_ORDER}, and the finest run serves as the reference when its Richardson error \
             d₂₃ / ((h₂/h₃)ᵖ − 1) is at most {MAX_FINEST_ERROR} of the quantity. A quantity that \
             drifts by equal steps has p ≈ 0 and fails both.\n"
        )
}

/// The successive differences as log-log series against dx/L of the finer run of each pair,
/// each with its fitted order.
pub fn self_convergence_series(quantities: &[SelfConvergence]) -> Vec<Series> {
    quantities
        .iter()
        .map(|q| {
            let pts: Vec<(f64, f64)> = q.resolutions[1..]
                .iter()
                .zip(&q.successive)
                .map(|(n, d)| (1.0 / n, *d))
                .collect();
            let (dx, e): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            let (order, c, _) = super::fit_order(&dx, &e);
            Series {
                label: q.name.into(),
                points: pts,
                fit: order.is_finite().then_some((order, c)),
            }
        })
        .collect()
}
