//! Whether a quantity without an exact solution converges, from three or more resolutions:
//! the observed order of the successive differences and the Richardson estimate of the finest
//! run's error (Roache, *Verification and Validation in Computational Science and
//! Engineering*, 1998, §5.4; Celik et al., J. Fluids Eng. 130, 078001, 2008).
//!
//! With spacings h₁ > h₂ > h₃ and q(h) = q* + C hᵖ, the successive differences satisfy
//! (q₁ − q₂)/(q₂ − q₃) = (h₁ᵖ − h₂ᵖ)/(h₂ᵖ − h₃ᵖ), which fixes p, and q₃ − q* = (q₂ − q₃) /
//! ((h₂/h₃)ᵖ − 1). A quantity that drifts by nearly equal steps gives p ≈ 0 and an estimated
//! error far larger than the last step: unlike the ratio of differences to the finest run,
//! both see it. For series over time the differences are RMS over the outputs.

use super::{rms_difference, Gate};
use serde::Serialize;

/// The least observed order that counts as converging: at p = 0.5 halving dx shrinks the
/// difference by 30 %, below it the three runs cannot be told apart from a steady drift.
pub const MIN_ORDER: f64 = 0.5;

/// The largest Richardson estimate of the finest run's error, over the RMS of the quantity,
/// for the finest run to serve as the study's reference: the coarser runs' differences to it
/// are read as their errors, so its own error must be an order below the quantity.
pub const MAX_FINEST_ERROR: f64 = 0.1;

/// One quantity's self-convergence over a resolution series.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SelfConvergence {
    pub name: &'static str,
    /// The resolutions (L/dx), coarsest first.
    pub resolutions: Vec<f64>,
    /// RMS over the outputs of the difference between each run and the next finer one, over
    /// the quantity's scale (NaN where either run did not complete).
    pub successive: Vec<f64>,
    /// RMS over the outputs of the finest run's quantity, over the same scale.
    pub magnitude: f64,
}

impl SelfConvergence {
    /// From each run's series (coarsest first; `None` for a run that did not complete), each
    /// divided by `scale`.
    pub fn new(
        name: &'static str,
        resolutions: Vec<f64>,
        series: &[Option<Vec<f64>>],
        scale: f64,
    ) -> Self {
        let successive = series
            .windows(2)
            .map(|w| match (&w[0], &w[1]) {
                (Some(a), Some(b)) => rms_difference(a, b) / scale,
                _ => f64::NAN,
            })
            .collect();
        let magnitude = match series.last() {
            Some(Some(fine)) => {
                let zero = vec![0.0; fine.len()];
                rms_difference(fine, &zero) / scale
            }
            _ => f64::NAN,
        };
        Self {
            name,
            resolutions,
            successive,
            magnitude,
        }
    }

    /// The observed order of the finest three runs (NaN with fewer, or a NaN difference).
    pub fn order(&self) -> f64 {
        let n = self.resolutions.len();
        if n < 3 {
            return f64::NAN;
        }
        let h = |k: usize| 1.0 / self.resolutions[k];
        order_of_differences(
            [h(n - 3), h(n - 2), h(n - 1)],
            self.successive[n - 3],
            self.successive[n - 2],
        )
    }

    /// The Richardson estimate of the finest run's error over the magnitude: ∞ for an order
    /// ≤ 0 (no limit in sight), NaN where the order is.
    pub fn finest_error(&self) -> f64 {
        let n = self.resolutions.len();
        let p = self.order();
        if p.is_nan() {
            return f64::NAN;
        }
        if p <= 0.0 {
            return f64::INFINITY;
        }
        let r = self.resolutions[n - 1] / self.resolutions[n - 2];
        self.successive[n - 2] / (r.powf(p) - 1.0) / self.magnitude
    }

    /// Whether both gates pass: order ≥ [`MIN_ORDER`], finest error ≤ [`MAX_FINEST_ERROR`].
    pub fn converges(&self) -> bool {
        self.order() >= MIN_ORDER && self.finest_error() <= MAX_FINEST_ERROR
    }

    /// The two gates: order ≥ [`MIN_ORDER`], finest error ≤ [`MAX_FINEST_ERROR`].
    pub fn gates(&self, resolution: &str) -> [Gate; 2] {
        let n = self.resolutions.len();
        let finest = |k: usize| {
            self.resolutions[n.saturating_sub(k)..]
                .iter()
                .map(|r| format!("{r}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        [
            Gate::at_least(
                format!(
                    "{} converges: observed order of the successive differences, {resolution} = {}",
                    self.name,
                    finest(3)
                ),
                self.order(),
                MIN_ORDER,
            ),
            Gate::at_most(
                format!(
                    "{}: Richardson estimate of the {resolution} = {} run's error / RMS of the \
                     quantity",
                    self.name,
                    finest(1)
                ),
                self.finest_error(),
                MAX_FINEST_ERROR,
            ),
        ]
    }
}

/// The order p with (h₁ᵖ − h₂ᵖ)/(h₂ᵖ − h₃ᵖ) = d₁₂/d₂₃ for h₁ > h₂ > h₃ > 0 (NaN for a
/// difference that is not finite and positive). The ratio grows with p, so bisection over
/// [−10, 10] finds it; orders beyond are clamped there.
pub fn order_of_differences(h: [f64; 3], d12: f64, d23: f64) -> f64 {
    if !(d12.is_finite() && d23.is_finite()) || d12 <= 0.0 || d23 <= 0.0 {
        return f64::NAN;
    }
    let target = (d12 / d23).ln();
    // ln of the ratio at p, (h₂/h₃)ᵖ (e^{pa} − 1)/(e^{pb} − 1) with a = ln(h₁/h₂) and
    // b = ln(h₂/h₃), through expm1 so that it holds its digits near p = 0, where it is a/b
    let (a, b) = ((h[0] / h[1]).ln(), (h[1] / h[2]).ln());
    let ratio = |p: f64| {
        if p == 0.0 {
            (a / b).ln()
        } else {
            p * b + ((p * a).exp_m1() / (p * b).exp_m1()).ln()
        }
    };
    let (mut lo, mut hi) = (-10.0, 10.0);
    if target <= ratio(lo) {
        return lo;
    }
    if target >= ratio(hi) {
        return hi;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// q(h) = q* + C hᵖ sampled at three outputs, at resolutions `n`.
    fn series(n: &[f64], p: f64) -> Vec<Option<Vec<f64>>> {
        n.iter()
            .map(|&n| {
                Some(
                    (1..=3)
                        .map(|t| 1.0 + 0.2 * t as f64 * (1.0 / n).powf(p))
                        .collect(),
                )
            })
            .collect()
    }

    #[test]
    fn recovers_the_order_and_the_error_of_a_power_law() {
        for (n, p) in [
            (vec![12.5, 25.0, 50.0], 2.0),
            (vec![8.0, 14.0, 28.0], 1.3),
            (vec![10.0, 20.0, 40.0, 80.0], 0.8),
        ] {
            let s = SelfConvergence::new("q", n.clone(), &series(&n, p), 1.0);
            let tol = 1e3 * f64::EPSILON;
            assert!((s.order() - p).abs() < tol * p, "{n:?}: {}", s.order());
            // the exact error of the finest run: RMS over t of 0.2 t h₃ᵖ, over RMS of q
            let h3 = 1.0 / n.last().unwrap();
            let exact = 0.2 * (14.0f64 / 3.0).sqrt() * h3.powf(p) / s.magnitude;
            assert!((s.finest_error() / exact - 1.0).abs() < tol, "{n:?}");
            assert!(
                s.gates("L/dx").iter().all(|g| g.pass) && s.converges(),
                "{n:?}"
            );
        }
    }

    /// The drop impact's crown height at the end on main (#48): 0.0424, 0.0582, 0.0726 m at
    /// D/dx = 12.5, 25, 50 gave a ratio of differences to the finest of 0.465, which passed
    /// a limit of 1; its observed order is 0.13 and both gates fail.
    #[test]
    fn a_steady_drift_fails_both_gates() {
        let q = [0.0424, 0.0582, 0.0726].map(|v| Some(vec![v]));
        let s = SelfConvergence::new("crown height", vec![12.5, 25.0, 50.0], &q, 1.0);
        let closed_form = ((0.0582f64 - 0.0424) / (0.0726 - 0.0582)).log2();
        assert!((s.order() - closed_form).abs() < 1e-9 && s.order() < 0.14);
        assert!(s.finest_error() > 1.0, "{}", s.finest_error());
        assert!(s.gates("D/dx").iter().all(|g| !g.pass) && !s.converges());
        // a quantity that moves away with refinement: negative order, unbounded error
        let q = [1.0, 1.1, 1.3].map(|v| Some(vec![v]));
        let s = SelfConvergence::new("q", vec![10.0, 20.0, 40.0], &q, 1.0);
        assert!(s.order() < 0.0 && s.finest_error() == f64::INFINITY);
    }

    #[test]
    fn a_failed_run_or_too_few_resolutions_fails() {
        let mut q = series(&[10.0, 20.0, 40.0], 2.0);
        q[1] = None;
        let s = SelfConvergence::new("q", vec![10.0, 20.0, 40.0], &q, 1.0);
        assert!(s.order().is_nan() && s.gates("L/dx").iter().all(|g| !g.pass));
        let s = SelfConvergence::new("q", vec![10.0, 20.0], &q[..2], 1.0);
        assert!(s.order().is_nan() && s.finest_error().is_nan());
        // identical runs: 0/0, no order
        let q = [1.0, 1.0, 1.0].map(|v| Some(vec![v]));
        let s = SelfConvergence::new("q", vec![10.0, 20.0, 40.0], &q, 1.0);
        assert!(s.gates("L/dx").iter().all(|g| !g.pass));
    }

    #[test]
    fn the_order_solves_the_ratio_for_unequal_refinements() {
        let h = [1.0 / 8.0, 1.0 / 14.0, 1.0 / 28.0];
        for p in [-1.5, 0.0, 0.3, 1.0, 2.7] {
            let d = |a: f64, b: f64| {
                if p == 0.0 {
                    (a / b).ln()
                } else {
                    a.powf(p) - b.powf(p)
                }
            };
            let got = order_of_differences(h, d(h[0], h[1]).abs(), d(h[1], h[2]).abs());
            assert!((got - p).abs() < 1e-9, "{p}: {got}");
        }
    }
}
