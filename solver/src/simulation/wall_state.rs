//! The state of the wall nodes each step, taken from the fluid around them (Adami, Hu & Adams
//! 2012 for both treatments), and the reference pressure of the particle-wall boundary
//! correction of the force pass.

use super::{Simulation, V2};
use crate::kernel::{Kernel, ScaledKernel};
use crate::par::ROW_BLOCK;
use crate::walls::Slip;
use rayon::prelude::*;

/// The uniform part of the pressure around a node next to a particle wall, for the boundary
/// consistency correction of the force pass, from the N_i-weighted mean and the least pressure
/// of its row: the mean where the pressure varies little against it (deep in the fluid, where
/// a uniform pressure is what the correction must cancel), tending to the least one, and zero,
/// where the row reaches a free surface (p → 0 there). There the residual r_i also holds the
/// free surface's own ∮ N_i n dΓ, which the paper's traction-free surface leaves out on purpose,
/// and subtracting the mean pressure times it pushed surface particles next to a wall hard
/// enough to break the wall impact and the Wendland C2 column. The blend,
/// p_min + (p_min/p̄)(p̄ − p_min), is a limiter, not in the paper: with the mean alone the
/// column (H/dx = 40, cubic spline) had a 6.6 % L2 pressure error and the Wendland C2 column
/// and the wall impact blew up; with the least alone all ran but the error was 37 % (measured
/// while the correction still covered the neighbour rows' reach; with the blend it was 7.2 %
/// then, 4.6 % now that it covers the support).
pub(super) fn reference_pressure(mean: f64, least: f64) -> f64 {
    let least = least.max(0.0);
    if mean > least {
        least + least / mean * (mean - least)
    } else {
        mean.max(0.0)
    }
}

/// Dummy-particle state from the fluid, Adami, Hu & Adams (2012) eq. 27:
/// p_w = [Σ_f p_f W_wf + g·Σ_f ρ_f (x_w − x_f) W_wf] / Σ_f W_wf, ρ_w from the inverse of eq. 16;
/// velocity mirrored about the wall: −ṽ (no-slip) or ṽ with its normal part reversed (free-slip),
/// ṽ = Σ_f v_f W_wf / Σ_f W_wf.
pub(super) fn update_dummies<K: Kernel>(sim: &mut Simulation) {
    extrapolate_to_walls::<K>(sim, |v, n, slip| match slip {
        Slip::NoSlip => -v,
        Slip::FreeSlip => v - n * (2.0 * v.dot(&n)),
    });
}

/// Particle walls take their pressure (and the density it implies, which sets their volume in
/// the shape functions) from the fluid each step by the dummy extrapolation above, the paper
/// leaving open how a wall particle's pressure is found. They lie on the wall line, so their
/// velocity is the wall's: at rest (no-slip) or the tangential part of ṽ (free-slip).
///
/// Evolving wall densities by continuity at the wall nodes instead (tried first) failed the
/// hydrostatic column within 0.3 s at H/dx = 40: a pressure checkerboard grew where the floor
/// meets the side walls and at the wall nodes above the free surface.
pub(super) fn update_particle_walls<K: Kernel>(sim: &mut Simulation) {
    extrapolate_to_walls::<K>(sim, |v, n, slip| match slip {
        Slip::NoSlip => V2::zeros(),
        Slip::FreeSlip => v - n * v.dot(&n),
    });
}

/// Pressure, density and velocity of every wall node from the fluid around it (the sums of
/// [`update_dummies`]); `wall_velocity(ṽ, n, slip)` turns the interpolated fluid velocity ṽ
/// into the node's velocity for its treatment.
fn extrapolate_to_walls<K: Kernel>(
    sim: &mut Simulation,
    wall_velocity: impl Fn(V2, V2, Slip) -> V2 + Sync,
) {
    let kernel = ScaledKernel::<K, 2>::new(sim.params.h);
    let nf = sim.n_fluid;
    let m = sim.params.material;
    let params = &sim.params;
    let g = sim.params.gravity;
    let (pos, nbrs, walls) = (&sim.pos, &sim.nbrs, &sim.walls);
    let (vel_f, rho_f) = (&sim.vel[..nf], &sim.rho[..nf]);
    let mut state = std::mem::take(&mut sim.dummy_state);
    (nf..pos.len())
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|w| {
            let (mut sw, mut sp, mut sr, mut sv) = (0.0, 0.0, V2::zeros(), V2::zeros());
            for &f in nbrs.row(w) {
                let f = f as usize;
                if f >= nf {
                    continue;
                }
                let r = pos[w] - pos[f];
                let wk = kernel.value(&r);
                sw += wk;
                sp += params.pressure(rho_f[f]) * wk;
                sr += r * (rho_f[f] * wk);
                sv += vel_f[f] * wk;
            }
            if sw <= 0.0 {
                return (0.0, m.rho0, V2::zeros());
            }
            // A wall does not pull on the fluid: where the extrapolation gives tension (above a
            // free surface that meets the wall) the dummy carries zero pressure, and (below,
            // in the force pass) no ghost weight.
            let p = ((sp + g.dot(&sr)) / sw).max(0.0);
            let vw = wall_velocity(sv / sw, walls.normals[w - nf], walls.slip[w - nf]);
            // a tension beyond −κ has no density: hold the wall at the most negative one
            let rho = m
                .density(p)
                .unwrap_or_else(|| m.density(-0.999 * m.kappa).unwrap());
            (p, rho, vw)
        })
        .collect_into_vec(&mut state);
    for (w, &(p, rho, v)) in (nf..sim.pos.len()).zip(&state) {
        sim.pressure[w] = p;
        sim.rho[w] = rho;
        sim.vel[w] = v;
    }
    sim.dummy_state = state;
}

#[cfg(test)]
mod tests {
    use super::reference_pressure;

    /// The limiter of the particle-wall correction: the mean where the row's pressure is
    /// uniform, zero where it reaches p = 0 (a free surface) or tension, in between otherwise,
    /// and never above the mean.
    #[test]
    fn reference_pressure_is_the_mean_when_uniform_and_zero_at_a_free_surface() {
        assert_eq!(reference_pressure(1.0e4, 1.0e4), 1.0e4);
        assert_eq!(reference_pressure(500.0, 0.0), 0.0);
        assert_eq!(reference_pressure(500.0, -20.0), 0.0);
        assert_eq!(reference_pressure(-10.0, -20.0), 0.0);
        // deep in a column: p varies by ±ρ g h around the mean, the reference stays within
        // (Δp)²/p̄ of the mean
        let (mean, least) = (9.8e3, 9.8e3 - 250.0);
        let r = reference_pressure(mean, least);
        assert!(least < r && r < mean);
        assert!((mean - r - 250.0 * 250.0 / mean).abs() <= 1e3 * f64::EPSILON * mean);
    }
}
