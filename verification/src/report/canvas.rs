//! What every plot of a report draws with: the embedded font, the PNG + SVG writer and the
//! colour map. Text uses the DejaVu Sans font embedded in the binary, so plots render on a
//! machine without system fonts.

use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::sync::Once;

/// Pixel size of every plot.
pub(super) const SIZE: (u32, u32) = (900, 640);

/// Draws `$plot` (anything with `stem` and a generic `draw`) into `<dir>/<stem>.png` and
/// `<dir>/<stem>.svg` with the same drawing code.
macro_rules! write_png_svg {
    ($plot:expr, $dir:expr) => {{
        register_fonts();
        let png = $dir.join(format!("{}.png", $plot.stem));
        let svg = $dir.join(format!("{}.svg", $plot.stem));
        let fail = |p: &std::path::Path, e: &dyn std::fmt::Display| format!("{}: {e}", p.display());
        {
            let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
            $plot.draw(&root).map_err(|e| fail(&png, &e))?;
            root.present().map_err(|e| fail(&png, &e))?;
        }
        {
            let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
            $plot.draw(&root).map_err(|e| fail(&svg, &e))?;
            root.present().map_err(|e| fail(&svg, &e))?;
        }
        Ok(())
    }};
}

/// Registers the embedded font once.
pub(super) fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "font")
            .expect("embedded DejaVu font is valid");
    });
}

/// The colour of `v` on [lo, hi] (the ends for values outside, the low end for NaN).
pub fn viridis(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo && v.is_finite() {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ViridisRGB.get_color(t as f32)
}
