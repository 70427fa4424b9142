//! The safeguards of the step that the paper does not have, in one place.
//!
//! Each is a named function called by one pass, and each has a scene key in `[safeguards]` that
//! switches it on or off (all but the wall clearance default on; the stabilisers that are also
//! not in the paper are physics passes chosen in `[method]`, see [`super::passes::stabilisers`]
//! and [`crate::scene::Scheme`]).
//!
//! | safeguard | what it does | why | scene key | default | acts in |
//! |---|---|---|---|---|---|
//! | Shepard fallback | a row whose moment matrix is singular, or has κ > `safeguards.condition_limit` ([`CONDITION_LIMIT`] by default), is replaced by Shepard functions, and counted ([`super::Counters::fallback_rows`]) | a node with too few or collinear neighbours (spray, a corner, a jet tip) would otherwise stop the run, or blow up from its ill-conditioned gradients | `safeguards.shepard_fallback`, `safeguards.condition_limit` | on, κ limit 1e4; off stops the run at the first such row | [`super::passes::shape_functions`] |
//! | dry dummies weightless | a dummy particle whose extrapolated pressure is not positive carries no body weight ([`dummy_body_weight`]) | dummies are ghost fluid whose weight balances the hydrostatic part of their pressure; above a free surface there is none to balance | `safeguards.dry_dummies_weightless` | on | [`super::passes::shape_functions`] |
//! | wall tension floor | the pressure extrapolated to a wall node is clamped to p ≥ 0 ([`wall_pressure`]), whatever `method.negative_pressure` says; with `wall_mirrors_tension`, only where the node faces no fluid (no fluid node within [`super::passes::wall_state::FACING`] dx of its mirror point), so that a node facing fluid mirrors it, tension included | a wall does not pull on the fluid: above a free surface that meets a wall the extrapolation gives tension. Clamped everywhere, a lid's dummies take p = 0 where the fluid under it is at a slight tension: a tank full to its lid at rest blows up within 3 s (H/dx = 20), and holds with `wall_mirrors_tension` (tested) | `safeguards.wall_tension_floor`, `safeguards.wall_mirrors_tension` | on; mirroring off (it costs the mould filling at c₀ = 1000 m/s and stable CFL in the stability map, see the README) | [`super::passes::wall_state`] |
//! | particle-wall consistency correction | the force on a fluid node with a particle-wall node within its support is corrected so that a uniform pressure gives none ([`WallConsistency`], with the limited [`reference_pressure`] ≥ 0) | the eq. 33 boundary quadrature does not match the nodal quadrature of the domain term: 0.12 p/(ρ dx) in the uniform-pressure patch test without it | `safeguards.particle_wall_correction` | on (particle walls only) | [`super::passes::internal_force`] |
//! | splash tension release | a fluid particle the particle shift finds isolated (its surface indicator λ below [`crate::physics::shifting::ISOLATED`]: a splash, a droplet) carries no tension: its density is raised to ρ₀ where it is below ([`splash_density`]), and counted ([`super::Counters::splash_releases`]) | a particle in flight keeps the tension of eq. 16 as its neighbours leave, and its density falls through zero (the mould slug of `scenes/` did so at t = 1.1 ms) | `safeguards.splash_tension_release` | on; acts where the shift runs, which computes λ | [`super::passes::shifting`] |
//! | wall clearance | a fluid particle that ends a step closer than dx/4 to a wall line, or up to a support radius behind it, is put back at dx/4 and its velocity into the wall removed; counted ([`super::Counters::wall_corrections`]) | without a particle shift the wall treatments alone let thin fast layers reach a wall; the recommended scheme's walls hold without it, and the studies gate them with it off | `safeguards.wall_clearance` | off | [`wall_clearance`], after the drift |
//!
//! Not switchable, because there is nothing else to do: a wall node with no fluid node in its
//! support gets p = 0, ρ = ρ₀ and v = 0 ([`super::passes::wall_state`]).

use super::{Simulation, StepError, CLEARANCE, V2};
use crate::par::ROW_BLOCK;
use rayon::prelude::*;

/// The `[safeguards]` switches of a scene (each `true` = on, the default but for the wall
/// clearance and the wall's mirrored tension). See the module table for what each does.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Safeguards {
    /// Singular rows fall back to Shepard functions (counted); off: such a row stops the run.
    pub shepard_fallback: bool,
    /// κ(M) above which a row falls back, with the fallback on ([`CONDITION_LIMIT`] by
    /// default; ≥ 1, `inf` for singular rows only).
    pub condition_limit: f64,
    /// Dummy particles without pressure carry no body weight.
    pub dry_dummies_weightless: bool,
    /// The pressure extrapolated to wall nodes is clamped to p ≥ 0.
    pub wall_tension_floor: bool,
    /// With the tension floor on, a wall node that faces fluid mirrors it, tension included
    /// (only the nodes facing none are clamped); off by default.
    pub wall_mirrors_tension: bool,
    /// The particle-wall boundary-consistency correction of the force pass.
    pub particle_wall_correction: bool,
    /// Isolated particles carry no tension (counted in [`super::Counters::splash_releases`]).
    pub splash_tension_release: bool,
    /// The wall clearance constraint (counted in [`super::Counters::wall_corrections`]); off
    /// by default.
    pub wall_clearance: bool,
}

impl Default for Safeguards {
    fn default() -> Self {
        Self {
            shepard_fallback: true,
            condition_limit: CONDITION_LIMIT,
            dry_dummies_weightless: true,
            wall_tension_floor: true,
            wall_mirrors_tension: false,
            particle_wall_correction: true,
            splash_tension_release: true,
            wall_clearance: false,
        }
    }
}

impl Safeguards {
    /// The names (scene keys under `[safeguards]`) of the safeguards that are switched on.
    pub fn active(&self) -> Vec<&'static str> {
        [
            ("shepard_fallback", self.shepard_fallback),
            ("dry_dummies_weightless", self.dry_dummies_weightless),
            ("wall_tension_floor", self.wall_tension_floor),
            ("wall_mirrors_tension", self.wall_mirrors_tension),
            ("particle_wall_correction", self.particle_wall_correction),
            ("splash_tension_release", self.splash_tension_release),
            ("wall_clearance", self.wall_clearance),
        ]
        .into_iter()
        .filter_map(|(name, on)| on.then_some(name))
        .collect()
    }
}

/// κ(M) above which a row falls back to Shepard functions, with the Shepard fallback on, by
/// default: 1e4, against κ ≈ 7 for a full lattice row (cubic spline, h = 1.3 dx, W_V). The
/// tuning rule's choice, the largest of {1e2, 1e3, 1e4, ∞} with which every tuning case runs
/// through (`reports/tuning/`): without a limit the mould's jet at w/dx = 10 collapses its Δt.
/// It was 1e3, chosen on the wall impact alone.
pub const CONDITION_LIMIT: f64 = 1e4;

/// The conditioning limit of the shape-function rows: `safeguards.condition_limit` with the
/// Shepard fallback on; none with it off (the paper's rows, used as they come, singular ones
/// stop the run).
pub(super) fn condition_limit(safeguards: &Safeguards) -> f64 {
    if safeguards.shepard_fallback {
        safeguards.condition_limit
    } else {
        f64::INFINITY
    }
}

/// Splash tension release: the density of an isolated fluid particle, raised to ρ₀ where it is
/// below and the safeguard is on, and whether it was raised.
#[inline]
pub(super) fn splash_density(rho: f64, rho0: f64, release: bool) -> (f64, bool) {
    if release && rho < rho0 {
        (rho0, true)
    } else {
        (rho, false)
    }
}

/// Shepard fallback: with the safeguard off, a step whose shape-function pass had to fall back
/// on `fallbacks` rows stops the run.
pub(super) fn check_fallback_rows(sim: &Simulation, fallbacks: u64) -> Result<(), StepError> {
    if fallbacks == 0 || sim.params.safeguards.shepard_fallback {
        return Ok(());
    }
    Err(StepError {
        step: sim.steps,
        time: sim.time,
        particle: None,
        what: format!(
            "{fallbacks} shape-function rows had a singular moment matrix (the Shepard fallback \
             is off)"
        ),
        hint: "safeguards.shepard_fallback, method.h_over_dx",
    })
}

/// Body weight ρV of a dummy node with extrapolated pressure `p`: dummies are ghost fluid whose
/// weight balances the hydrostatic part of their pressure gradient, so with the safeguard on a
/// dummy without pressure carries none.
#[inline]
pub(super) fn dummy_body_weight(p: f64, weight: f64, dry_weightless: bool) -> f64 {
    if p > 0.0 || !dry_weightless {
        weight
    } else {
        0.0
    }
}

/// The pressure a wall node takes from the extrapolated value `p`: clamped to p ≥ 0 with the
/// wall tension floor on (a wall does not pull on the fluid).
#[inline]
pub(super) fn wall_pressure(p: f64, tension_floor: bool) -> f64 {
    if tension_floor {
        p.max(0.0)
    } else {
        p
    }
}

/// The uniform part of the pressure around a node next to a particle wall, for the boundary
/// consistency correction of the force pass, from the N_i-weighted mean and the least pressure
/// of its row: the mean where the pressure varies little against it (deep in the fluid, where
/// a uniform pressure is what the correction must cancel), tending to the least one, and zero,
/// where the row reaches a free surface (p → 0 there). There the residual r_i also holds the
/// free surface's own ∮ N_i n dΓ, which the paper's traction-free surface leaves out on purpose,
/// and subtracting the mean pressure times it pushed surface particles next to a wall hard
/// enough to break the wall impact and the Wendland C2 column. The blend,
/// p_min + (p_min/p̄)(p̄ − p_min), is a limiter, not in the paper: with the mean alone the
/// column (H/dx = 40, cubic spline) had a 6.6 % L2 pressure error and the Wendland C2 column
/// and the wall impact blew up; with the least alone all ran but the error was 37 % (measured
/// while the correction still covered the neighbour rows' reach; with the blend it was 7.2 %
/// then, 4.6 % now that it covers the support).
pub(super) fn reference_pressure(mean: f64, least: f64) -> f64 {
    let least = least.max(0.0);
    if mean > least {
        least + least / mean * (mean - least)
    } else {
        mean.max(0.0)
    }
}

/// The particle-wall boundary-consistency correction of one fluid node i, accumulated over its
/// row by the force pass.
///
/// Consistency of the boundary quadrature with the domain quadrature, a correction the paper
/// does not make (the constant case of the variationally consistent integration of Chen,
/// Hillman & Rüter 2013, IJNME 95:387). With one layer of wall particles,
/// r_i = Σ_k ∇N_i(x_k) V_k + Σ_w N_i(x_w) n_w A_w (n_w into the fluid) is not the zero that
/// ∫∇N_i dΩ = ∮ N_i n dΓ demands, and a uniform pressure p pushes node i by p r_i, of order
/// p/dx (0.12 p/(ρ dx) in the uniform-pressure patch test). Shifting the test-function gradient
/// of i by a constant times N_i so that r_i vanishes subtracts p_ref r_i, with p_ref the
/// uniform part of the pressure around i ([`reference_pressure`]). Applied only to nodes with a
/// wall node within their support (|x_i − x_w| < the support radius, not the neighbour rows'
/// reach, so that the result does not depend on the skin): the interior keeps Σ_i f_i = 0.
/// Nodes one hop further also see the walls through their neighbours' rows (their patch
/// residual stays 0.005 p/(ρ dx), like dummy walls); correcting them too zeroes the patch test
/// but reaches further into the free surface next to a wall, and the hydrostatic column failed
/// sooner.
#[derive(Clone, Copy)]
pub(super) struct WallConsistency {
    /// Some wall node lies within the support of N_i.
    touches: bool,
    /// r_i over the support.
    residual: V2,
    /// Σ N_i(x_k) V_k, Σ p_k N_i(x_k) V_k and min p_k over the support.
    n_vol: f64,
    p_bar: f64,
    p_min: f64,
}

impl WallConsistency {
    pub(super) fn new() -> Self {
        Self {
            touches: false,
            residual: V2::zeros(),
            n_vol: 0.0,
            p_bar: 0.0,
            p_min: f64::INFINITY,
        }
    }

    /// A wall node's boundary term N_i(x_w) n_w A_w (`nda`), within the support or not.
    #[inline(always)]
    pub(super) fn add_wall(&mut self, nda: V2, within_support: bool) {
        self.residual += nda;
        self.touches |= within_support;
    }

    /// A fluid node k within the support: ∇N_i(x_k) V_k, N_i(x_k) V_k and its pressure.
    #[inline(always)]
    pub(super) fn add_fluid(&mut self, grad_vol: V2, n_vol: f64, p: f64) {
        self.residual += grad_vol;
        self.n_vol += n_vol;
        self.p_bar += p * n_vol;
        self.p_min = self.p_min.min(p);
    }

    /// The support met tension or no pressure, so [`reference_pressure`] clamped towards zero.
    #[inline(always)]
    pub(super) fn meets_tension(&self) -> bool {
        self.p_min < 0.0 || self.p_bar <= 0.0
    }

    /// The force to subtract from node i, when the node needs the correction.
    #[inline(always)]
    pub(super) fn correction(&self) -> Option<V2> {
        (self.touches && self.n_vol > 0.0)
            .then(|| self.residual * reference_pressure(self.p_bar / self.n_vol, self.p_min))
    }
}

/// Wall clearance: a fluid particle near a wall that came closer than dx/4 to a wall line (or
/// up to a support radius behind it) is put back and its velocity towards the wall removed;
/// the moves are counted. Only the particles with a wall node in their row can be concerned
/// before the next rebuild.
pub(super) fn wall_clearance(sim: &mut Simulation, radius: f64) {
    if !sim.params.safeguards.wall_clearance {
        return;
    }
    // the free fluid only: the inlet particles' positions are prescribed
    let nf = sim.fluid_end();
    let (clearance, band) = (CLEARANCE * sim.params.dx, radius);
    let (walls, near) = (&sim.walls, &sim.near_wall);
    sim.counts.wall_corrections += sim.pos[..nf]
        .par_iter_mut()
        .zip(&mut sim.vel[..nf])
        .zip(&near[..nf])
        .with_min_len(ROW_BLOCK)
        .map(|((x, v), &near)| u64::from(near && walls.keep_clear(x, v, clearance, band)))
        .sum::<u64>();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The limiter of the particle-wall correction: the mean where the row's pressure is
    /// uniform, zero where it reaches p = 0 (a free surface) or tension, in between otherwise,
    /// and never above the mean.
    #[test]
    fn reference_pressure_is_the_mean_when_uniform_and_zero_at_a_free_surface() {
        assert_eq!(reference_pressure(1.0e4, 1.0e4), 1.0e4);
        assert_eq!(reference_pressure(500.0, 0.0), 0.0);
        assert_eq!(reference_pressure(500.0, -20.0), 0.0);
        assert_eq!(reference_pressure(-10.0, -20.0), 0.0);
        // deep in a column: p varies by ±ρ g h around the mean, the reference stays within
        // (Δp)²/p̄ of the mean
        let (mean, least) = (9.8e3, 9.8e3 - 250.0);
        let r = reference_pressure(mean, least);
        assert!(least < r && r < mean);
        assert!((mean - r - 250.0 * 250.0 / mean).abs() <= 1e3 * f64::EPSILON * mean);
    }

    #[test]
    fn switched_off_safeguards_leave_the_values_alone() {
        assert_eq!(wall_pressure(-3.0, true), 0.0);
        assert_eq!(wall_pressure(-3.0, false), -3.0);
        assert_eq!(dummy_body_weight(0.0, 2.0, true), 0.0);
        assert_eq!(dummy_body_weight(0.0, 2.0, false), 2.0);
        assert_eq!(dummy_body_weight(1.0, 2.0, true), 2.0);
        let all = Safeguards::default();
        assert_eq!(
            all.active().len(),
            5,
            "all but the wall clearance are on by default"
        );
        assert_eq!(splash_density(990.0, 1000.0, true), (1000.0, true));
        assert_eq!(splash_density(990.0, 1000.0, false), (990.0, false));
        assert_eq!(splash_density(1010.0, 1000.0, true), (1010.0, false));
        let none = Safeguards {
            shepard_fallback: false,
            condition_limit: CONDITION_LIMIT,
            dry_dummies_weightless: false,
            wall_tension_floor: false,
            wall_mirrors_tension: false,
            particle_wall_correction: false,
            splash_tension_release: false,
            wall_clearance: false,
        };
        assert!(none.active().is_empty());
    }

    /// A uniform pressure around a node with a wall in its support: the correction is the
    /// residual times that pressure; with no wall within the support there is none.
    #[test]
    fn wall_consistency_cancels_a_uniform_pressure() {
        let mut c = WallConsistency::new();
        c.add_fluid(V2::new(0.25, -1.0), 0.5, 1e4);
        c.add_fluid(V2::new(-0.25, 0.5), 0.5, 1e4);
        assert!(c.correction().is_none(), "no wall node within the support");
        c.add_wall(V2::new(0.0, 0.25), true);
        let f = c.correction().expect("corrected");
        assert_eq!(f, V2::new(0.0, -0.25) * 1e4);
    }
}
