//! Verification cases: scene builders with their metrics and exact solutions. The same case
//! serves `cargo test` gates, the convergence studies, the report and the benchmarks.

pub mod cloud;
pub mod dam_break;
pub mod elliptical_drop;
pub mod hydrostatic;
pub mod uniform_pressure;

/// Monaghan's artificial viscosity α of the stabilised configuration the studies gate on. The
/// paper's scheme (α = 0) grows particle-scale modes under gravity (a hydrostatic column after
/// ≈ 1 s) and blows up at wall impacts; the studies show it beside the stabilised runs.
pub const STABILISER_ALPHA: f64 = 0.1;

/// δ of the δ-SPH density diffusion in the studies' variant rows that show its effect (the value
/// of Antuono et al. 2010). The gated configurations do not use it.
pub const DIFFUSION_DELTA: f64 = 0.1;

/// β of the hourglass control in the studies' variant rows that show it in place of the
/// artificial viscosity (`method.hourglass`). The gated configurations do not use it.
pub const HOURGLASS_BETA: f64 = 0.5;

/// h/dx of the wall studies: 1.3 for the kernels of support 2h, 1.0 for those of support 3h
/// (quintic spline, truncated Gaussian), about the same neighbour count for both.
pub fn h_over_dx(kernel: galsph::kernel::KernelKind) -> f64 {
    if kernel.support() >= 3.0 {
        1.0
    } else {
        1.3
    }
}
