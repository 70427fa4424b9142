//! The mass treatment of eq. 30–31 ([`crate::mass`]): the force pass has already divided by the
//! lumped physical masses M_i (the paper's choice); the row-sum lumping of m_ij (eq. 31), the
//! consistent matrix m_ij = Σ_k N_i(x_k) N_j(x_k) ρ_k V_k (eq. 30, factorised) or the mixed
//! M_α = (1 − α) diag(M_i) + α m_ij (solved by conjugate gradients) replace that division here.

use crate::mass::{solve_mixed, MassOperator, MassTreatment};
use crate::par::ROW_BLOCK;
use crate::simulation::{Simulation, StepError};
use rayon::prelude::*;

/// Replaces the lumped accelerations f_i / M_i of the force pass by the solution of the chosen
/// mass matrix (eq. 30–31, [`crate::mass`]).
pub(in crate::simulation) fn mass_treatment(sim: &mut Simulation) -> Result<(), StepError> {
    let treatment = sim.params.variant.mass;
    if treatment == MassTreatment::Lumped {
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
    if treatment == MassTreatment::RowSum {
        let (mass, row) = (&sim.mass, &sim.row_mass);
        sim.acc
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, a)| *a *= mass[i] / row[i]);
        return Ok(());
    }
    sim.force.clear();
    sim.force
        .extend(sim.acc.iter().zip(&sim.mass).map(|(a, m)| a * *m));
    match treatment {
        MassTreatment::Consistent => {
            let rebuild = sim.counts.rebuilds;
            match sim
                .consistent
                .solve(&op, rebuild, &sim.force, &mut sim.mass_solution)
            {
                Ok(refinements) => sim.counts.cg_iterations += refinements as u64,
                Err(failure) => {
                    return Err(StepError {
                        step: sim.steps,
                        time: sim.time,
                        particle: None,
                        what: match failure {
                            crate::mass::cholesky::ConsistentFailure::NotPositiveDefinite => {
                                "the consistent mass matrix is not positive definite".into()
                            }
                            crate::mass::cholesky::ConsistentFailure::Residual(r) => format!(
                                "the consistent mass solve stopped at backward error {r:.2e} \
                                 (tolerance {:.0e})",
                                crate::mass::CONSISTENT_TOLERANCE
                            ),
                        },
                        hint: "method.mass (\"mixed\", \"row_sum\" or \"lumped\")",
                    });
                }
            }
        }
        MassTreatment::Mixed(alpha) => {
            // the preconditioner: the row sums of M_α
            for (d, m) in sim.row_mass.iter_mut().zip(&sim.mass) {
                *d = alpha * *d + (1.0 - alpha) * m;
            }
            match solve_mixed(
                &op,
                alpha,
                &sim.mass,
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
                            "the mixed mass solve stopped at relative residual {residual:.2e} \
                             after {} iterations",
                            crate::mass::CG_MAX_ITERATIONS
                        ),
                        hint: "method.mass_mix (smaller), method.mass",
                    });
                }
            }
        }
        MassTreatment::Lumped | MassTreatment::RowSum => unreachable!("returned above"),
    }
    sim.acc.copy_from_slice(&sim.mass_solution);
    Ok(())
}
