"""Martin & Moyce's (1952) dam break, n^2 = 2, as galsph's dam-break study sets it up, for PySPH.

A water column a wide and 2a high (a = 0.05715 m) at rest against the left wall of a tank with
a floor 8a long and walls 3a high collapses under gravity; c0 = 15 m/s as in galsph's case.
PySPH's own dam_break_2d example takes its particle mass and h from module-level constants
whatever --dx says, so this application sets them from --dx. The scheme is PySPH's WCSPH with
the settings of dam_break_2d (Wendland quintic kernel, PEC integrator, alpha = 0.1,
Hughes-Graham correction, adaptive time step); the walls are four layers of boundary particles.
Run with --dx; outputs are written at 40 equal intervals to t = 2.4 sqrt(a/g) (tau = 2.4).
"""
import numpy as np

from pysph.base.kernels import WendlandQuintic
from pysph.base.utils import get_particle_array
from pysph.solver.application import Application
from pysph.sph.integrator import PECIntegrator
from pysph.sph.scheme import WCSPHScheme

A = 0.05715  # column width (m)
G = 9.81
RO = 1000.0
CO = 15.0  # galsph's c0 for the case (m/s)
GAMMA = 7.0
ALPHA = 0.1
HDX = 1.3
LAYERS = 4
T_END = 2.4 * np.sqrt(A / G)
OUTPUTS = 40


def lattice(nx, ny, dx, x0, y0):
    x, y = np.mgrid[0:nx, 0:ny]
    return (x.ravel() + 0.5) * dx + x0, (y.ravel() + 0.5) * dx + y0


class MartinMoyce(Application):
    def add_user_options(self, group):
        group.add_argument("--dx", action="store", type=float, dest="dx",
                           default=A / 20, help="Particle spacing (m).")

    def consume_user_options(self):
        self.dx = self.options.dx
        self.h = HDX * self.dx

    def create_scheme(self):
        return WCSPHScheme(
            ["fluid"], ["boundary"], dim=2, rho0=RO, c0=CO, h0=HDX * A / 20,
            hdx=HDX, gy=-G, alpha=ALPHA, beta=0.0, gamma=GAMMA,
            hg_correction=True, update_h=True,
        )

    def configure_scheme(self):
        self.scheme.configure(h0=self.h, hdx=HDX)
        self.scheme.configure_solver(
            kernel=WendlandQuintic(dim=2), integrator_cls=PECIntegrator,
            tf=T_END, dt=0.125 * self.h / CO, adaptive_timestep=True,
            n_damp=50, fixed_h=False,
            output_at_times=list(np.linspace(0, T_END, OUTPUTS + 1)[1:]),
        )

    def create_particles(self):
        dx = self.dx
        n = int(round(A / dx))
        xf, yf = lattice(n, 2 * n, dx, 0.0, 0.0)
        length, top = 8.0 * A, 3.0 * A
        nl, nt = int(round(length / dx)), int(round(top / dx))
        walls = [
            lattice(nl + 2 * LAYERS, LAYERS, dx, -LAYERS * dx, -LAYERS * dx),  # floor
            lattice(LAYERS, nt, dx, -LAYERS * dx, 0.0),  # left wall
            lattice(LAYERS, nt, dx, length, 0.0),  # right wall
        ]
        xb = np.concatenate([w[0] for w in walls])
        yb = np.concatenate([w[1] for w in walls])
        m = dx * dx * RO
        fluid = get_particle_array(name="fluid", x=xf, y=yf, h=self.h, m=m, rho=RO)
        boundary = get_particle_array(name="boundary", x=xb, y=yb, h=self.h, m=m, rho=RO)
        self.scheme.setup_properties([fluid, boundary])
        return [fluid, boundary]


if __name__ == "__main__":
    MartinMoyce().run()
