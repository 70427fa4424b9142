//! The mass treatment of eq. 30–31 ([`crate::mass`]): the force pass has already divided by the
//! lumped physical masses M_i (the paper's choice); the row-sum lumping of m_ij (eq. 31) or the
//! consistent matrix m_ij = Σ_k N_i(x_k) N_j(x_k) ρ_k V_k (eq. 30, solved by conjugate gradients)
//! replace that division here.

use crate::mass::{solve_consistent, MassOperator, MassTreatment};
use crate::par::ROW_BLOCK;
use crate::simulation::{Simulation, StepError};
use rayon::prelude::*;

/// Replaces the lumped accelerations f_i / M_i of the force pass by the solution of the chosen
/// mass matrix (eq. 30–31, [`crate::mass`]).
pub(in crate::simulation) fn mass_treatment(sim: &mut Simulation) -> Result<(), StepError> {
    if sim.params.variant.mass == MassTreatment::Lumped {
        return Ok(()); // the force pass already divided by M_i
    }
    let nf = sim.n_fluid;
    let op = MassOperator {
        neighbours: &sim.nbrs,
        transpose: &sim.transpose,
        n: &sim.sf.n,
        quadrature_mass: &sim.body_weight,
        n_fluid: nf,
    };
    sim.row_mass.resize(nf, 0.0);
    sim.node_scratch.resize(sim.pos.len(), 0.0);
    op.row_sums(&mut sim.node_scratch, &mut sim.row_mass);
    if let Some(i) = (0..nf).find(|&i| sim.row_mass[i].is_nan() || sim.row_mass[i] <= 0.0) {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, sim.pos[i])),
            what: format!("row-sum mass {:e} kg is not positive", sim.row_mass[i]),
            hint: "method.mass (\"lumped\" always works), method.h_over_dx",
        });
    }
    match sim.params.variant.mass {
        MassTreatment::Lumped => unreachable!("returned above"),
        MassTreatment::RowSum => {
            let (mass, row) = (&sim.mass, &sim.row_mass);
            sim.acc
                .par_iter_mut()
                .with_min_len(ROW_BLOCK)
                .enumerate()
                .for_each(|(i, a)| *a *= mass[i] / row[i]);
        }
        MassTreatment::Consistent => {
            sim.force.clear();
            sim.force
                .extend(sim.acc.iter().zip(&sim.mass).map(|(a, m)| a * *m));
            match solve_consistent(
                &op,
                &sim.force,
                &sim.row_mass,
                &mut sim.mass_solution,
                &mut sim.cg,
            ) {
                Ok(it) => sim.counts.cg_iterations += it as u64,
                Err(residual) => {
                    return Err(StepError {
                        step: sim.steps,
                        time: sim.time,
                        particle: None,
                        what: format!(
                            "the consistent mass solve stopped at relative residual {residual:.2e}"
                        ),
                        hint: "method.mass (\"row_sum\" or \"lumped\")",
                    })
                }
            }
            sim.acc.copy_from_slice(&sim.mass_solution);
        }
    }
    Ok(())
}
