//! The force on every fluid node, gathered over k ∈ nbr(i) (no atomics): the internal force of
//! eq. 32 with nodal integration, f_i = −Σ_k σ_k ∇N_i(x_k) V_k, together with the body force and,
//! for particle walls, the boundary term of eq. 33 ([`super::body_and_boundary`]) and the
//! particle-wall consistency correction ([`WallConsistency`], a safeguard); then
//! a_i = f_i / M_i with the lumped physical masses (the other mass treatments replace it in
//! [`super::mass_treatment`]).
//!
//! N_i(x_k) and ∇N_i(x_k) come from the rows of i's neighbours k through the transposed index,
//! or from node i's own row for the classic-SPH kernel estimate (W being even;
//! [`crate::simulation::shapes`]). The terms are summed in one sweep per node, in row order, so
//! the sum is the same for any thread count.

use super::body_and_boundary::{body_force, boundary_weight};
use crate::par::ROW_BLOCK;
use crate::simulation::safeguards::WallConsistency;
use crate::simulation::shapes::{PairShape, ShapeMode};
use crate::simulation::{Simulation, WallModel, V2};
use rayon::prelude::*;

/// a_i = (f_i + body force + boundary term) / M_i at every fluid node (eq. 32–33). `radius` is
/// the support radius, over which the consistency correction looks for wall nodes (so that it
/// does not depend on the skin).
pub(in crate::simulation) fn accelerations<
    B: WallModel,
    S: ShapeMode,
    const VISCOUS: bool,
    const GRAVITY: bool,
>(
    sim: &mut Simulation,
    radius: f64,
) {
    let nf = sim.n_fluid;
    let g = sim.params.gravity;
    let correct_walls = B::BOUNDARY_TERM && sim.params.safeguards.particle_wall_correction;
    let shapes = shapes!(sim);
    let (stress, pressure) = (&sim.stress, &sim.pressure);
    let (vol, bw, mass) = (&sim.vol, &sim.body_weight, &sim.mass);
    let (walls, near_wall, pos) = (&sim.walls, &sim.near_wall, &sim.pos);
    let support2 = radius * radius;
    sim.counts.reference_pressure_clamps += sim
        .acc
        .par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .map(|(i, a)| {
            let mut f = V2::zeros();
            let mut weight = 0.0;
            // particle walls, rows that hold a wall node: the sums of the consistency
            // correction, over the support
            let corrected = correct_walls && near_wall[i];
            let mut wc = WallConsistency::new();
            S::transposed(&shapes, i, |k, pair| {
                if B::BOUNDARY_TERM && k >= nf {
                    // eq. 33: N_i(x_k) σ_k n A_k
                    let w = k - nf;
                    let nda = boundary_weight(walls.normals[w], pair.n(), walls.measure[w]);
                    if VISCOUS {
                        f -= stress[k] * nda;
                    } else {
                        f += nda * pressure[k];
                    }
                    wc.add_wall(nda, (pos[i] - pos[k]).norm_squared() < support2);
                    return;
                }
                if corrected && (pos[i] - pos[k]).norm_squared() < support2 {
                    // the mean normal stress −½ tr σ is p up to the viscous part
                    let p = if VISCOUS {
                        -0.5 * stress[k].trace()
                    } else {
                        pressure[k]
                    };
                    wc.add_fluid(pair.grad() * vol[k], pair.n() * vol[k], p);
                }
                // eq. 32
                if VISCOUS {
                    f -= stress[k] * pair.grad() * vol[k];
                } else {
                    f += pair.grad() * pressure[k] * vol[k];
                }
                if GRAVITY {
                    weight += pair.n() * bw[k];
                }
            });
            let mut clamped = false;
            if let Some(c) = wc.correction() {
                f -= c;
                clamped = wc.meets_tension();
            }
            if GRAVITY {
                f += body_force(g, weight);
            }
            *a = f / mass[i];
            u64::from(clamped)
        })
        .sum::<u64>();
}
