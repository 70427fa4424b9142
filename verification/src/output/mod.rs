//! What `galsph run` writes: VTK particle frames (arrays appended raw, [`vtu`]) with a ParaView `.pvd` time-series index,
//! `diagnostics.csv`, optional CSV frames, and `summary.json`. Every file is written whole: to a
//! temporary name first, then renamed, so an interrupted run never leaves a truncated file.

mod frames;
pub mod vtu;

pub use frames::{frame_csv, frame_vtu, pvd_index, FrameData};

/// The current state of `sim` as frame data.
pub fn frames_data(sim: &galsph::simulation::Simulation) -> FrameData<'_> {
    FrameData {
        pos: &sim.pos,
        vel: &sim.vel,
        rho: &sim.rho,
        mass: &sim.mass,
        fluid_end: sim.fluid_end(),
        n_fluid: sim.n_fluid,
    }
}

use crate::report::write_atomic;
use galsph::simulation::Diagnostics;
use std::path::Path;

/// Header of `diagnostics.csv` (SI units; energies in J per metre of depth in 2D). The last eight
/// columns are the energy budget (`run.energy_budget`): what viscosity and each stabiliser have
/// taken out since t = 0, kinetic + potential + elastic + those, the work the walls have done
/// on the fluid (which an energy-neutral wall would not do; NaN for symmetric SPH, whose wall
/// work is not counted), and the work of the body force beyond M g (its nodal quadrature and
/// eq. 36's drift): kinetic + potential + elastic + dissipated − the two works should stay at
/// its initial value to the time integration's error. All eight NaN when the scene keeps no
/// budget.
pub const DIAGNOSTICS_HEADER: &str = "t_s,step,dt_s,mass_kg,momentum_x_kg_m_s,momentum_y_kg_m_s,kinetic_J,potential_J,elastic_J,max_speed_m_s,rho_min_kg_m3,rho_max_kg_m3,angular_momentum_kg_m2_s,kappa_worst,kappa_p99,dissipated_viscous_J,dissipated_artificial_viscosity_J,dissipated_hourglass_J,dissipated_density_diffusion_J,dissipated_shifting_J,energy_with_dissipation_J,wall_work_J,body_force_work_J";

/// One CSV row of diagnostics.
pub fn diagnostics_row(d: &Diagnostics) -> String {
    let budget = match d.dissipation {
        Some(b) => [
            b.viscous,
            b.artificial_viscosity,
            b.hourglass,
            b.density_diffusion,
            b.shifting,
            d.kinetic + d.potential + d.elastic + b.total(),
            d.wall_work.unwrap_or(f64::NAN),
            d.body_force_work.unwrap_or(f64::NAN),
        ],
        None => [f64::NAN; 8],
    }
    .map(|x| format!("{x:.12e}"))
    .join(",");
    format!(
        "{:.9e},{},{:.6e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.6e},{:.9e},{:.9e},{:.12e},{:.6e},{:.6e},{budget}",
        d.time,
        d.step,
        d.dt,
        d.mass,
        d.momentum[0],
        d.momentum[1],
        d.kinetic,
        d.potential,
        d.elastic,
        d.max_speed,
        d.rho_min,
        d.rho_max,
        d.angular_momentum,
        d.kappa_worst,
        d.kappa_p99
    )
}

/// Writes `text` to `path` whole.
pub fn write_text(path: &Path, text: &str) -> Result<(), String> {
    write_atomic(path, text.as_bytes()).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
