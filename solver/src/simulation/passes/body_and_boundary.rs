//! The body force and the boundary term of eq. 33, per pair of the force gather
//! ([`super::internal_force`]):
//!
//! - body force Σ_k N_i(x_k) ρ_k g V_k: the weight of node i is accumulated as
//!   Σ_k N_i(x_k) (ρ_k V_k) and multiplied by g once per node;
//! - boundary term of the paper's particle walls Σ_w N_i(x_w) σ_w n_w A_w, with n_w the
//!   fluid's outward normal (into the wall's fluid side as stored, so the term enters with the
//!   sign below) and A_w the boundary length per unit depth of wall node w.

use crate::simulation::V2;

/// N_i(x_w) n_w A_w of a wall node with normal `normal`, measure `measure` (m) and shape
/// function value `n` = N_i(x_w).
#[inline(always)]
pub(in crate::simulation) fn boundary_weight(normal: V2, n: f64, measure: f64) -> V2 {
    normal * (n * measure)
}

/// The body force g Σ_k N_i(x_k) ρ_k V_k of node i from its accumulated `weight` (kg/m).
#[inline(always)]
pub(in crate::simulation) fn body_force(g: V2, weight: f64) -> V2 {
    g * weight
}
