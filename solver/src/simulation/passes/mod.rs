//! The passes of one step, one file each, in the order [`super::step`] runs them:
//!
//! | pass | computes | paper |
//! |---|---|---|
//! | [`neighbours`] | neighbour rows (support + skin), rebuilt when a particle has moved half the skin | |
//! | [`wall_state`] | pressure, density and velocity of the wall nodes from the fluid (Adami et al. 2012); with `method.wall_velocities = "after_kick"` (the default), the velocities again after the kick (and from v* with viscosity) | §3.2 |
//! | [`shape_functions`] | volumes V = M/ρ, body-force weights ρV, shape functions N_j(x_k), ∇N_j(x_k) | eq. 1–10 |
//! | [`stress`] | pressure p_k and, with viscosity, σ_k = −p_k I + 2μ d′_k | eq. 14–16 |
//! | [`internal_force`] | f_i = −Σ_k σ_k ∇N_i(x_k) V_k with the body force and the boundary term of [`body_and_boundary`], a_i = f_i / M_i | eq. 32–33 |
//! | [`symmetric_sph`] | instead of the two Galerkin forms for `symmetric_sph`: a_i = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j²) ∇_i W_ij + g, D_i = Σ_j m_j v_ij·∇_i W_ij, v̂ = v | — |
//! | [`mass_treatment`] | the row-sum or consistent mass matrix instead of M_i | eq. 30–31 |
//! | [`stabilisers`] | artificial viscosity and hourglass control (after the forces) and δ-SPH density diffusion (after continuity), when a scene asks | not in the paper |
//! | [`hourglass_adjoint`] | the hourglass control's adjoint part, with `method.hourglass_form = "adjoint"` | not in the paper |
//! | [`time_step`] | Δt = min(CFL·h / max(c + \|v\|), C_ν h²/ν, C_a √(h/max\|a\|)) | eq. 37–38 |
//! | [`leapfrog`] | v^{k+½} (kick), ρ^{k+1} and x^{k+1} (drift) | eq. 34–36 |
//! | [`velocity_gradient`] | l_k, the continuity rate D_i = −ρ_i div v_i and v̂_i = Σ_j v_j N_j(x_i) | eq. 29, 36 |
//! | [`shifting`] | particle shifting δr_i down the concentration gradient, tangential at a free surface, with the Taylor correction of ρ and v, when a scene asks | not in the paper |
//! | [`inlet_particles`] | inlet particles put back on their prescribed paths; those past their gate become fluid, new ones spawned behind | — |
//! | [`wall_penetrations`] | fluid particles behind a wall line, counted before any correction | |
//! | [`state_checks`] | non-finite or non-positive state, particles out of the domain | |
//! | [`energy_budget`] | the energy each non-conservative term takes out, when a scene asks (hooks in the passes above) | |
//!
//! The safeguards that are not in the paper are listed in [`super::safeguards`].
//!
//! Every pass is a parallel loop over particles that writes only its own particle, so results
//! are bitwise identical for any number of threads.

/// What the passes read the shape functions from, borrowed field by field from the simulation
/// (so that a pass can write another field while it reads them).
macro_rules! shapes {
    ($sim:expr) => {
        $crate::simulation::shapes::Shapes {
            nbrs: &$sim.nbrs,
            sf: &$sim.sf,
            transpose: &$sim.transpose,
            positions: &$sim.pos,
            periodic: $sim.params.periodic,
            volumes: &$sim.vol,
            radial: &$sim.radial,
        }
    };
}

pub mod body_and_boundary;
pub mod energy_budget;
pub mod hourglass_adjoint;
pub mod inlet_particles;
pub mod internal_force;
pub mod leapfrog;
pub mod mass_treatment;
pub mod neighbours;
pub mod shape_functions;
pub mod shifting;
pub mod stabilisers;
pub mod state_checks;
pub mod stress;
pub mod symmetric_sph;
pub mod time_step;
pub mod velocity_gradient;
pub mod wall_penetrations;
pub mod wall_state;
