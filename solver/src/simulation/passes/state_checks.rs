//! The checks after every step: a non-finite or non-positive density, a non-finite position or
//! velocity, or a particle outside the scene's domain stops the run, naming the lowest offending
//! particle (the same for any thread count) and the scene key to look at.

use crate::mass::MassTreatment;
use crate::par::first_where;
use crate::simulation::{Simulation, StepError};

/// Where a run that blew up should look first: the consistent mass's particle-scale modes
/// (measured in `reports/mass_matrix/`), or the step and the discretisation.
pub(in crate::simulation) fn blow_up_hint(
    sim: &Simulation,
    otherwise: &'static str,
) -> &'static str {
    match sim.params.variant.mass {
        MassTreatment::Consistent => {
            "method.mass: the consistent mass gives the particle-scale modes of nodal \
             integration nearly no mass and blows up with the cubic spline \
             (reports/mass_matrix/README.md); \"mixed\" or \"lumped\" hold them"
        }
        _ => otherwise,
    }
}

/// Checks the fluid state after a step.
pub(in crate::simulation) fn check_state(sim: &Simulation) -> Result<(), StepError> {
    let nf = sim.n_fluid;
    let (lo, hi) = sim.params.domain;
    let (pos, vel, rho) = (&sim.pos, &sim.vel, &sim.rho);
    let bad = first_where(nf, |i| {
        !(rho[i].is_finite()
            && rho[i] > 0.0
            && pos[i].x.is_finite()
            && pos[i].y.is_finite()
            && vel[i].x.is_finite()
            && vel[i].y.is_finite())
    });
    if let Some(i) = bad {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, pos[i])),
            what: format!(
                "non-finite or non-positive state (ρ = {:e}, v = ({:e}, {:e}))",
                rho[i], vel[i].x, vel[i].y
            ),
            hint: blow_up_hint(sim, "run.cfl (smaller), method.h_over_dx, material.c0"),
        });
    }
    let out = first_where(nf, |i| {
        let p = pos[i];
        p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y
    });
    if let Some(i) = out {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, pos[i])),
            what: "particle left the domain".into(),
            hint: blow_up_hint(
                sim,
                "run.domain, or the walls (is the fluid leaking through a wall?)",
            ),
        });
    }
    Ok(())
}
