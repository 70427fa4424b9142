//! Typed construction of scenes in code, at the defaults a file that leaves a key out gets.

use super::*;

/// Typed construction of scenes in code (the cases of the verification crate, tests, benches):
/// the required values as arguments, every optional key at the default a scene file gets when
/// it leaves the key out (tested against the parser), and struct-update syntax for the rest,
/// e.g. `MethodSection { kernel, ..MethodSection::new(dx) }`.
impl Scene {
    /// A scene with the three required sections, gravity at its default, and no fluid, walls
    /// or name yet.
    pub fn new(run: RunSection, method: MethodSection, material: MaterialSection) -> Self {
        Self {
            name: None,
            run,
            method,
            material,
            gravity: defaults::GRAVITY,
            fluids: Vec::new(),
            walls: Vec::new(),
            inlets: Vec::new(),
            safeguards: Safeguards::default(),
        }
    }

    /// The same scene with one more `[[inlet]]`.
    pub fn with_inlet(mut self, inlet: InletSpec) -> Self {
        self.inlets.push(inlet);
        self
    }

    /// The same scene with gravity g (m/s²).
    pub fn with_gravity(mut self, g: [f64; 2]) -> Self {
        self.gravity = g;
        self
    }

    /// The same scene with these `[safeguards]`.
    pub fn with_safeguards(mut self, safeguards: Safeguards) -> Self {
        self.safeguards = safeguards;
        self
    }

    /// The same scene with one more `[[fluid]]` region.
    pub fn with_fluid(mut self, region: FluidRegion) -> Self {
        self.fluids.push(region);
        self
    }

    /// The same scene with one more `[[wall]]`.
    pub fn with_wall(mut self, wall: WallSpec) -> Self {
        self.walls.push(wall);
        self
    }
}

impl RunSection {
    /// End time and output interval (s); CFL, Δt floor and domain at their defaults.
    pub fn new(end_time: f64, output_interval: f64) -> Self {
        Self {
            end_time,
            output_interval,
            cfl: defaults::CFL,
            dt_floor: defaults::DT_FLOOR,
            domain: None,
            periodic: None,
            energy_budget: false,
        }
    }
}

impl MethodSection {
    /// Particle spacing dx (m); every other key at its default (the recommended scheme).
    pub fn new(dx: f64) -> Self {
        Self {
            dx,
            h_over_dx: defaults::H_OVER_DX,
            kernel: defaults::KERNEL,
            approximation: defaults::APPROXIMATION,
            weighting: defaults::WEIGHTING,
            mass: MassKey::default(),
            mass_mix: None,
            walls: defaults::WALLS,
            artificial_viscosity: 0.0,
            bulk_viscosity: None,
            scheme: Scheme::default(),
            hourglass: None,
            hourglass_form: crate::physics::HourglassForm::default(),
            shifting: None,
            shifting_region: defaults::shifting_region(),
            density_diffusion: None,
            density_diffusion_form: DensityDiffusionForm::default(),
            negative_pressure: NegativePressure::default(),
            wall_velocities: crate::walls::WallVelocities::default(),
            wall_pressure: crate::walls::WallPressure::default(),
            wall_mirror: crate::walls::WallMirror::default(),
        }
    }

    /// The same method with the paper's scheme and no stabiliser key given.
    pub fn paper(self) -> Self {
        Self {
            scheme: Scheme::Paper,
            hourglass: None,
            shifting: None,
            density_diffusion: None,
            bulk_viscosity: None,
            ..self
        }
    }

    /// The stabilisers this method runs with: each key's value, else the scheme's; a
    /// coefficient of 0 turns its stabiliser off (the file's convention, and only here).
    pub fn stabilisers(&self) -> Stabilisers {
        let scheme = self.scheme.stabilisers();
        let on = |key: Option<f64>, default: f64| Some(key.unwrap_or(default)).filter(|&x| x > 0.0);
        Stabilisers {
            artificial_viscosity: on(Some(self.artificial_viscosity), 0.0)
                .map(|alpha| ArtificialViscosity { alpha }),
            bulk_viscosity: on(self.bulk_viscosity, scheme.bulk()).map(|b| BulkViscosity { b }),
            hourglass: on(self.hourglass, scheme.beta()).map(|beta| Hourglass {
                beta,
                form: self.hourglass_form,
            }),
            shifting: on(self.shifting, scheme.shift()).map(|a| Shifting {
                a,
                region: self.shifting_region,
            }),
            density_diffusion: on(self.density_diffusion, scheme.delta()).map(|delta| {
                DensityDiffusion {
                    delta,
                    form: self.density_diffusion_form,
                }
            }),
            negative_pressure: self.negative_pressure,
        }
    }

    /// The same method with every stabiliser key set from `s` (the reverse of
    /// [`Self::stabilisers`]; the shift's region and the diffusion's form are kept where `s`
    /// has them off).
    pub fn with_stabilisers(self, s: &Stabilisers) -> Self {
        Self {
            artificial_viscosity: s.alpha(),
            bulk_viscosity: Some(s.bulk()),
            hourglass: Some(s.beta()),
            hourglass_form: s.hourglass.map_or(self.hourglass_form, |x| x.form),
            shifting: Some(s.shift()),
            shifting_region: s.shifting.map_or(self.shifting_region, |x| x.region),
            density_diffusion: Some(s.delta()),
            density_diffusion_form: s
                .density_diffusion
                .map_or(self.density_diffusion_form, |d| d.form),
            negative_pressure: s.negative_pressure,
            ..self
        }
    }
}

impl MaterialSection {
    /// Explicit ρ₀ (kg/m³), sound speed c₀ (m/s) and viscosity μ (Pa·s), γ at its default.
    pub fn new(rho0: f64, c0: f64, mu: f64) -> Self {
        Self {
            rho0: Some(rho0),
            c0: Some(c0),
            mu: Some(mu),
            gamma: defaults::GAMMA,
            ..Self::default()
        }
    }

    /// A water preset ("water_20c", …) with its sound speed replaced by c₀ (m/s).
    pub fn preset(name: &str, c0: f64) -> Self {
        Self {
            preset: Some(name.into()),
            c0: Some(c0),
            gamma: defaults::GAMMA,
            ..Self::default()
        }
    }
}

impl FluidRegion {
    fn of_shape(shape: RegionShape) -> Self {
        Self {
            shape,
            min: None,
            max: None,
            centre: None,
            radius: None,
            semi_axes: None,
            points: None,
            velocity: [0.0; 2],
            velocity_gradient: [[0.0; 2]; 2],
            surface_level: None,
            initial_density: None,
            jitter: 0.0,
            jitter_seed: 0,
            modes: Vec::new(),
        }
    }

    /// A rectangle from `min` to `max` (m), at rest.
    pub fn rectangle(min: [f64; 2], max: [f64; 2]) -> Self {
        Self {
            min: Some(min),
            max: Some(max),
            ..Self::of_shape(RegionShape::Rectangle)
        }
    }

    /// A circle (m), at rest.
    pub fn circle(centre: [f64; 2], radius: f64) -> Self {
        Self {
            centre: Some(centre),
            radius: Some(radius),
            ..Self::of_shape(RegionShape::Circle)
        }
    }

    /// An ellipse with semi-axes along x and y (m), at rest.
    pub fn ellipse(centre: [f64; 2], semi_axes: [f64; 2]) -> Self {
        Self {
            centre: Some(centre),
            semi_axes: Some(semi_axes),
            ..Self::of_shape(RegionShape::Ellipse)
        }
    }

    /// A polygon through `points` (m), at rest.
    pub fn polygon(points: Vec<[f64; 2]>) -> Self {
        Self {
            points: Some(points),
            ..Self::of_shape(RegionShape::Polygon)
        }
    }
}

impl WallSpec {
    fn of_shape(shape: WallKind, fluid: Side) -> Self {
        Self {
            shape,
            points: None,
            centre: None,
            radius: None,
            start_deg: None,
            end_deg: None,
            fluid,
            slip: Slip::default(),
            velocity: [0.0, 0.0],
        }
    }

    /// A polyline through `points` (m) with the fluid on side `fluid` of travel.
    pub fn polyline(points: Vec<[f64; 2]>, fluid: Side) -> Self {
        Self {
            points: Some(points),
            ..Self::of_shape(WallKind::Polyline, fluid)
        }
    }

    /// The arc of `radius` about `centre` from `start_deg` to `end_deg` (counter-clockwise),
    /// with the fluid inside or outside.
    pub fn arc(centre: [f64; 2], radius: f64, start_deg: f64, end_deg: f64, fluid: Side) -> Self {
        Self {
            centre: Some(centre),
            radius: Some(radius),
            start_deg: Some(start_deg),
            end_deg: Some(end_deg),
            ..Self::of_shape(WallKind::Arc, fluid)
        }
    }

    /// A full circle (m) with the fluid inside or outside.
    pub fn circle(centre: [f64; 2], radius: f64, fluid: Side) -> Self {
        Self {
            centre: Some(centre),
            radius: Some(radius),
            ..Self::of_shape(WallKind::Circle, fluid)
        }
    }

    /// The same wall with slip condition `slip`.
    pub fn with_slip(mut self, slip: Slip) -> Self {
        self.slip = slip;
        self
    }
}
