//! The defaults of every optional key, in one place.

use super::*;

/// The Courant number of eq. 37 of every approximation but quadratic MLS: **tuned**
/// (`galsph report tuning`, `docs/defaults.md`) on the default scheme (linear MLS). It was
/// 0.2, not tuned.
pub const CFL: f64 = 0.5;
/// The Courant number of quadratic MLS: the former default, not tuned (no tuning case runs
/// quadratic MLS). The stability map finds its largest stable Courant number at 0.19–0.47 on
/// its cases, below the linear approximations' 0.84–1 (`reports/stability/`).
pub const QUADRATIC_CFL: f64 = 0.2;
pub const H_OVER_DX: f64 = 1.3;
pub const GAMMA: f64 = 7.0;
pub const DT_FLOOR: f64 = 1e-12;
pub const KERNEL: KernelKind = KernelKind::CubicSpline;
pub const APPROXIMATION: ApproxKind = ApproxKind::MlsLinear;
pub const WEIGHTING: WeightingKind = WeightingKind::Volume;
pub const WALLS: WallTreatment = WallTreatment::Dummy;
pub const GRAVITY: [f64; 2] = [0.0, -9.81];
/// The domain defaults to the bounding box of fluid and walls grown by this fraction of its
/// size on every side.
pub const DOMAIN_MARGIN: f64 = 0.5;
pub fn kernel() -> KernelKind {
    KERNEL
}
pub fn approximation() -> ApproxKind {
    APPROXIMATION
}
pub fn weighting() -> WeightingKind {
    WEIGHTING
}
pub fn walls() -> WallTreatment {
    WALLS
}
/// `method.shifting_region`: two lattice spacings, Sun et al.'s surface region
/// ([`crate::physics::shifting`]).
pub fn shifting_region() -> f64 {
    crate::method::DEFAULT_SHIFTING_REGION
}
pub fn h_over_dx() -> f64 {
    H_OVER_DX
}
/// The Courant number of `approximation` when the scene gives none.
pub fn cfl_for(approximation: ApproxKind) -> f64 {
    match approximation {
        ApproxKind::MlsQuadratic => QUADRATIC_CFL,
        _ => CFL,
    }
}
pub fn dt_floor() -> f64 {
    DT_FLOOR
}
pub fn gamma() -> f64 {
    GAMMA
}
pub fn gravity() -> [f64; 2] {
    GRAVITY
}
