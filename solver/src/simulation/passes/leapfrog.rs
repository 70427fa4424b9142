//! The leap-frog of eq. 34–36 with variable Δt: velocities live at half steps,
//! v^{k+½} = v^{k−½} + ½(Δt^k + Δt^{k+1}) a^k (eq. 34, the kick); densities and positions at
//! whole steps, ρ^{k+1} = ρ^k + Δt^{k+1} D^k (eq. 35) and x^{k+1} = x^k + Δt^{k+1} v̂^{k+½}
//! (eq. 36, the drift, with the interpolated velocity v̂_i = Σ_j v_j N_j(x_i)).

use crate::par::ROW_BLOCK;
use crate::simulation::{Simulation, V2};
use rayon::prelude::*;

/// v += ½(Δt_prev + Δt) a for every pair of `vel`, `acc`.
pub fn kick(vel: &mut [V2], acc: &[V2], dt_prev: f64, dt: f64) {
    let kick = 0.5 * (dt_prev + dt);
    vel.par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .zip(acc)
        .for_each(|(v, a)| *v += a * kick);
}

/// y += Δt ẏ for every pair of `y`, `rate` (densities or positions).
pub fn drift<T>(y: &mut [T], rate: &[T], dt: f64)
where
    T: Copy + Send + Sync + std::ops::AddAssign + std::ops::Mul<f64, Output = T>,
{
    y.par_iter_mut()
        .zip(rate)
        .with_min_len(ROW_BLOCK)
        .for_each(|(y, r)| *y += *r * dt);
}

/// The kick of the fluid velocities to v^{k+½} (eq. 34).
pub(in crate::simulation) fn kick_velocities(sim: &mut Simulation, dt: f64) {
    let nf = sim.n_fluid;
    kick(&mut sim.vel[..nf], &sim.acc, sim.dt_prev, dt);
}

/// The drift of the fluid densities (eq. 35) and positions (eq. 36).
pub(in crate::simulation) fn drift_densities_and_positions(sim: &mut Simulation, dt: f64) {
    let nf = sim.n_fluid;
    drift(&mut sim.rho[..nf], &sim.drho[..nf], dt);
    drift(&mut sim.pos[..nf], &sim.vhat[..nf], dt);
    wrap_positions(sim);
}

/// The fluid positions put back into the period on every periodic axis ([`crate::periodic`]);
/// nothing without one.
pub(in crate::simulation) fn wrap_positions(sim: &mut Simulation) {
    let periodic = sim.params.periodic;
    if periodic.any() {
        let nf = sim.n_fluid;
        sim.pos[..nf]
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .for_each(|x| *x = periodic.wrap(*x));
    }
}

/// t^{k+1} = t^k + Δt^{k+1}; the step and particle-step counts and Δt^{k+1} for the next
/// kick.
pub(in crate::simulation) fn advance_clock(sim: &mut Simulation, dt: f64) {
    sim.time += dt;
    sim.dt_prev = dt;
    sim.steps += 1;
    sim.counts.particle_steps += sim.fluid_end() as u64;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The leap-frog is time-reversible: a harmonic oscillator a = −ω²x stepped forward with
    /// varying Δt, then with its half-step velocity reversed and the same steps in reverse
    /// order, comes back to its start to round-off (each step rounds at ε of the state, so the
    /// bound is a few ε per step).
    #[test]
    fn the_leapfrog_is_time_reversible() {
        let omega2 = 4.0;
        let dts: Vec<f64> = (0..200)
            .map(|k| 1e-3 * (1.0 + 0.5 * (k as f64 * 0.37).sin()))
            .collect();
        let x0 = [V2::new(1.0, -0.5), V2::new(0.25, 2.0)];
        let v0 = [V2::new(0.0, 0.3), V2::new(-1.0, 0.0)];
        // forward: (x^k, v^{k−½}) with a^k = −ω² x^k; the first kick is a half step
        let (mut x, mut v) = (x0, v0);
        let mut dt_prev = 0.0;
        for &dt in &dts {
            let a = x.map(|x| x * -omega2);
            kick(&mut v, &a, dt_prev, dt);
            drift(&mut x, &v, dt);
            dt_prev = dt;
        }
        // undo the last half kick, reverse, and run the steps backwards
        let a = x.map(|x| x * -omega2);
        kick(&mut v, &a, dt_prev, 0.0);
        v = v.map(|v| -v);
        let mut dt_prev = 0.0;
        for &dt in dts.iter().rev() {
            let a = x.map(|x| x * -omega2);
            kick(&mut v, &a, dt_prev, dt);
            drift(&mut x, &v, dt);
            dt_prev = dt;
        }
        let a = x.map(|x| x * -omega2);
        kick(&mut v, &a, dt_prev, 0.0);
        let bound = 8.0 * dts.len() as f64 * f64::EPSILON;
        for i in 0..2 {
            assert!(
                (x[i] - x0[i]).norm() <= bound * 2.0,
                "position {i}: {}",
                (x[i] - x0[i]).norm()
            );
            assert!(
                (v[i] + v0[i]).norm() <= bound * 4.0,
                "velocity {i}: {}",
                (v[i] + v0[i]).norm()
            );
        }
    }
}
