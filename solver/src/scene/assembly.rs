//! Assembly: the simulation of a validated scene.

use super::*;

impl Scene {
    /// The run schedule of the scene.
    pub fn schedule(&self) -> Schedule {
        Schedule {
            end_time: self.run.end_time,
            output_interval: self.run.output_interval,
            max_steps: None,
        }
    }

    /// The method variant.
    pub fn variant(&self) -> Variant {
        Variant {
            kernel: self.method.kernel,
            approximation: self.method.approximation,
            weighting: self.method.weighting,
            walls: self.method.walls,
            mass: self.method.mass_treatment(),
        }
    }

    /// Validates and builds the simulation: fluid particles on the lattice (i + ½)dx inside the
    /// regions (a site in two regions belongs to the first), with masses ρ dx² from their
    /// initial density; wall particles of the chosen treatment.
    pub fn build(&self) -> Result<Simulation, SceneError> {
        let material = self.validate()?;
        let dx = self.method.dx;
        let h = self.method.h_over_dx * dx;
        let walls: Vec<Wall> = self
            .walls
            .iter()
            .enumerate()
            .map(|(i, w)| w.to_wall(&format!("wall[{i}]")))
            .collect::<Result<_, _>>()?;
        let mut fluid = FluidInit::default();
        let mut taken = std::collections::HashSet::new();
        for (r, region) in self.fluids.iter().enumerate() {
            self.fill_region(r, region, &material, &walls, &mut taken, &mut fluid)?;
        }
        // inlets: their gates, and layers of inlet particles to one support radius upstream
        let radius = self.method.kernel.support() * h;
        let layers = (radius / dx).ceil() as usize + 1;
        let inlets = self.inlets(&walls, &fluid, material.rho0, layers)?;
        for p in inlets.iter().flat_map(|i| i.initial_particles()) {
            fluid.positions.push(p.x);
            fluid.velocities.push(p.v);
            fluid.densities.push(material.rho0);
            fluid.masses.push(p.mass);
        }
        let buffer_depth = layers as f64 * dx;
        let mut wall_particles =
            self.wall_particles(&walls, inlets.as_ref(), radius, buffer_depth)?;
        self.fit_to_period(&fluid, &mut wall_particles)?;
        let domain = self.domain(&fluid, &wall_particles, inlets.as_ref())?;
        let params = Params {
            material,
            gravity: v2(self.gravity),
            dx,
            h,
            cfl: self.run.cfl,
            dt_floor: self.run.dt_floor,
            domain,
            periodic: self.periodicity(),
            stabilisers: self.method.stabilisers(),
            wall_velocities: self.method.wall_velocities,
            wall_pressure: self.method.wall_pressure,
            wall_mirror: self.method.wall_mirror,
            safeguards: self.safeguards,
            variant: self.variant(),
        };
        let mut sim = Simulation::new(params, fluid, wall_particles);
        if let Some(inlets) = inlets {
            sim.set_inlets(inlets);
        }
        if self.run.energy_budget {
            sim.track_energy();
        }
        Ok(sim)
    }

    /// The particles of fluid region `r` on the lattice sites not `taken` by an earlier
    /// region, with their initial velocities, densities and masses.
    fn fill_region(
        &self,
        r: usize,
        region: &FluidRegion,
        material: &Material,
        walls: &[Wall],
        taken: &mut std::collections::HashSet<(i64, i64)>,
        fluid: &mut FluidInit,
    ) -> Result<(), SceneError> {
        let dx = self.method.dx;
        let h = self.method.h_over_dx * dx;
        let g = v2(self.gravity);
        let (lo, hi) = region.bounding_box();
        if region_sites(region, dx).is_nan() || region_sites(region, dx) > MAX_SITES {
            return err(
                "method.dx",
                format!("fluid[{r}] would need more than {MAX_SITES:e} particles"),
            );
        }
        // lattice indices of the bounding box (saturating: coordinates may be huge)
        let (i0, i1) = (
            ((lo.x / dx).floor() as i64).saturating_sub(1),
            ((hi.x / dx).ceil() as i64).saturating_add(1),
        );
        let (j0, j1) = (
            ((lo.y / dx).floor() as i64).saturating_sub(1),
            ((hi.y / dx).ceil() as i64).saturating_add(1),
        );
        let surface = region.surface_level.unwrap_or(hi.y);
        let profile = match region.initial_density {
            None if g != V2::zeros() => InitialDensity::Hydrostatic,
            None => InitialDensity::Reference,
            Some(d) => d,
        };
        let grad = nalgebra::Matrix2::new(
            region.velocity_gradient[0][0],
            region.velocity_gradient[0][1],
            region.velocity_gradient[1][0],
            region.velocity_gradient[1][1],
        );
        let mut count = 0;
        let mut jitter = (region.jitter > 0.0)
            .then(|| Pcg64::seed_from_u64(region.jitter_seed ^ ((r as u64) << 32)));
        for j in j0..=j1 {
            for i in i0..=i1 {
                let site = V2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                if !region.contains(&site) || !taken.insert((i, j)) {
                    continue;
                }
                // the lattice site decides membership and the wall clearance; the particle
                // may then move off it
                let p = match jitter.as_mut() {
                    Some(rng) => {
                        let a = region.jitter * dx;
                        site + V2::new(rng.gen_range(-a..=a), rng.gen_range(-a..=a))
                    }
                    None => site,
                };
                site_clear_of_walls(r, site, walls, dx, h)?;
                // depth along gravity below the surface level
                let mut rho = initial_density(profile, material, g, (surface - p.y).max(0.0));
                let mut v = v2(region.velocity) + grad * p;
                if !region.modes.is_empty() {
                    let (dv, dp) = region
                        .modes
                        .iter()
                        .map(|m| m.at(p))
                        .fold((V2::zeros(), 0.0), |(a, b), (c, d)| (a + c, b + d));
                    v += dv;
                    let pressure = material.pressure(rho) + dp;
                    rho = material.density(pressure).ok_or_else(|| SceneError {
                        key: format!("fluid[{r}].modes"),
                        reason: format!(
                            "give a pressure of {pressure:.4e} Pa at ({:.4}, {:.4}) m, below what                              the equation of state reaches",
                            p.x, p.y
                        ),
                    })?;
                }
                fluid.positions.push(p);
                fluid.velocities.push(v);
                fluid.densities.push(rho);
                fluid.masses.push(rho * dx * dx);
                count += 1;
            }
        }
        if count == 0 {
            return err(
                format!("fluid[{r}]"),
                format!("yields no particle at dx = {dx} m (region smaller than the lattice, or covered by an earlier region)"),
            );
        }
        Ok(())
    }

    /// The inlets' gates, checked against the walls and the fluid, with `layers` of inlet
    /// particles upstream of each (none without an `[[inlet]]`).
    fn inlets(
        &self,
        walls: &[Wall],
        fluid: &FluidInit,
        rho0: f64,
        layers: usize,
    ) -> Result<Option<crate::inlet::Inlets>, SceneError> {
        let dx = self.method.dx;
        let h = self.method.h_over_dx * dx;
        let gates: Vec<_> = self
            .inlets
            .iter()
            .enumerate()
            .map(|(i, s)| s.to_gate(&format!("inlet[{i}]"), dx))
            .collect::<Result<_, _>>()?;
        let depth = layers as f64 * dx;
        for (i, gate) in gates.iter().enumerate() {
            inlet_spec::check_gate_against_walls(&format!("inlet[{i}]"), gate, walls, dx, 4.0 * h)?;
            if let Some(p) = fluid.positions.iter().find(|p| gate.in_buffer(p, depth)) {
                return err(
                    format!("inlet[{i}]"),
                    format!(
                        "its inlet particles would overlap the fluid at ({:.4}, {:.4}) m (they \
                         fill {depth:e} m upstream of the gate)",
                        p.x, p.y
                    ),
                );
            }
        }
        Ok((!gates.is_empty()).then(|| crate::inlet::Inlets::new(gates, dx, rho0, layers)))
    }

    /// The wall nodes of the chosen treatment, dummy layers `DUMMY_DEPTH` support radii deep,
    /// none where inlet particles pass.
    fn wall_particles(
        &self,
        walls: &[Wall],
        inlets: Option<&crate::inlet::Inlets>,
        radius: f64,
        buffer_depth: f64,
    ) -> Result<WallParticles, SceneError> {
        let dx = self.method.dx;
        let thickness = radius * DUMMY_DEPTH;
        for (w, wall) in walls.iter().enumerate() {
            let sites = wall_sites(wall, dx, thickness);
            if sites.is_nan() || sites > MAX_SITES {
                return err(
                    format!("wall[{w}]"),
                    format!(
                        "spans {sites:.3e} lattice sites at dx = {dx} m, more than {MAX_SITES:e} \
                         (coordinates in metres?)"
                    ),
                );
            }
        }
        let mut wall_particles = match self.method.walls {
            WallTreatment::Particle => WallParticles::on_lines(walls, dx),
            WallTreatment::Dummy => WallParticles::dummy_layers(walls, dx, thickness),
        };
        if let Some(inlets) = inlets {
            // no wall node where the inlet particles pass (the opening of the gate)
            wall_particles.retain(|p| {
                !inlets
                    .gates
                    .iter()
                    .any(|g| g.in_buffer(p, buffer_depth + 0.5 * dx))
            });
        }
        Ok(wall_particles)
    }

    /// `run.domain`, or by default the box of the fluid, the walls and where the inlets' jets
    /// would be at the end if they flew free, grown by [`defaults::DOMAIN_MARGIN`]; refused
    /// when it does not contain the fluid.
    fn domain(
        &self,
        fluid: &FluidInit,
        wall_particles: &WallParticles,
        inlets: Option<&crate::inlet::Inlets>,
    ) -> Result<(V2, V2), SceneError> {
        let domain = match self.run.domain {
            Some(d) => (v2(d.min), v2(d.max)),
            None => {
                let jets: Vec<V2> = inlets
                    .iter()
                    .flat_map(|i| &i.gates)
                    .flat_map(|g| {
                        let travel = g.velocity * (self.run.end_time - g.start).max(0.0);
                        [g.a + travel, g.b + travel]
                    })
                    .collect();
                let all = fluid
                    .positions
                    .iter()
                    .chain(&wall_particles.positions)
                    .chain(&jets);
                let (lo, hi) = all.fold(
                    (V2::repeat(f64::INFINITY), V2::repeat(f64::NEG_INFINITY)),
                    |(lo, hi), p| (lo.inf(p), hi.sup(p)),
                );
                let margin = (hi - lo) * defaults::DOMAIN_MARGIN;
                (lo - margin, hi + margin)
            }
        };
        if let Some(i) = fluid.positions.iter().position(|p| {
            !(p.x >= domain.0.x && p.x <= domain.1.x && p.y >= domain.0.y && p.y <= domain.1.y)
        }) {
            let p = fluid.positions[i];
            return err(
                "run.domain",
                format!(
                    "does not contain the fluid: the particle at ({:.4}, {:.4}) m lies outside \
                     [{}, {}] × [{}, {}] m",
                    p.x, p.y, domain.0.x, domain.1.x, domain.0.y, domain.1.y
                ),
            );
        }
        Ok(domain)
    }
}

/// Refuses fluid region `r` when its lattice `site` lies on or behind a wall (closer than
/// dx/4 in front of it, or within four smoothing lengths behind it).
fn site_clear_of_walls(
    r: usize,
    site: V2,
    walls: &[Wall],
    dx: f64,
    h: f64,
) -> Result<(), SceneError> {
    for (w, wall) in walls.iter().enumerate() {
        let (d, _) = wall.shape.signed_distance(&site);
        if d < 0.25 * dx && d > -h * 4.0 {
            return err(
                format!("fluid[{r}]"),
                format!(
                    "overlaps wall[{w}]: the lattice site ({:.4}, {:.4}) m lies {} the wall",
                    site.x,
                    site.y,
                    if d < 0.0 { "behind" } else { "on" }
                ),
            );
        }
    }
    Ok(())
}

/// The initial density (kg/m³) of a particle `depth` (m) below its region's surface level.
fn initial_density(profile: InitialDensity, material: &Material, g: V2, depth: f64) -> f64 {
    match profile {
        InitialDensity::Hydrostatic => material.hydrostatic_density(g.norm(), depth), // eq. 17
        InitialDensity::Equilibrium => material.equilibrium_density(g.norm(), depth),
        InitialDensity::Reference => material.rho0,
    }
}
