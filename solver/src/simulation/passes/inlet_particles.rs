//! The inlets' pass ([`crate::inlet`]), after the drift and the shift: the inlet particles are
//! put at their prescribed positions with their prescribed velocities and ρ₀ (whatever the drift
//! did to them), those that crossed their gate become fluid (swapped to the front of the inlet block,
//! which then starts one further on), and the new ones are appended at the block's end, before
//! the walls. When the particle arrays changed, the work buffers are resized and the neighbour
//! rows rebuilt at the next step. A scene without an inlet pays one branch per step.

use crate::simulation::{Simulation, V2};

/// Holds the inlet particles to their prescribed velocities through the kick: their
/// accelerations are set to zero (after the force passes, so that neither the time step nor the
/// kick sees the forces on them; continuity and v̂ then read the prescribed velocities).
pub(in crate::simulation) fn hold_inlet_particles(sim: &mut Simulation) {
    if sim.inlets.is_some() {
        let (start, nf) = (sim.fluid_end(), sim.n_fluid);
        sim.acc[start..nf].fill(V2::zeros());
    }
}

/// Advances the inlets over the step of `dt` that started at `sim.time`.
pub(in crate::simulation) fn advance_inlets(sim: &mut Simulation, dt: f64) {
    let Some(inlets) = sim.inlets.as_mut() else {
        return;
    };
    let t = sim.time;
    let b0 = sim.n_fluid - inlets.buffer.len();
    let step = inlets.advance(t, dt);
    for (k, &i) in step.crossed.iter().enumerate() {
        let (a, b) = (b0 + k, b0 + i);
        sim.pos.swap(a, b);
        sim.vel.swap(a, b);
        sim.rho.swap(a, b);
        sim.mass.swap(a, b);
        sim.acc.swap(a, b);
        sim.mass_solution.swap(a, b);
    }
    for (k, &(x, v)) in step.crossed_state.iter().enumerate() {
        sim.pos[b0 + k] = x;
        sim.vel[b0 + k] = v;
    }
    let start = b0 + step.crossed.len();
    let inlets = sim.inlets.as_ref().expect("checked above");
    let kept = inlets.buffer.len() - step.spawned.len();
    for j in 0..kept {
        sim.pos[start + j] = inlets.buffer[j].x;
        sim.vel[start + j] = inlets.velocity(j, t);
        sim.rho[start + j] = inlets.rho0;
    }
    if step.crossed.is_empty() && step.spawned.is_empty() {
        return;
    }
    let nf = sim.n_fluid;
    let rho0 = inlets.rho0;
    let new = step.spawned.len();
    sim.pos.splice(nf..nf, step.spawned.iter().map(|p| p.x));
    sim.vel.splice(nf..nf, step.spawned.iter().map(|p| p.v));
    sim.rho.splice(nf..nf, std::iter::repeat_n(rho0, new));
    sim.mass.splice(nf..nf, step.spawned.iter().map(|p| p.mass));
    sim.n_fluid += new;
    sim.acc.resize(sim.n_fluid, V2::zeros());
    sim.mass_solution.resize(sim.n_fluid, V2::zeros());
    sim.resize_work_buffers();
}

#[cfg(test)]
mod tests {
    use crate::scene::{InletSpec, MaterialSection, MethodSection, RunSection, Scene};

    /// A free jet from a gate 10 dx wide at 2 m/s, no walls, no gravity.
    fn jet() -> Scene {
        let dx = 1e-3;
        Scene::new(
            RunSection::new(0.01, 0.001),
            MethodSection::new(dx),
            MaterialSection::new(1000.0, 20.0, 0.0),
        )
        .with_gravity([0.0, 0.0])
        .with_inlet(InletSpec::new([0.0, 0.0], [0.01, 0.0], [0.0, 2.0]))
    }

    /// The mass that has entered is the particle count times the particle mass, and the
    /// particle count is the columns times the layers that have crossed: layer j (from 0)
    /// crosses after moving (j + ½) dx, so after a displacement D, ⌊D/dx + ½⌋ per column.
    #[test]
    fn the_inflow_is_the_gate_flux_to_round_off() {
        let scene = jet();
        let mut sim = scene.build().unwrap();
        let (dx, u, width) = (1e-3, 2.0, 0.01);
        let inlets = sim.inlets().unwrap();
        let columns = inlets.columns.len();
        assert_eq!(columns, 10);
        let m = inlets.columns[0].mass;
        assert!((m - 1000.0 * dx * dx).abs() <= 4.0 * f64::EPSILON * m);
        let rate = inlets.mass_rate();
        assert!((rate - 1000.0 * u * width).abs() <= 16.0 * f64::EPSILON * rate);
        let buffer0 = sim.n_buffer();
        let mut checked = 0;
        while sim.time < 0.006 {
            sim.step().unwrap();
            let d = u * sim.time;
            let layers = (d / dx + 0.5).floor();
            // away from a crossing (round-off in the position could go either way there)
            if ((d / dx + 0.5) - layers).min(layers + 1.0 - (d / dx + 0.5)) > 1e-6 {
                let i = sim.inlets().unwrap();
                let expected = columns as u64 * layers as u64;
                assert_eq!(i.injected, expected, "t = {}", sim.time);
                assert_eq!(sim.fluid_end() as u64, expected);
                // the inlet block keeps its layers: a layer crosses half a spacing before the
                // next is spawned
                let b = sim.n_buffer();
                assert!(
                    b == buffer0 || b == buffer0 - columns,
                    "{b} inlet particles"
                );
                let mass = sim.diagnostics().mass;
                let exact = expected as f64 * m;
                assert!((mass - exact).abs() <= 4.0 * expected as f64 * f64::EPSILON * exact);
                assert!(
                    (i.injected_mass - exact).abs() <= 4.0 * expected as f64 * f64::EPSILON * exact
                );
                checked += 1;
            }
        }
        assert!(checked > 100);
        // the jet leaves the gate at the inflow speed
        let d = sim.diagnostics();
        assert!(d.momentum[1] > 0.0 && d.max_speed < 1.5 * u, "{d:?}");
    }
}
