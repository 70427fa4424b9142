//! Work-precision plots: error against wall time on log-log axes, one line per variant across
//! its resolutions, the Pareto front over all of them, other codes' points as crosses, and the
//! weakly compressible model's error floor as a dashed line with the points that reach it
//! ringed.

use super::canvas::{register_fonts, SIZE};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A line of a work-precision plot.
#[derive(Clone, Debug)]
pub struct WorkLine {
    pub label: String,
    /// (wall time s, error) in resolution order; failed runs left out.
    pub points: Vec<(f64, f64)>,
    /// Another code's points: crosses, no line.
    pub peer: bool,
}

/// Error against wall time.
#[derive(Clone, Debug)]
pub struct WorkPrecisionPlot {
    pub stem: String,
    pub title: String,
    pub y_label: String,
    pub lines: Vec<WorkLine>,
    /// The Pareto front (wall time, error), by increasing wall time.
    pub front: Vec<(f64, f64)>,
    /// The model's error at the finest resolution, drawn across the plot.
    pub floor: Option<f64>,
    /// Points at the floor, ringed.
    pub at_floor: Vec<(f64, f64)>,
}

impl WorkPrecisionPlot {
    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        write_png_svg!(self, dir)
    }

    fn bounds(&self) -> (f64, f64, f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let floor = self.floor.map(|f| (f64::NAN, f));
        for &(x, y) in self.lines.iter().flat_map(|l| &l.points).chain(&floor) {
            if y > 0.0 && y.is_finite() {
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            if x > 0.0 && x.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
            }
        }
        if x0 > x1 || y0 > y1 {
            return (0.1, 1.0, 0.1, 1.0);
        }
        // the data in the lower part, the legend above it (about 1.2 lines of legend per
        // entry of 45 px on a 640 px plot)
        let (lo, hi) = (y0 / 2.0, y1 * 2.0);
        let entries = self.lines.len() + 3;
        let legend_share = (entries as f64 * 18.0 / 560.0).min(0.6);
        let decades = (hi / lo).log10() / (1.0 - legend_share);
        (x0 / 1.5, x1 * 1.5, lo, lo * 10f64.powf(decades))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let (x0, x1, y0, y1) = self.bounds();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("wall time of the run (s)")
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&|v| format!("{v:.2}"))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        if let Some(f) = self.floor {
            let grey = RGBColor(120, 120, 120);
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, f), (x1, f)],
                    8,
                    5,
                    grey.stroke_width(2),
                ))?
                .label("model error (Ma²) at the finest resolution")
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], grey));
        }
        self.draw_lines(&mut chart)?;
        if !self.at_floor.is_empty() {
            chart
                .draw_series(
                    self.at_floor
                        .iter()
                        .map(|&p| Circle::new(p, 9, BLACK.stroke_width(2))),
                )?
                .label("at the model's floor")
                .legend(|(x, y)| Circle::new((x + 8, y), 6, BLACK.stroke_width(2)));
        }
        self.draw_front(&mut chart)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    }

    /// The variants' lines with their points, and the peers' crosses.
    fn draw_lines<DB: DrawingBackend>(
        &self,
        chart: &mut LogChart<'_, DB>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        // the peers' crosses in strong dark colours of their own, so that they read against
        // the variants' palette
        const PEER_COLOURS: [RGBColor; 3] =
            [RGBColor(0, 0, 0), RGBColor(190, 0, 0), RGBColor(0, 70, 170)];
        let mut peers = 0;
        for (i, line) in self.lines.iter().enumerate() {
            let color = if line.peer {
                peers += 1;
                PEER_COLOURS[(peers - 1) % PEER_COLOURS.len()].to_rgba()
            } else {
                Palette99::pick(i).to_rgba()
            };
            let pts: Vec<(f64, f64)> = line
                .points
                .iter()
                .copied()
                .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.1.is_finite())
                .collect();
            if line.peer {
                chart
                    .draw_series(pts.iter().map(|&p| Cross::new(p, 7, color.stroke_width(3))))?
                    .label(line.label.clone())
                    .legend(move |(x, y)| Cross::new((x + 8, y), 5, color.stroke_width(2)));
            } else {
                chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?
                    .label(line.label.clone())
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.filled())
                    });
            }
        }
        Ok(())
    }

    /// The Pareto front as a staircase: each point is the best error for any cost up to the
    /// next.
    fn draw_front<DB: DrawingBackend>(
        &self,
        chart: &mut LogChart<'_, DB>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        if self.front.is_empty() {
            return Ok(());
        }
        // the front as a staircase: each point is the best error for any cost up to the next
        let mut stair = Vec::new();
        for w in self.front.windows(2) {
            stair.push(w[0]);
            stair.push((w[1].0, w[0].1));
        }
        stair.push(*self.front.last().expect("a point"));
        chart.draw_series(LineSeries::new(stair, BLACK.stroke_width(1)))?;
        chart
            .draw_series(self.front.iter().map(|&p| {
                EmptyElement::at(p) + Rectangle::new([(-6, -6), (6, 6)], BLACK.stroke_width(1))
            }))?
            .label("Pareto front")
            .legend(|(x, y)| Rectangle::new([(x + 2, y - 6), (x + 14, y + 6)], BLACK));
        Ok(())
    }
}

/// The plot's chart: log-log axes.
type LogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;
