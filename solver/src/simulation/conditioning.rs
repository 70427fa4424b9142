//! The condition numbers κ(M) of the fluid rows' moment matrices (the MLS moment matrix, the
//! Bonet–Lok correction matrix; 1 for classic SPH), for the diagnostics: taken at output times
//! only, from the current positions and the volumes of the last step, so a step pays nothing
//! for them.

use super::Simulation;
use crate::approx::{Approximation, Cloud};
use crate::kernel::{Kernel, ScaledKernel};
use crate::par::ROW_BLOCK;
use rayon::prelude::*;

/// The worst and the 99th-percentile κ(M) over the fluid rows.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Conditioning {
    pub worst: f64,
    pub p99: f64,
}

/// κ(M) of every fluid row of `sim`, for kernel K and approximation A.
pub(super) fn row_conditions<K: Kernel, A: Approximation<2>>(sim: &Simulation) -> Vec<f64> {
    let kernel = ScaledKernel::<K, 2>::new(sim.params.h);
    let cloud = Cloud {
        positions: &sim.pos,
        volumes: &sim.vol,
        periodic: sim.params.periodic,
    };
    (0..sim.n_fluid)
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|i| A::condition(&kernel, sim.params.h, &sim.pos[i], &cloud, sim.nbrs.row(i)))
        .collect()
}

/// The worst and the 99th-percentile (nearest rank) of `kappa`; zeros when it is empty (no
/// step has formed rows yet). An infinite κ (a singular row) is the worst.
pub fn summarise(mut kappa: Vec<f64>) -> Conditioning {
    if kappa.is_empty() {
        return Conditioning::default();
    }
    kappa.sort_by(f64::total_cmp);
    let rank = (0.99 * kappa.len() as f64).ceil() as usize;
    Conditioning {
        worst: kappa[kappa.len() - 1],
        p99: kappa[rank.clamp(1, kappa.len()) - 1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_percentile_is_the_nearest_rank() {
        let kappa: Vec<f64> = (1..=200).rev().map(f64::from).collect();
        assert_eq!(
            summarise(kappa),
            Conditioning {
                worst: 200.0,
                p99: 198.0
            }
        );
        assert_eq!(
            summarise(vec![3.0]),
            Conditioning {
                worst: 3.0,
                p99: 3.0
            }
        );
        assert_eq!(summarise(Vec::new()), Conditioning::default());
        let singular = summarise(vec![1.0, f64::INFINITY]);
        assert_eq!(singular.worst, f64::INFINITY);
    }
}
