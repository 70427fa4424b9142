//! Uniform-pressure patch test of the force pass and its walls: fluid filling a closed square
//! box at one uniform pressure p, no gravity. The exact force is zero on every particle, so the
//! accelerations a_i of the first state measure how far the discrete operators are from the
//! divergence identity ∫_Ω ∇N_i dV = ∮ N_i n dS: in the interior, Σ_k ∇N_i(x_k) V_k = 0; next
//! to a wall, the domain term against the wall's (eq. 33 boundary term for particle walls, the
//! dummies' extension of the domain for dummy walls). Reported in units of p/(ρ dx), the
//! acceleration a pressure jump of p across one particle would give.

use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::scene::{
    FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene, WallSpec,
};
use galsph::walls::{Side, Slip, WallTreatment};

/// The box side (m) and the uniform pressure (Pa).
pub const SIDE: f64 = 1.0;
pub const PRESSURE: f64 = 1.0e4;

/// The largest spurious acceleration in units of p/(ρ dx), over particles next to a wall
/// (within two support radii of it: a particle's force gathers shape functions evaluated at its
/// neighbours, whose own rows reach one radius further) and over the interior.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PatchResidual {
    pub resolution: usize,
    pub approximation: ApproxKind,
    pub kernel: KernelKind,
    pub walls: WallTreatment,
    /// The particle-wall consistency correction (`safeguards.particle_wall_correction`) was on.
    pub correction: bool,
    pub near_wall: f64,
    pub interior: f64,
}

/// Runs the patch test at side/dx = `resolution`, with the particle-wall consistency correction
/// on or off (`correction`; it acts only with particle walls).
pub fn patch_residual(
    resolution: usize,
    approximation: ApproxKind,
    kernel: KernelKind,
    walls: WallTreatment,
    correction: bool,
) -> PatchResidual {
    let dx = SIDE / resolution as f64;
    let method = MethodSection {
        h_over_dx: super::h_over_dx(kernel, approximation),
        kernel,
        approximation,
        walls,
        ..MethodSection::new(dx)
    };
    let s = SIDE;
    let mut scene = Scene::new(
        RunSection::new(1.0, 1.0),
        method,
        MaterialSection::new(1000.0, 31.32, 0.0),
    )
    .with_gravity([0.0, 0.0])
    .with_fluid(FluidRegion {
        initial_density: Some(InitialDensity::Reference),
        ..FluidRegion::rectangle([0.0, 0.0], [s, s])
    })
    .with_wall(
        WallSpec::polyline(
            vec![[0.0, s], [0.0, 0.0], [s, 0.0], [s, s], [0.0, s]],
            Side::Left,
        )
        .with_slip(Slip::FreeSlip),
    );
    scene.safeguards.particle_wall_correction = correction;
    let mut sim = scene.build().expect("the patch-test scene is valid");
    let rho = sim.params.material.density(PRESSURE).expect("p > −κ");
    sim.rho.iter_mut().for_each(|r| *r = rho);
    let acc = sim.accelerations().expect("one zero-length step");
    let scale = PRESSURE / (rho * dx);
    let reach = 2.0 * kernel.support() * sim.params.h;
    let (mut near_wall, mut interior) = (0.0f64, 0.0f64);
    for (a, x) in acc.iter().zip(&sim.pos[..sim.n_fluid]) {
        let gap = x.x.min(x.y).min(SIDE - x.x).min(SIDE - x.y);
        let r = a.norm() / scale;
        if gap < reach {
            near_wall = near_wall.max(r);
        } else {
            interior = interior.max(r);
        }
    }
    PatchResidual {
        resolution,
        approximation,
        kernel,
        walls,
        correction,
        near_wall,
        interior,
    }
}
