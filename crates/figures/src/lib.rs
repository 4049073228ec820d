//! What every soilbin figure shares: the bundled DejaVu Sans (so a PNG comes
//! out the same on a machine without system fonts), a colour-blind-friendly
//! palette, padded axis ranges, and [`save`], which draws one [`Figure`] as
//! both PNG and SVG. The study plots, the tillage measurements' plots and the
//! tine views are all drawn through it.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// DejaVu Sans (Bitstream Vera licence; see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The font family every figure's text uses.
pub const FAMILY: &str = "sans-serif";

/// Register the bundled font with plotters (once per process).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a TrueType font compiled into the crate; failing here is a build defect.
        plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("bundled font DejaVuSans.ttf could not be parsed"));
    });
}

/// Series colours: Okabe–Ito, distinguishable with the common colour-vision
/// deficiencies, then grey and black.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

/// The `i`-th series colour, cycling through [`PALETTE`].
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Something that can be drawn on any plotters backend.
pub trait Figure {
    /// Width and height, pixels.
    fn size(&self) -> (u32, u32) {
        (1000, 800)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// A figure file that could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct FigureError {
    pub path: PathBuf,
    pub message: String,
}

/// Draw `fig` to `dir/stem.png` and `dir/stem.svg`; returns both paths.
pub fn save<F: Figure>(fig: &F, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, FigureError> {
    register_font();
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |e: String| FigureError {
            path: path.clone(),
            message: e,
        }
    };
    {
        let root = BitMapBackend::new(&png, fig.size()).into_drawing_area();
        fig.draw(&root).map_err(fail(&png))?;
        root.present().map_err(|e| fail(&png)(e.to_string()))?;
    }
    {
        let root = SVGBackend::new(&svg, fig.size()).into_drawing_area();
        fig.draw(&root).map_err(fail(&svg))?;
        root.present().map_err(|e| fail(&svg)(e.to_string()))?;
    }
    Ok(vec![png, svg])
}

/// `[lo, hi]` of the finite values padded by 5 % for an axis (by 5 % of the
/// value, at least 1e-3, around a constant; `[0, 1]` when none is finite).
pub fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * hi.abs().max(1.0) {
        let d = (hi.abs() * 0.05).max(1e-3);
        return (lo - d, hi + d);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// `?` for plotters' drawing results inside [`Figure::draw`]: the error as text.
#[macro_export]
macro_rules! t {
    ($e:expr) => {
        $e.map_err(|e| e.to_string())?
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_pad_spans_and_constants() {
        let near = |(a, b): (f64, f64), (c, d): (f64, f64)| {
            assert!((a - c).abs() < 1e-12 && (b - d).abs() < 1e-12, "({a}, {b})");
        };
        near(padded_range([0.0, 10.0].into_iter()), (-0.5, 10.5));
        near(padded_range([200.0, 200.0].into_iter()), (190.0, 210.0));
        near(padded_range([0.0, 0.0].into_iter()), (-1e-3, 1e-3));
        near(padded_range([f64::NAN].into_iter()), (0.0, 1.0));
        near(padded_range([f64::NAN, 1.0, 3.0].into_iter()), (0.9, 3.1));
    }

    struct Square;
    impl Figure for Square {
        fn size(&self) -> (u32, u32) {
            (40, 30)
        }
        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
            t!(root.fill(&WHITE));
            t!(root.draw_text("x", &(FAMILY, 12).into_font().color(&BLACK), (5, 5)));
            Ok(())
        }
    }

    #[test]
    fn a_figure_is_written_as_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("figures-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = save(&Square, &dir, "square").unwrap();
        assert_eq!(files.len(), 2);
        assert!(files
            .iter()
            .all(|f| std::fs::metadata(f).unwrap().len() > 0));
        let missing = dir.join("no/such/folder");
        let e = save(&Square, &missing, "square").unwrap_err();
        assert!(e.to_string().contains("square.png"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
