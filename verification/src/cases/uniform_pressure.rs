//! Uniform-pressure patch test of the force pass and its walls: fluid filling a closed square
//! box at one uniform pressure p, no gravity. The exact force is zero on every particle, so the
//! accelerations a_i of the first state measure how far the discrete operators are from the
//! divergence identity ∫_Ω ∇N_i dV = ∮ N_i n dS: in the interior, Σ_k ∇N_i(x_k) V_k = 0; next
//! to a wall, the domain term against the wall's (eq. 33 boundary term for particle walls, the
//! dummies' extension of the domain for dummy walls). Reported in units of p/(ρ dx), the
//! acceleration a pressure jump of p across one particle would give.

use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::scene::{scene_name, Scene};
use galsph::walls::WallTreatment;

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
    pub near_wall: f64,
    pub interior: f64,
}

/// Runs the patch test at side/dx = `resolution`.
pub fn patch_residual(
    resolution: usize,
    approximation: ApproxKind,
    kernel: KernelKind,
    walls: WallTreatment,
) -> PatchResidual {
    let dx = SIDE / resolution as f64;
    let h_over_dx = super::h_over_dx(kernel);
    let text = format!(
        r#"
gravity = [0.0, 0.0]
[run]
end_time = 1.0
output_interval = 1.0
[method]
dx = {dx}
h_over_dx = {h_over_dx}
kernel = "{kernel}"
approximation = "{approx}"
walls = "{walls}"
[material]
rho0 = 1000.0
c0 = 31.32
[[fluid]]
shape = "rectangle"
min = [0.0, 0.0]
max = [{s}, {s}]
initial_density = "reference"
[[wall]]
shape = "polyline"
points = [[0.0, {s}], [0.0, 0.0], [{s}, 0.0], [{s}, {s}], [0.0, {s}]]
fluid = "left"
slip = "free_slip"
"#,
        kernel = kernel.name(),
        approx = approximation.name(),
        walls = scene_name(&walls),
        s = SIDE,
    );
    let mut sim = Scene::from_toml(&text)
        .and_then(|s| s.build())
        .expect("the patch-test scene is valid");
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
        near_wall,
        interior,
    }
}
