//! Validation of a whole scene: every invalid input refused with the key and the reason.

use super::*;

/// The most lattice sites a scene may ask one region or wall to visit when its particles are
/// built (a guard against coordinates in the wrong unit, not a limit of the solver's).
pub const MAX_SITES: f64 = 5e7;

/// Lattice sites the build visits for a fluid region at spacing `dx` (its bounding box).
pub(super) fn region_sites(region: &FluidRegion, dx: f64) -> f64 {
    let (lo, hi) = region.bounding_box();
    ((hi.x - lo.x) / dx + 3.0) * ((hi.y - lo.y) / dx + 3.0)
}

/// Lattice sites the build visits for a wall (its bounding box grown by the dummy layers), or
/// the particles a particle wall puts on it, whichever is more.
pub(super) fn wall_sites(wall: &Wall, dx: f64, thickness: f64) -> f64 {
    let (lo, hi) = wall.shape.bounding_box();
    let (w, h) = (
        (hi.x - lo.x + 2.0 * thickness) / dx,
        (hi.y - lo.y + 2.0 * thickness) / dx,
    );
    (w * h).max(2.0 * (w + h))
}

/// The smallest support radius (in units of dx) each approximation needs for non-singular rows
/// at a free surface or corner.
pub fn min_support_dx(approx: ApproxKind) -> f64 {
    match approx {
        ApproxKind::ClassicSph | ApproxKind::SymmetricSph | ApproxKind::CorrectedSph => 1.5,
        ApproxKind::MlsLinear => 2.0,
        ApproxKind::MlsQuadratic => 3.0,
    }
}

impl Scene {
    /// Parses TOML text. The error is one line naming the line of the file and the key.
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        toml::from_str(text).map_err(|e| {
            let start = e.span().map_or(0, |s| s.start.min(text.len()));
            let start = (0..=start)
                .rev()
                .find(|&i| text.is_char_boundary(i))
                .unwrap_or(0);
            let line = text[..start].lines().count().max(1);
            // the key (or table header) on that line, when there is one
            let line_text = text[..start].rfind('\n').map_or(text, |i| &text[i + 1..]);
            let line_text = line_text.lines().next().unwrap_or("").trim();
            let name = match line_text.split_once('=') {
                Some((k, _)) => k.trim(),
                None if line_text.starts_with('[') => line_text,
                None => "",
            };
            let name: String = name.chars().take(60).collect();
            SceneError {
                key: if name.is_empty() {
                    format!("line {line}")
                } else {
                    format!("line {line} ({name})")
                },
                reason: e.message().replace('\n', " ").trim().to_string(),
            }
        })
    }

    /// Checks everything that can be checked without building particles.
    pub fn validate(&self) -> Result<Material, SceneError> {
        self.validate_run()?;
        self.validate_method()?;
        self.validate_periodic()?;
        let limit = self.safeguards.condition_limit;
        if limit.is_nan() || limit < 1.0 {
            return err(
                "safeguards.condition_limit",
                format!("must be ≥ 1 (a condition number κ(M); inf for singular rows only), got {limit}"),
            );
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return err("gravity", "must be finite");
        }
        let material = self.material.resolve()?;
        if self.fluids.is_empty() && self.inlets.is_empty() {
            return err(
                "fluid",
                "the scene has no [[fluid]] region and no [[inlet]]",
            );
        }
        for (i, inlet) in self.inlets.iter().enumerate() {
            inlet.to_gate(&format!("inlet[{i}]"), self.method.dx)?;
        }
        if !self.inlets.is_empty() && self.run.energy_budget {
            return err(
                "run.energy_budget",
                "an energy budget is of a closed system; this scene has an [[inlet]]",
            );
        }
        for (i, f) in self.fluids.iter().enumerate() {
            f.validate(&format!("fluid[{i}]"))?;
        }
        for (i, w) in self.walls.iter().enumerate() {
            w.to_wall(&format!("wall[{i}]"))?;
        }
        Ok(material)
    }

    /// `[run]`: the times, the Courant number, the floor and the domain.
    fn validate_run(&self) -> Result<(), SceneError> {
        let r = &self.run;
        positive("run.end_time", r.end_time)?;
        positive("run.output_interval", r.output_interval)?;
        if !(r.cfl > 0.0 && r.cfl <= 1.0) {
            return err("run.cfl", format!("must lie in (0, 1], got {}", r.cfl));
        }
        positive("run.dt_floor", r.dt_floor)?;
        if let Some(d) = r.domain {
            if !(d.min[0] < d.max[0] && d.min[1] < d.max[1]) {
                return err("run.domain.max", "must exceed min in both coordinates");
            }
        }
        Ok(())
    }

    /// `[method]`: the spacing, the stabilisers' coefficients, the support the approximation
    /// needs, and the combinations that are refused.
    fn validate_method(&self) -> Result<(), SceneError> {
        let m = &self.method;
        positive("method.dx", m.dx)?;
        for (key, value) in [
            ("method.artificial_viscosity", Some(m.artificial_viscosity)),
            ("method.bulk_viscosity", m.bulk_viscosity),
            ("method.density_diffusion", m.density_diffusion),
            ("method.hourglass", m.hourglass),
            ("method.shifting", m.shifting),
        ] {
            if value.is_some_and(|x| !(x.is_finite() && x >= 0.0)) {
                return err(key, "must be ≥ 0");
            }
        }
        if !(m.shifting_region.is_finite() && m.shifting_region >= 1.0) {
            return err(
                "method.shifting_region",
                "must be ≥ 1 (lattice spacings under a surface particle)",
            );
        }
        positive("method.h_over_dx", m.h_over_dx)?;
        let support = m.h_over_dx * m.kernel.support();
        let need = min_support_dx(m.approximation);
        if support < need {
            return err(
                "method.h_over_dx",
                format!(
                    "{} gives a support of {support:.2} dx with {}, below the {need} dx that {} \
                     needs for non-singular rows at a free surface",
                    m.h_over_dx,
                    m.kernel.name(),
                    m.approximation.name()
                ),
            );
        }
        if let Some(alpha) = m.mass_mix {
            if m.mass != MassKey::Mixed {
                return err(
                    "method.mass_mix",
                    format!(
                        "is α of mass = \"mixed\" only, and the scene's mass is \"{}\"",
                        m.mass_treatment().key()
                    ),
                );
            }
            if !(alpha > 0.0 && alpha < 1.0) {
                return err(
                    "method.mass_mix",
                    format!(
                        "must lie strictly between 0 (\"lumped\") and 1 (\"consistent\"), got \
                         {alpha}"
                    ),
                );
            }
        }
        if m.approximation.is_symmetric_sph() {
            // its accelerations come straight from the pair sums (no mass matrix), and its walls
            // are nodes of those sums (dummies), not a boundary term
            if m.mass != MassKey::Lumped {
                return err(
                    "method.mass",
                    format!(
                        "symmetric_sph has no mass matrix: use \"lumped\", got \"{}\"",
                        m.mass_treatment().key()
                    ),
                );
            }
            if m.walls == WallTreatment::Particle && !self.walls.is_empty() {
                return err(
                    "method.walls",
                    "symmetric_sph runs with dummy walls only (the particle walls' eq. 33 term is \
                     a Galerkin boundary integral)",
                );
            }
        }
        Ok(())
    }
}
