//! Heat maps: a grid of cells, one row per configuration and one column per parameter value,
//! each cell coloured by a value on the viridis map (log10 where asked) with the number written
//! in it, or marked as failed (×) or refused (–). Columns come in labelled groups (one per
//! swept parameter). Written as PNG and SVG; the size follows the grid.

use super::canvas::viridis;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One cell of a [`HeatMap`].
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A measured value, coloured (and written as `text`).
    Value { value: f64, text: String },
    /// The run did not complete (written in the report's tables with its reason).
    Failed,
    /// The scene refuses the combination.
    Refused,
    /// Not run at this level.
    Absent,
}

/// A group of columns: its heading and the labels of its columns.
#[derive(Clone, Debug)]
pub struct ColumnGroup {
    pub heading: String,
    pub labels: Vec<String>,
}

/// A heat map.
#[derive(Clone, Debug)]
pub struct HeatMap {
    /// File name without extension; `<stem>.png` and `<stem>.svg` are written.
    pub stem: String,
    pub title: String,
    /// What the colour shows, with units, e.g. "log10 rel. error of b".
    pub value_label: String,
    /// Colour by log10 of the value (values ≤ 0 take the low end).
    pub log: bool,
    /// A fixed colour scale (of the scaled values); None: the values' own range.
    pub scale: Option<(f64, f64)>,
    pub groups: Vec<ColumnGroup>,
    pub row_labels: Vec<String>,
    /// `cells[row][column]`, columns in group order.
    pub cells: Vec<Vec<Cell>>,
}

const LABEL_W: i32 = 250;
const CELL_W: i32 = 58;
const CELL_H: i32 = 22;
const TOP: i32 = 92;
const BAR_W: i32 = 130;
const LEGEND_H: i32 = 44;

impl HeatMap {
    fn columns(&self) -> usize {
        self.groups.iter().map(|g| g.labels.len()).sum()
    }

    /// The height of the grid (and of the colour bar beside it), pixels.
    fn grid_height(&self) -> i32 {
        (CELL_H * self.row_labels.len() as i32).max(160)
    }

    fn size(&self) -> (u32, u32) {
        let w = LABEL_W + CELL_W * self.columns() as i32 + BAR_W + 20;
        let h = TOP + self.grid_height() + LEGEND_H + 20;
        (w.max(640) as u32, h as u32)
    }

    /// The colour scale: the fixed one, or the least and largest of the coloured values
    /// (log10 where asked).
    pub fn range(&self) -> (f64, f64) {
        if let Some(s) = self.scale {
            return s;
        }
        let (lo, hi) = self
            .cells
            .iter()
            .flatten()
            .filter_map(|c| match c {
                Cell::Value { value, .. } => Some(self.scaled(*value)),
                _ => None,
            })
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if lo > hi {
            (0.0, 1.0)
        } else if hi - lo < 1e-9 {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        }
    }

    fn scaled(&self, v: f64) -> f64 {
        if self.log {
            if v > 0.0 {
                v.log10()
            } else {
                f64::NEG_INFINITY
            }
        } else {
            v
        }
    }

    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`.
    pub fn write(&self, dir: &Path) -> Result<(), String> {
        super::canvas::register_fonts();
        let size = self.size();
        let png = dir.join(format!("{}.png", self.stem));
        let svg = dir.join(format!("{}.svg", self.stem));
        let fail = |p: &Path, e: &dyn std::fmt::Display| format!("{}: {e}", p.display());
        {
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            self.draw(&root).map_err(|e| fail(&png, &e))?;
            root.present().map_err(|e| fail(&png, &e))?;
        }
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        self.draw(&root).map_err(|e| fail(&svg, &e))?;
        root.present().map_err(|e| fail(&svg, &e))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let (lo, hi) = self.range();
        let font = |s: i32| ("sans-serif", s).into_font();
        root.draw(&Text::new(self.title.clone(), (12, 10), font(20)))?;
        // group headings and column labels
        let mut x = LABEL_W;
        for g in &self.groups {
            let w = CELL_W * g.labels.len() as i32;
            root.draw(&Text::new(g.heading.clone(), (x + 4, 44), font(14)))?;
            root.draw(&PathElement::new(
                [(x + 2, 62), (x + w - 2, 62)],
                BLACK.stroke_width(1),
            ))?;
            for (k, l) in g.labels.iter().enumerate() {
                let cx = x + CELL_W * k as i32 + 4;
                root.draw(&Text::new(l.clone(), (cx, 68), font(13)))?;
            }
            x += w;
        }
        for (r, (label, row)) in self.row_labels.iter().zip(&self.cells).enumerate() {
            let y = TOP + CELL_H * r as i32;
            root.draw(&Text::new(label.clone(), (8, y + 4), font(13)))?;
            for (c, cell) in row.iter().enumerate() {
                let x0 = LABEL_W + CELL_W * c as i32;
                let rect = [(x0 + 1, y + 1), (x0 + CELL_W - 1, y + CELL_H - 1)];
                let (fill, text, ink) = match cell {
                    Cell::Value { value, text } => {
                        let v = self.scaled(*value);
                        let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
                        let ink = if t > 0.55 { BLACK } else { WHITE };
                        (viridis(v, lo, hi), text.clone(), ink)
                    }
                    Cell::Failed => (RGBColor(178, 24, 43), "×".to_string(), WHITE),
                    Cell::Refused => (RGBColor(200, 200, 200), "–".to_string(), BLACK),
                    Cell::Absent => (WHITE, String::new(), BLACK),
                };
                root.draw(&Rectangle::new(rect, fill.filled()))?;
                if !text.is_empty() {
                    root.draw(&Text::new(text, (x0 + 5, y + 4), font(12).color(&ink)))?;
                }
            }
        }
        self.draw_legend(root)
    }

    /// The legend of the marks and the colour bar.
    fn draw_legend<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let (lo, hi) = self.range();
        let font = |s: i32| ("sans-serif", s).into_font();
        // legend for the marks
        let ly = TOP + self.grid_height() + 14;
        let marks = [
            (RGBColor(178, 24, 43), "× did not complete (see the tables)"),
            (RGBColor(200, 200, 200), "– refused by the scene"),
        ];
        let mut lx = 8;
        for (colour, text) in marks {
            root.draw(&Rectangle::new(
                [(lx, ly), (lx + 16, ly + 14)],
                colour.filled(),
            ))?;
            root.draw(&Text::new(text, (lx + 22, ly), font(13)))?;
            lx += 300;
        }
        // the colour bar
        let bx = LABEL_W + CELL_W * self.columns() as i32 + 24;
        let (by0, by1) = (TOP, TOP + self.grid_height());
        root.draw(&Text::new(
            self.value_label.clone(),
            (bx - 6, TOP - 24),
            font(13),
        ))?;
        let n = 100;
        for k in 0..n {
            let t0 = by1 - (by1 - by0) * k / n;
            let t1 = by1 - (by1 - by0) * (k + 1) / n;
            let v = lo + (hi - lo) * (f64::from(k) + 0.5) / f64::from(n);
            root.draw(&Rectangle::new(
                [(bx, t1), (bx + 18, t0)],
                viridis(v, lo, hi).filled(),
            ))?;
        }
        for k in 0..=4 {
            let v = lo + (hi - lo) * f64::from(k) / 4.0;
            let y = by1 - (by1 - by0) * k / 4;
            root.draw(&Text::new(super::fmt_num(v), (bx + 24, y - 7), font(12)))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(cells: Vec<Vec<Cell>>) -> HeatMap {
        HeatMap {
            stem: "h".into(),
            title: "t".into(),
            value_label: "v".into(),
            log: true,
            scale: None,
            groups: vec![ColumnGroup {
                heading: "g".into(),
                labels: vec!["a".into(), "b".into()],
            }],
            row_labels: vec!["r".into(); cells.len()],
            cells,
        }
    }

    /// The colour scale spans the coloured values only (log10), whatever the marks.
    #[test]
    fn the_scale_spans_the_values_and_ignores_the_marks() {
        let v = |value: f64| Cell::Value {
            value,
            text: String::new(),
        };
        let m = map(vec![
            vec![v(1e-3), Cell::Failed],
            vec![Cell::Refused, v(1e-1)],
        ]);
        let (lo, hi) = m.range();
        assert!(
            (lo + 3.0).abs() < 1e-12 && (hi + 1.0).abs() < 1e-12,
            "{lo} {hi}"
        );
        let dir = std::env::temp_dir().join(format!("galsph-heat-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        m.write(&dir).unwrap();
        assert!(dir.join("h.png").metadata().unwrap().len() > 0);
        assert!(dir.join("h.svg").metadata().unwrap().len() > 0);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(map(vec![vec![Cell::Failed]]).range(), (0.0, 1.0));
        let fixed = HeatMap {
            scale: Some((-4.0, 0.0)),
            ..map(vec![vec![v(1e-3)]])
        };
        assert_eq!(fixed.range(), (-4.0, 0.0));
    }
}
