//! What a comparison's points say: the Pareto front of error against wall time, the cheapest
//! point under each error target, each variant's observed order, and the weakly compressible
//! model's share of the error at the finest resolution (from the runs at 2× and 4× c₀).

use crate::report::{fit_order, fit_points};
use crate::trial::Trial;
use serde::Serialize;

/// One run of a comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// Index into the plan's variants.
    pub variant: usize,
    /// The case's resolution (dx in m for the drop, H/dx or a/dx).
    pub resolution: f64,
    /// Particle spacing (m).
    pub dx: f64,
    /// c₀ over the case's own c₀ (1 for the resolution series).
    pub c0_multiple: f64,
    pub trial: Trial,
}

impl Point {
    pub fn completed(&self) -> bool {
        self.trial.completed()
    }

    /// Wall time of build and run (s).
    pub fn wall_seconds(&self) -> f64 {
        self.trial.wall_seconds
    }

    /// Fluid particles × steps over the wall time.
    pub fn particle_steps_per_second(&self) -> f64 {
        self.trial.particles as f64 * self.trial.steps as f64 / self.trial.wall_seconds
    }

    /// Wall time over the simulated time reached (s/s; NaN without a step).
    pub fn wall_per_simulated_second(&self) -> f64 {
        if self.trial.end_time > 0.0 {
            self.trial.wall_seconds / self.trial.end_time
        } else {
            f64::NAN
        }
    }

    /// (wall time, error) of a completed run with a finite positive error.
    pub fn cost_and_error(&self) -> Option<(f64, f64)> {
        let e = self.trial.error;
        (self.completed() && e.is_finite() && e > 0.0).then_some((self.wall_seconds(), e))
    }
}

/// The indices of the (cost, error) pairs no other pair beats in both (ties in one and better
/// in the other beat), in increasing cost; `None` entries are left out.
pub fn pareto_front(points: &[Option<(f64, f64)>]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).filter(|&i| points[i].is_some()).collect();
    idx.sort_by(|&a, &b| {
        let (pa, pb) = (points[a].unwrap(), points[b].unwrap());
        pa.0.total_cmp(&pb.0).then(pa.1.total_cmp(&pb.1))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        let e = points[i].unwrap().1;
        if e < best {
            front.push(i);
            best = e;
        }
    }
    front
}

/// The index of the cheapest (cost, error) pair with error ≤ `target`.
pub fn cheapest(points: &[Option<(f64, f64)>], target: f64) -> Option<usize> {
    (0..points.len())
        .filter(|&i| points[i].is_some_and(|p| p.1 <= target))
        .min_by(|&a, &b| points[a].unwrap().0.total_cmp(&points[b].unwrap().0))
}

/// A variant's observed order over its resolution series.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Order {
    /// Slope of log(error) against log(dx) (NaN with fewer than two points).
    pub order: f64,
    pub r2: f64,
    /// Points the fit used (completed runs with a positive error) and runs in the series.
    pub used: usize,
    pub given: usize,
}

/// The observed order of the (dx, error) series, failed runs given as NaN errors.
pub fn observed_order(dx: &[f64], err: &[f64]) -> Order {
    let (order, _, r2) = fit_order(dx, err);
    Order {
        order,
        r2,
        used: fit_points(err),
        given: err.len(),
    }
}

/// The weakly compressible model's share of a variant's error at the finest resolution.
///
/// If the error is e(c) ≈ e_d + K/c² (the O(Ma²) model error of the weakly compressible
/// equations on top of the discretisation's e_d), the runs at c₀ and at the largest multiple
/// M c₀ give K/c₀² = (e(c₀) − e(Mc₀))/(1 − 1/M²); a run at a multiple in between checks it.
#[derive(Clone, Debug, Serialize)]
pub struct ModelError {
    /// (c₀ multiple, error), the first at 1 (NaN where a run did not complete).
    pub errors: Vec<(f64, f64)>,
    /// The model's part of the error at c₀, K/c₀² (≤ 0: no floor seen at this resolution).
    pub model_part: f64,
    /// (multiple, error the Ma² model predicts there from the first and last) for the
    /// multiples in between.
    pub predicted: Vec<(f64, f64)>,
}

impl ModelError {
    /// From the errors at c₀ multiples 1 < m₁ < … (at least two, the first at 1).
    pub fn from_errors(errors: Vec<(f64, f64)>) -> Self {
        let (_, e1) = errors[0];
        let &(m, em) = errors.last().expect("two errors");
        let model_part = (e1 - em) / (1.0 - 1.0 / (m * m));
        let predicted = errors[1..errors.len() - 1]
            .iter()
            .map(|&(k, _)| (k, e1 - model_part * (1.0 - 1.0 / (k * k))))
            .collect();
        Self {
            errors,
            model_part,
            predicted,
        }
    }

    /// The error at the case's c₀.
    pub fn at_c0(&self) -> f64 {
        self.errors[0].1
    }

    /// Whether the model's error is at least half the error at c₀: the discretisation has
    /// met the model's floor, and refining further at this c₀ gains little.
    pub fn at_floor(&self) -> bool {
        self.model_part >= 0.5 * self.at_c0()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_keeps_only_undominated_points() {
        let p = [
            Some((1.0, 0.1)),
            Some((2.0, 0.2)), // dominated by 0
            None,
            Some((3.0, 0.01)),
            Some((0.5, 0.5)),
            Some((3.0, 0.05)), // dominated by 3 (same cost, larger error)
        ];
        assert_eq!(pareto_front(&p), vec![4, 0, 3]);
        assert_eq!(cheapest(&p, 0.1), Some(0));
        assert_eq!(cheapest(&p, 0.02), Some(3));
        assert_eq!(cheapest(&p, 0.001), None);
    }

    #[test]
    fn a_pure_mach_squared_error_is_recovered() {
        // e(c) = e_d + K/c² with e_d = 1e-3, K/c₀² = 4e-3
        let e = |m: f64| 1e-3 + 4e-3 / (m * m);
        let me = ModelError::from_errors([1.0, 2.0, 4.0].map(|m| (m, e(m))).to_vec());
        let eps = 16.0 * f64::EPSILON * e(1.0);
        assert!((me.model_part - 4e-3).abs() < eps, "{}", me.model_part);
        assert_eq!(me.predicted.len(), 1);
        assert!((me.predicted[0].1 - e(2.0)).abs() < eps);
        assert!(me.at_floor());
        // two runs are enough for the estimate
        let two = ModelError::from_errors(vec![(1.0, e(1.0)), (2.0, e(2.0))]);
        assert!((two.model_part - 4e-3).abs() < eps);
        assert!(!ModelError::from_errors(vec![(1.0, 1e-2), (4.0, 1e-2)]).at_floor());
    }

    #[test]
    fn orders_count_their_points() {
        let o = observed_order(&[0.1, 0.05, 0.025], &[4e-2, f64::NAN, 2.5e-3]);
        assert_eq!((o.used, o.given), (2, 3));
        assert!((o.order - 2.0).abs() < 1e-12);
    }
}
