//! `[material]`: the water presets and the Tait material of a scene.

use super::*;

/// Water properties at 101 325 Pa from `references/water/water_properties.csv`.
pub(super) const WATER_TABLE: &str = include_str!("../../../references/water/water_properties.csv");

/// (ρ, μ, c) of a water preset, from the committed table.
pub fn water_preset(name: &str) -> Option<(f64, f64, f64)> {
    let t: f64 = name
        .strip_prefix("water_")?
        .strip_suffix('c')?
        .parse()
        .ok()?;
    WATER_TABLE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("T_C"))
        .filter_map(|l| {
            let v: Vec<f64> = l.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            (v.len() >= 5 && v[1] == 101_325.0).then_some(v)
        })
        .find(|v| v[0] == t)
        .map(|v| (v[2], v[3], v[4]))
}

/// The preset names the table offers.
pub fn water_presets() -> Vec<String> {
    let mut out: Vec<String> = WATER_TABLE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("T_C"))
        .filter_map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v.len() > 1 && v[1].trim() == "101325").then(|| format!("water_{}c", v[0].trim()))
        })
        .collect();
    out.dedup();
    out
}

impl MaterialSection {
    /// The material, or the key that is missing or wrong.
    pub fn resolve(&self) -> Result<Material, SceneError> {
        let preset = match &self.preset {
            Some(p) => Some(water_preset(p).ok_or_else(|| SceneError {
                key: "material.preset".into(),
                reason: format!(
                    "unknown preset '{p}' (known: {})",
                    water_presets().join(", ")
                ),
            })?),
            None => None,
        };
        let rho0 = self
            .rho0
            .or(preset.map(|p| p.0))
            .ok_or_else(|| SceneError {
                key: "material.rho0".into(),
                reason: "missing (give rho0 or a preset)".into(),
            })?;
        positive("material.rho0", rho0)?;
        let mu = self.mu.or(preset.map(|p| p.1)).unwrap_or(0.0);
        if !(mu.is_finite() && mu >= 0.0) {
            return err("material.mu", format!("must be ≥ 0, got {mu}"));
        }
        positive("material.gamma", self.gamma)?;
        if self.gamma <= 1.0 {
            return err(
                "material.gamma",
                format!("must exceed 1, got {}", self.gamma),
            );
        }
        match (self.c0, self.kappa) {
            (Some(_), Some(_)) => err("material.c0", "give c0 or kappa, not both"),
            (Some(c0), None) => {
                positive("material.c0", c0)?;
                Ok(Material::with_sound_speed(rho0, mu, c0, self.gamma))
            }
            (None, Some(kappa)) => {
                positive("material.kappa", kappa)?;
                Ok(Material {
                    rho0,
                    mu,
                    kappa,
                    gamma: self.gamma,
                })
            }
            (None, None) => match preset {
                Some(p) => Ok(Material::with_sound_speed(rho0, mu, p.2, self.gamma)),
                None => err("material.c0", "missing (give c0 or kappa)"),
            },
        }
    }
}
