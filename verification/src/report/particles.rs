//! Particle pictures: every particle a dot coloured by a value (pressure, time, …) with the
//! continuous, perceptually uniform viridis colour map and a colour bar with the value's units,
//! on equal axes, with optional line overlays (an exact outline). Written as PNG only: a cloud
//! of thousands of SVG circles is megabytes and no sharper.

use super::canvas::viridis;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A particle picture.
#[derive(Clone, Debug)]
pub struct ParticlePlot {
    /// File name without extension; `<stem>.png` is written.
    pub stem: String,
    pub title: String,
    /// What the colour shows, with units, e.g. "p (Pa)".
    pub value_label: String,
    /// (x, y, value) of every particle (m, m, value units).
    pub particles: Vec<(f64, f64, f64)>,
    /// Lines drawn over the particles, in black (label, or "" for none in the legend; points in
    /// m).
    pub overlays: Vec<(String, Vec<(f64, f64)>)>,
    /// The colour bar's range; None: the values' least and largest.
    pub range: Option<(f64, f64)>,
}

const SIZE: (u32, u32) = (1000, 680);
const BAR: u32 = 110;

impl ParticlePlot {
    /// The value range of the colour bar: the given one, or the finite values' least and
    /// largest.
    pub fn range(&self) -> (f64, f64) {
        if let Some(r) = self.range {
            return r;
        }
        let (lo, hi) = self
            .particles
            .iter()
            .map(|p| p.2)
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if lo > hi {
            (0.0, 1.0)
        } else if lo == hi {
            (lo, lo + lo.abs().max(1.0) * 1e-6)
        } else {
            (lo, hi)
        }
    }

    /// Equal-aspect bounds of the particles and overlays, padded.
    fn bounds(&self, width: u32, height: u32) -> (f64, f64, f64, f64) {
        let pts = self
            .particles
            .iter()
            .map(|p| (p.0, p.1))
            .chain(self.overlays.iter().flat_map(|o| o.1.iter().copied()))
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in pts {
            (x0, x1, y0, y1) = (x0.min(p.0), x1.max(p.0), y0.min(p.1), y1.max(p.1));
        }
        if x0 > x1 {
            return (0.0, 1.0, 0.0, 1.0);
        }
        let aspect = f64::from(height) / f64::from(width);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let half = 0.5 * (x1 - x0).max((y1 - y0) / aspect).max(1e-12) * 1.06;
        (cx - half, cx + half, cy - half * aspect, cy + half * aspect)
    }

    /// Writes `<dir>/<stem>.png`.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        super::canvas::register_fonts();
        let png = dir.join(format!("{}.png", self.stem));
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        self.draw(&root)
            .map_err(|e| format!("{}: {e}", png.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png.display()))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let (main, bar) = root.split_horizontally(SIZE.0 - BAR);
        let (lo, hi) = self.range();
        let (x0, x1, y0, y1) = self.bounds(SIZE.0 - BAR - 100, SIZE.1 - 110);
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 15))
            .draw()?;
        // dot size: about a third of a particle spacing on screen, at least two pixels
        let px_per_m = f64::from(SIZE.0 - BAR - 100) / (x1 - x0);
        let spacing = (self.particles.len() as f64).recip().sqrt() * (x1 - x0) * 0.6;
        let radius = (0.35 * spacing * px_per_m).clamp(2.0, 6.0) as i32;
        chart.draw_series(
            self.particles
                .iter()
                .map(|&(x, y, v)| Circle::new((x, y), radius, viridis(v, lo, hi).filled())),
        )?;
        for (label, pts) in &self.overlays {
            let series =
                chart.draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(2)))?;
            if !label.is_empty() {
                series.label(label.clone()).legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 16, y)], BLACK.stroke_width(2))
                });
            }
        }
        if self.overlays.iter().any(|o| !o.0.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        // the colour bar, with the value's units
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(46)
            .margin_bottom(60)
            .margin_right(8)
            .y_label_area_size(70)
            .caption(&self.value_label, ("sans-serif", 16))
            .build_cartesian_2d(0.0..1.0, lo..hi)?;
        cb.configure_mesh()
            .disable_x_mesh()
            .disable_x_axis()
            .disable_y_mesh()
            .y_labels(8)
            .label_style(("sans-serif", 13))
            .y_label_formatter(&|v| super::fmt_num(*v))
            .draw()?;
        let n = 200;
        cb.draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis(0.5 * (a + b), lo, hi).filled(),
            )
        }))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The map runs from viridis' dark violet to its yellow, and clamps outside its range.
    #[test]
    fn viridis_ends_and_clamps() {
        assert_eq!(viridis(0.0, 0.0, 1.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0, 0.0, 1.0), RGBColor(254, 232, 37));
        assert_eq!(viridis(-5.0, 0.0, 1.0), viridis(0.0, 0.0, 1.0));
        assert_eq!(viridis(7.0, 0.0, 1.0), viridis(1.0, 0.0, 1.0));
        let p = ParticlePlot {
            stem: "x".into(),
            title: "t".into(),
            value_label: "p (Pa)".into(),
            particles: vec![(0.0, 0.0, 2.0), (1.0, 0.0, f64::NAN), (0.0, 1.0, 5.0)],
            overlays: vec![],
            range: None,
        };
        assert_eq!(p.range(), (2.0, 5.0));
    }
}
