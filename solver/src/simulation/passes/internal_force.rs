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
use crate::simulation::shapes::{PairShape, ShapeMode, Shapes};
use crate::simulation::{Simulation, WallModel, T2, V2};
use crate::walls::WallParticles;
use rayon::prelude::*;

/// What the force on one node reads, borrowed from the simulation for one pass.
pub(in crate::simulation) struct ForceInputs<'a> {
    shapes: Shapes<'a>,
    n_fluid: usize,
    gravity: V2,
    /// The particle-wall consistency correction is switched on (particle walls only).
    correct_walls: bool,
    /// The support radius squared (m²), over which the correction looks for wall nodes.
    support2: f64,
    stress: &'a [T2],
    pressure: &'a [f64],
    volumes: &'a [f64],
    body_weight: &'a [f64],
    masses: &'a [f64],
    walls: &'a WallParticles,
    near_wall: &'a [bool],
    positions: &'a [V2],
}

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
    let mut acc = std::mem::take(&mut sim.acc);
    let inputs = force_inputs::<B>(sim, radius);
    let clamps = acc
        .par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .map(|(i, a)| {
            let (acc, clamped) = acceleration::<B, S, VISCOUS, GRAVITY>(&inputs, i);
            *a = acc;
            u64::from(clamped)
        })
        .sum::<u64>();
    sim.acc = acc;
    sim.counts.reference_pressure_clamps += clamps;
}

/// What the force gather reads, borrowed from `sim`; `radius` is the support radius.
pub(in crate::simulation) fn force_inputs<B: WallModel>(
    sim: &Simulation,
    radius: f64,
) -> ForceInputs<'_> {
    ForceInputs {
        shapes: shapes!(sim),
        n_fluid: sim.n_fluid,
        gravity: sim.params.gravity,
        correct_walls: B::BOUNDARY_TERM && sim.params.safeguards.particle_wall_correction,
        support2: radius * radius,
        stress: &sim.stress,
        pressure: &sim.pressure,
        volumes: &sim.vol,
        body_weight: &sim.body_weight,
        masses: &sim.mass,
        walls: &sim.walls,
        near_wall: &sim.near_wall,
        positions: &sim.pos,
    }
}

/// a_i of one fluid node, gathered over its row in order, and whether its consistency
/// correction met tension (the reference pressure was clamped).
#[inline(always)]
fn acceleration<B: WallModel, S: ShapeMode, const VISCOUS: bool, const GRAVITY: bool>(
    c: &ForceInputs,
    i: usize,
) -> (V2, bool) {
    let Gathered {
        mut force,
        weight,
        clamped,
    } = gather::<B, S, VISCOUS, GRAVITY, true, true>(c, i);
    if GRAVITY {
        force += body_force(c.gravity, weight);
    }
    (force / c.masses[i], clamped)
}

/// One fluid node's sums of the force gather.
pub(in crate::simulation) struct Gathered {
    /// −Σ_k σ_k ∇N_i(x_k) V_k (eq. 32), the eq. 33 term and less the consistency correction.
    pub force: V2,
    /// Σ_k N_i(x_k) ρ_k V_k, the body force's weight (with `GRAVITY`).
    pub weight: f64,
    /// The consistency correction met tension.
    pub clamped: bool,
}

/// The force gather of node i over its row, in order: the terms of the fluid nodes k with
/// `FLUID`, of the wall nodes (and the particle-wall consistency correction) with `WALLS`. The
/// force pass takes both; the energy budget takes each part alone (the same operations in the
/// same order, so the parts are what the force pass sums).
#[inline(always)]
pub(in crate::simulation) fn gather<
    B: WallModel,
    S: ShapeMode,
    const VISCOUS: bool,
    const GRAVITY: bool,
    const FLUID: bool,
    const WALLS: bool,
>(
    c: &ForceInputs,
    i: usize,
) -> Gathered {
    let (nf, pos, stress, pressure) = (c.n_fluid, c.positions, c.stress, c.pressure);
    let mut f = V2::zeros();
    let mut weight = 0.0;
    // particle walls, rows that hold a wall node: the sums of the consistency correction, over
    // the support
    let corrected = WALLS && c.correct_walls && c.near_wall[i];
    let mut wc = WallConsistency::new();
    S::transposed(&c.shapes, i, |k, pair| {
        if B::BOUNDARY_TERM && k >= nf {
            if !WALLS {
                return;
            }
            // eq. 33: N_i(x_k) σ_k n A_k
            let w = k - nf;
            let nda = boundary_weight(c.walls.normals[w], pair.n(), c.walls.measure[w]);
            if VISCOUS {
                f -= stress[k] * nda;
            } else {
                f += nda * pressure[k];
            }
            let r = c.shapes.periodic.separation(pos[k], pos[i]);
            wc.add_wall(nda, r.norm_squared() < c.support2);
            return;
        }
        if corrected && c.shapes.periodic.separation(pos[k], pos[i]).norm_squared() < c.support2 {
            // the mean normal stress −½ tr σ is p up to the viscous part
            let p = if VISCOUS {
                -0.5 * stress[k].trace()
            } else {
                pressure[k]
            };
            wc.add_fluid(pair.grad() * c.volumes[k], pair.n() * c.volumes[k], p);
        }
        if !(if k < nf { FLUID } else { WALLS }) {
            return;
        }
        // eq. 32
        if VISCOUS {
            f -= stress[k] * pair.grad() * c.volumes[k];
        } else {
            f += pair.grad() * pressure[k] * c.volumes[k];
        }
        if GRAVITY {
            weight += pair.n() * c.body_weight[k];
        }
    });
    let mut clamped = false;
    if let Some(correction) = wc.correction() {
        f -= correction;
        clamped = wc.meets_tension();
    }
    Gathered {
        force: f,
        weight,
        clamped,
    }
}
