//! The nodal quadrature of the Galerkin pressure force at a free surface, measured on the
//! hydrostatic column at t = 0 (its state from eq. 17, a linear pressure that vanishes at the
//! surface, which linear MLS reproduces exactly): the vertical acceleration of each of the top
//! rows, and what a constant-order variationally consistent correction (VCI, Chen, Hillman &
//! Rüter, IJNME 95, 2013) would make of it.
//!
//! Nodal integration replaces ∫ ∇N_i p dΩ (eq. 32) by Σ_k ∇N_i(x_k) p_k V_k. In the bulk of a
//! lattice the divergence identity Σ_k ∇N_i(x_k) V_k = ∮ N_i n dΓ = 0 holds to round-off; in
//! the rows whose support reaches the surface the integrand changes on the particle scale and
//! the sum is off. The constant VCI replaces ∇N_i by ∇N_i + ξ_i N_i with
//! ξ_i = (b_i − g_i)/m_i, g_i = Σ_k ∇N_i(x_k) V_k, m_i = Σ_k N_i(x_k) V_k and b_i the surface
//! integral ∮ N_i n dΓ, so the pressure force becomes f_i − (g_i − b_i) p̄_i with
//! p̄_i = Σ_k N_i(x_k) p_k V_k / m_i (the particle-wall correction of the force pass is this
//! with b_i = 0, the walls' own term included in g_i). A free surface has no boundary
//! quadrature; here b_i is taken on the known flat surface half a spacing above the top row,
//! one point per top-row particle, N_i there from the row's first-order Taylor expansion,
//! b_i = Σ_s [N_i(x_s) + ½dx ∂_z N_i(x_s)] dx e_z. The b_i that would make node i exact is also
//! recorded: b_i = g_i + M_i a_i / p̄_i.

use crate::cases::hydrostatic::ColumnCase;
use galsph::scene::InitialDensity;

/// The mean over one row of the column's nodes, away from the walls.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct RowForce {
    /// Rows below the top one (0 = the top row).
    pub row: usize,
    /// Nodes averaged.
    pub nodes: usize,
    /// The vertical acceleration a_z / g of the scheme (0 exact).
    pub accel_over_g: f64,
    /// a_z / g with the constant VCI and the surface quadrature above.
    pub vci_over_g: f64,
    /// g_i,z / dx = Σ_k ∂_z N_i(x_k) V_k / dx.
    pub divergence_over_dx: f64,
    /// The surface quadrature's b_i,z / dx.
    pub surface_integral_over_dx: f64,
    /// The b_i,z / dx that would make the node exact.
    pub exact_target_over_dx: f64,
    /// The largest |g_i| / dx over the row's nodes (0 to round-off in the bulk).
    pub max_divergence_over_dx: f64,
}

/// The top `rows` rows of `case` at t = 0 with the initial densities of `profile` (nodes in the
/// middle third of the tank, whose supports hold no wall node).
pub fn surface_rows(case: &ColumnCase, profile: InitialDensity, rows: usize) -> Vec<RowForce> {
    let mut scene = case.scene();
    for region in &mut scene.fluids {
        region.initial_density = Some(profile);
    }
    let mut sim = scene.build().expect("the column scene is valid");
    let acc = sim
        .accelerations()
        .expect("the column's zero-length step runs");
    let (dx, nf) = (case.dx(), sim.n_fluid);
    let top = (0..nf).map(|i| sim.pos[i].y).fold(f64::MIN, f64::max);
    let (nbrs, sf) = (sim.neighbours(), sim.shape_functions());
    let vol: Vec<f64> = (0..nf).map(|k| sim.mass[k] / sim.rho[k]).collect();
    let p: Vec<f64> = (0..nf).map(|k| sim.params.pressure(sim.rho[k])).collect();
    // per node i, summed over the rows of its neighbours k: g_i,z, m_i, m_i p̄_i, b_i,z
    let mut sums = vec![[0.0f64; 4]; nf];
    for k in 0..nf {
        let surface = (sim.pos[k].y - top).abs() < 0.1 * dx;
        for (slot, &i) in (nbrs.offsets[k]..).zip(nbrs.row(k)) {
            let i = i as usize;
            if i >= nf {
                continue;
            }
            let (n, grad) = (sf.n[slot], sf.grad[slot]);
            let s = &mut sums[i];
            s[0] += grad.y * vol[k];
            s[1] += n * vol[k];
            s[2] += n * p[k] * vol[k];
            if surface {
                s[3] += (n + 0.5 * dx * grad.y) * dx;
            }
        }
    }
    let mut out: Vec<RowForce> = (0..rows)
        .map(|row| RowForce {
            row,
            ..RowForce::default()
        })
        .collect();
    for i in 0..nf {
        let x = sim.pos[i];
        let row = ((top - x.y) / dx + 0.5).floor() as usize;
        if x.x < case.width / 3.0 || x.x > 2.0 * case.width / 3.0 || row >= rows {
            continue;
        }
        let [g, m, mp, b] = sums[i];
        let p_bar = mp / m;
        let r = &mut out[row];
        r.nodes += 1;
        let a = acc[i].y;
        r.accel_over_g += a / case.g;
        r.vci_over_g += (a - (g - b) * p_bar / sim.mass[i]) / case.g;
        r.divergence_over_dx += g / dx;
        r.surface_integral_over_dx += b / dx;
        r.exact_target_over_dx += (g + a * sim.mass[i] / p_bar) / dx;
        r.max_divergence_over_dx = r.max_divergence_over_dx.max(g.abs() / dx);
    }
    for r in &mut out {
        let n = r.nodes.max(1) as f64;
        r.accel_over_g /= n;
        r.vci_over_g /= n;
        r.divergence_over_dx /= n;
        r.surface_integral_over_dx /= n;
        r.exact_target_over_dx /= n;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use galsph::approx::ApproxKind;
    use galsph::kernel::KernelKind;
    use galsph::walls::WallTreatment;

    /// Below the rows whose support reaches the surface the divergence identity holds to
    /// round-off and the hydrostatic balance to the model's: eq. 17's densities leave the
    /// weight unbalanced by (ρ − ρ₀)/ρ₀ ≈ g(H − z)/c₀², the weakly compressible equilibrium
    /// balances it to the quadrature of a pressure that is no longer quite linear. So what the
    /// report shows in the top rows is the surface's alone.
    #[test]
    fn the_bulk_rows_keep_the_divergence_identity_and_the_balance() {
        for res in [10, 20] {
            let case = ColumnCase::standard(
                res,
                ApproxKind::MlsLinear,
                KernelKind::CubicSpline,
                WallTreatment::Dummy,
            );
            let model = case.g * case.depth / case.c0.powi(2);
            let eq17 = surface_rows(&case, InitialDensity::Hydrostatic, 8);
            let balanced = surface_rows(&case, InitialDensity::Equilibrium, 8);
            for (r, b) in eq17.iter().zip(&balanced) {
                assert!(r.nodes > 0, "{r:?}");
                if r.row >= 4 {
                    // the support radius is 2.6 dx: row 4 sees no row the surface cuts
                    assert!(r.max_divergence_over_dx < 1e3 * f64::EPSILON, "{r:?}");
                    let depth = (r.row as f64 + 0.5) * case.dx();
                    let short = case.g * depth / case.c0.powi(2);
                    assert!(
                        (r.accel_over_g + short).abs() < 0.2 * short,
                        "eq. 17: {r:?}"
                    );
                    assert!(b.accel_over_g.abs() < 1e-3 * model, "equilibrium: {b:?}");
                }
            }
        }
    }
}
