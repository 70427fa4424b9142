//! The defaults of every optional key, in one place.

use super::*;

pub const CFL: f64 = 0.2;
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
pub fn cfl() -> f64 {
    CFL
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
