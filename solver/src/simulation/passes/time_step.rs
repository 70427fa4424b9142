//! The next time step (eq. 37–38): the Courant limit CFL·h / max_i(c_i + |v_i|) with the sound
//! speed of eq. 38, and two limits the paper does not state but every explicit scheme with
//! viscosity and strong forces needs, C_ν h²/ν and C_a √(h / max_i |a_i|). With the linear bulk
//! viscosity on, ν takes its kinematic viscosity b c h too (at the largest c + |v|, a bound on
//! it): b c h with C_ν = 1/8 binds only where b exceeds C_ν/CFL (0.625 at the default CFL).

use crate::par::ROW_BLOCK;
use crate::simulation::{Simulation, StepError, C_ACCEL, C_VISCOUS};
use rayon::prelude::*;

/// min(CFL·h / max_signal, C_ν h²/ν (when `nu` is given), C_a √(h/max_acc) (when max_acc > 0)) (s).
pub fn stable_time_step(cfl: f64, h: f64, max_signal: f64, nu: Option<f64>, max_acc: f64) -> f64 {
    let mut dt = cfl * h / max_signal.max(f64::MIN_POSITIVE);
    if let Some(nu) = nu {
        dt = dt.min(C_VISCOUS * h * h / nu);
    }
    if max_acc > 0.0 {
        dt = dt.min(C_ACCEL * (h / max_acc).sqrt());
    }
    dt
}

/// Δt^{k+1} from the fluid's signal speeds and accelerations a^k, capped so that the step does
/// not pass [`Simulation::dt_cap_time`]. A Δt below the scene's floor (or NaN) stops the run,
/// naming the particle with the largest acceleration.
pub(in crate::simulation) fn next_time_step<const VISCOUS: bool>(
    sim: &Simulation,
) -> Result<f64, StepError> {
    let nf = sim.n_fluid;
    let (h, m) = (sim.params.h, &sim.params.material);
    let (vel, rho, acc) = (&sim.vel, &sim.rho, &sim.acc);
    let (max_signal, max_acc) = (0..nf)
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|i| (m.sound_speed(rho[i]) + vel[i].norm(), acc[i].norm()))
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let bulk = sim.params.stabilisers.bulk() * max_signal * h;
    let nu = (VISCOUS || bulk > 0.0).then(|| if VISCOUS { m.nu() + bulk } else { bulk });
    let dt = stable_time_step(sim.params.cfl, h, max_signal, nu, max_acc);
    if dt.is_nan() || dt < sim.params.dt_floor {
        let worst = (0..nf)
            .max_by(|&a, &b| acc[a].norm().total_cmp(&acc[b].norm()))
            .unwrap_or(0);
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: (nf > 0).then(|| (worst, sim.pos[worst])),
            what: format!(
                "time step {dt:.3e} s fell below the floor {:.3e} s (max |a| = {max_acc:.3e} m/s², \
                 max c + |v| = {max_signal:.3e} m/s)",
                sim.params.dt_floor
            ),
            hint: super::state_checks::blow_up_hint(
                sim,
                "run.dt_floor, run.cfl, or the scene's speeds against material.c0",
            ),
        });
    }
    Ok(dt.min(sim.dt_cap_time - sim.time).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each of the three limits is the step where it is the smallest, and absent limits do not
    /// act.
    #[test]
    fn the_time_step_is_the_least_of_its_three_limits() {
        let (cfl, h) = (0.2, 0.01);
        let courant = cfl * h / 50.0;
        assert_eq!(stable_time_step(cfl, h, 50.0, None, 0.0), courant);
        // a viscosity whose limit is below the Courant limit
        let nu = 1.0;
        let viscous = C_VISCOUS * h * h / nu;
        assert!(viscous < courant);
        assert_eq!(stable_time_step(cfl, h, 50.0, Some(nu), 0.0), viscous);
        // a weak one does not act
        assert_eq!(stable_time_step(cfl, h, 50.0, Some(1e-6), 0.0), courant);
        // an acceleration whose limit is below both
        let a = 1e9;
        let accel = C_ACCEL * (h / a).sqrt();
        assert!(accel < viscous);
        assert_eq!(stable_time_step(cfl, h, 50.0, Some(nu), a), accel);
        // at rest the signal speed c₀ still bounds the step
        assert!(stable_time_step(cfl, h, 0.0, None, 0.0).is_finite());
    }
}
