//! Volumes V_k = M_k/ρ_k, body-force weights ρ_k V_k, and the shape functions N_j(x_k),
//! ∇N_j(x_k) of every node (eq. 1–10): stored per pair, or, for classic SPH with lumped masses,
//! the kernel values per pair from which the passes form them ([`crate::simulation::shapes`]).

use crate::approx::Cloud;
use crate::par::ROW_BLOCK;
use crate::simulation::safeguards::{check_fallback_rows, condition_limit, dummy_body_weight};
use crate::simulation::shapes::ShapeMode;
use crate::simulation::{Simulation, StepError, WallModel};
use rayon::prelude::*;

/// V_k and the body-force weights ρ_k V_k. Fluid nodes and particle walls have V = M/ρ; dummy
/// nodes the lattice area dx² and, as ghost fluid, a weight only where they carry pressure
/// ([`dummy_body_weight`], a safeguard); particle walls carry no weight.
pub(in crate::simulation) fn volumes_and_weights<B: WallModel>(sim: &mut Simulation) {
    let nf = sim.n_fluid;
    let dx2 = sim.params.dx * sim.params.dx;
    let dry_weightless = sim.params.safeguards.dry_dummies_weightless;
    let (mass, rho, pressure) = (&sim.mass, &sim.rho, &sim.pressure);
    sim.counts.weightless_dummies += sim
        .vol
        .par_iter_mut()
        .zip(&mut sim.body_weight)
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .map(|(i, (v, bw))| {
            *v = if i < nf || B::BOUNDARY_TERM {
                mass[i] / rho[i]
            } else {
                dx2
            };
            *bw = if i < nf {
                rho[i] * *v
            } else if B::QUADRATURE {
                dummy_body_weight(pressure[i], rho[i] * *v, dry_weightless)
            } else {
                0.0
            };
            u64::from(i >= nf && B::QUADRATURE && *bw == 0.0 && rho[i] * *v != 0.0)
        })
        .sum::<u64>();
}

/// The shape functions of every node at the current positions and volumes (eq. 1–10). A row
/// with a singular or ill-conditioned moment matrix falls back to Shepard functions and is
/// counted ([`Counters::fallback_rows`]; a safeguard that can be switched off).
pub(in crate::simulation) fn shape_functions<S: ShapeMode>(
    sim: &mut Simulation,
) -> Result<(), StepError> {
    let h = sim.params.h;
    if S::STORED {
        let cloud = Cloud {
            positions: &sim.pos,
            volumes: &sim.vol,
            periodic: sim.params.periodic,
        };
        let limit = condition_limit(&sim.params.safeguards);
        let fallbacks =
            (sim.passes.shape)(&mut sim.sf, h, &sim.pos, &cloud, &sim.nbrs, limit) as u64;
        sim.counts.rows += sim.pos.len() as u64;
        sim.counts.fallback_rows += fallbacks;
        check_fallback_rows(sim, fallbacks)
    } else {
        (sim.passes.radial)(
            h,
            &sim.pos,
            &sim.params.periodic,
            &sim.nbrs,
            &mut sim.radial,
        );
        Ok(())
    }
}
