//! Log-log convergence plots with the fitted slopes drawn and labelled, rendered to PNG and SVG
//! by the same drawing code. Text uses the DejaVu Sans font embedded in the binary, so plots
//! render on a machine without system fonts.

use super::canvas::{register_fonts, SIZE};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One line of a log-log plot: measured points and, optionally, the fitted power law.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    /// (dx, error) pairs; non-positive errors are not drawn.
    pub points: Vec<(f64, f64)>,
    /// (order, intercept) of log(err) = intercept + order·log(dx).
    pub fit: Option<(f64, f64)>,
}

/// A log-log plot of error against resolution.
#[derive(Clone, Debug)]
pub struct LogLogPlot {
    /// File name without extension; `<stem>.png` and `<stem>.svg` are written.
    pub stem: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

impl LogLogPlot {
    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        write_png_svg!(self, dir)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (0.1, 1.0, 0.1, 1.0);
        }
        let (x0, x1) = (x0 / 1.3, x1 * 1.3);
        let (y0, y1) = (y0 / 3.0, y1 * 3.0);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .x_labels(6)
            .y_labels(8)
            .x_label_formatter(&|v| format!("{v:.3}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        for (i, s) in self.series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let data: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.1 > 0.0 && p.1.is_finite())
                .collect();
            let label = match s.fit {
                Some((order, _)) => format!("{}  (slope {order:.2})", s.label),
                None => s.label.clone(),
            };
            chart
                .draw_series(data.iter().map(|&p| Circle::new(p, 4, color.filled())))?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.filled())
                });
            if let Some((order, c)) = s.fit {
                let (lo, hi) = data
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
                let line = [lo, hi].map(|x| (x, (c + order * x.ln()).exp()));
                chart.draw_series(LineSeries::new(line, color.stroke_width(2)))?;
            } else {
                chart.draw_series(LineSeries::new(data.clone(), color.stroke_width(1)))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    }
}

/// A curve of an [`XyPlot`]: joined by lines or drawn as dots.
#[derive(Clone, Debug)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Dots (particles) instead of a line.
    pub dots: bool,
}

/// A plot on linear axes (or a logarithmic y axis): time series, profiles, particle pictures.
#[derive(Clone, Debug)]
pub struct XyPlot {
    pub stem: String,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    pub log_y: bool,
    /// Same scale on both axes (particle pictures).
    pub equal_aspect: bool,
}

impl XyPlot {
    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        write_png_svg!(self, dir)
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in self.curves.iter().flat_map(|c| c.points.iter()) {
            if !(p.0.is_finite() && p.1.is_finite()) || (self.log_y && p.1 <= 0.0) {
                continue;
            }
            x0 = x0.min(p.0);
            x1 = x1.max(p.0);
            y0 = y0.min(p.1);
            y1 = y1.max(p.1);
        }
        if x0 > x1 {
            return (0.0, 1.0, 0.1, 1.0);
        }
        if x1 == x0 {
            x1 = x0 + 1.0;
        }
        if y1 == y0 {
            y1 = y0 + y0.abs().max(1e-30);
        }
        if self.equal_aspect {
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            let half = 0.5 * (x1 - x0).max((y1 - y0) * 900.0 / 640.0) * 1.05;
            let half_y = half * 640.0 / 900.0;
            return (cx - half, cx + half, cy - half_y, cy + half_y);
        }
        let pad = 0.05 * (x1 - x0);
        (x0 - pad, x1 + pad, y0, y1)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let (x0, x1, y0, y1) = self.bounds();
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(80);
        if self.log_y {
            let mut chart =
                builder.build_cartesian_2d(x0..x1, ((y0 / 2.0)..(y1 * 2.0)).log_scale())?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(("sans-serif", 15))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .draw()?;
            self.draw_curves(&mut chart)?;
        } else {
            let pad = 0.05 * (y1 - y0);
            let (y0, y1) = if self.equal_aspect {
                (y0, y1)
            } else {
                (y0 - pad, y1 + pad)
            };
            let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(("sans-serif", 15))
                .draw()?;
            self.draw_curves(&mut chart)?;
        }
        Ok(())
    }

    fn draw_curves<'a, DB: DrawingBackend + 'a, CT>(
        &self,
        chart: &mut ChartContext<'a, DB, CT>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        CT: CoordTranslate<From = (f64, f64)>,
    {
        for (i, c) in self.curves.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite() && (!self.log_y || p.1 > 0.0))
                .collect();
            if c.dots {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))?
                    .label(c.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 4, color.filled()));
            } else {
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                    .label(c.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 16, y)], color.stroke_width(2))
                    });
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    }
}

/// Any plot a report can hold.
#[derive(Clone, Debug)]
pub enum Plot {
    LogLog(LogLogPlot),
    Xy(XyPlot),
    /// A particle picture (PNG only).
    Particles(super::particles::ParticlePlot),
    Heat(super::heatmap::HeatMap),
    WorkPrecision(super::work_precision::WorkPrecisionPlot),
}

impl Plot {
    pub fn stem(&self) -> &str {
        match self {
            Plot::LogLog(p) => &p.stem,
            Plot::Xy(p) => &p.stem,
            Plot::Particles(p) => &p.stem,
            Plot::Heat(p) => &p.stem,
            Plot::WorkPrecision(p) => &p.stem,
        }
    }
    pub fn title(&self) -> &str {
        match self {
            Plot::LogLog(p) => &p.title,
            Plot::Xy(p) => &p.title,
            Plot::Particles(p) => &p.title,
            Plot::Heat(p) => &p.title,
            Plot::WorkPrecision(p) => &p.title,
        }
    }
    /// Line plots are written as SVG too; particle pictures as PNG only.
    pub fn has_svg(&self) -> bool {
        !matches!(self, Plot::Particles(_))
    }
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        match self {
            Plot::LogLog(p) => p.write(dir),
            Plot::Xy(p) => p.write(dir),
            Plot::Particles(p) => p.write(dir),
            Plot::Heat(p) => p.write(dir),
            Plot::WorkPrecision(p) => p.write(dir),
        }
    }
}

/// A particle picture coloured by pressure (Pa), with the viridis colour map and a colour bar.
pub fn pressure_picture(stem: String, title: String, particles: &[(f64, f64, f64)]) -> Plot {
    Plot::Particles(super::particles::ParticlePlot {
        stem,
        title,
        value_label: "p (Pa)".into(),
        particles: particles.to_vec(),
        overlays: Vec::new(),
        range: None,
    })
}
