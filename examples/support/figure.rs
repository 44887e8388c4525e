//! A stacked SVG figure for the examples: one panel per quantity over time, each with
//! its named curves. Written only where the example is told (its output argument).

use plotters::prelude::*;
use std::path::Path;

/// One curve: its label and its points (t [s], value).
pub type Curve<'a> = (&'a str, Vec<(f64, f64)>);

/// Refuses a figure path that does not end in `.svg` (checked before the example's work).
pub fn check(path: &Path) -> Result<(), String> {
    if path.extension().and_then(|e| e.to_str()) == Some("svg") {
        Ok(())
    } else {
        Err(format!("{}: the figure's file name must end in .svg", path.display()))
    }
}

/// Writes `panels` (y-axis label and curves, one panel under the other) as an SVG to
/// `path`, titled `title`.
pub fn write_svg(path: &Path, title: &str, panels: &[(&str, Vec<Curve<'_>>)]) -> Result<(), String> {
    check(path)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 240 * panels.len() as u32 + 50)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| format!("drawing failed: {e}");
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(err)?;
        for ((label, curves), area) in panels.iter().zip(root.split_evenly((panels.len(), 1))) {
            let points = || curves.iter().flat_map(|(_, p)| p.iter().copied());
            let (t0, t1) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (t, _)| (a.min(t), b.max(t)));
            let (lo, hi) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (_, y)| (a.min(y), b.max(y)));
            let pad = 0.05 * (hi - lo).max(1e-9);
            let mut chart = ChartBuilder::on(&area)
                .margin(8)
                .x_label_area_size(32)
                .y_label_area_size(64)
                .build_cartesian_2d(t0..t1, lo - pad..hi + pad)
                .map_err(err)?;
            chart.configure_mesh().x_desc("t [s]").y_desc(*label).draw().map_err(err)?;
            for (i, (name, p)) in curves.iter().enumerate() {
                let colour = Palette99::pick(i).to_rgba();
                chart
                    .draw_series(LineSeries::new(p.iter().copied(), colour.stroke_width(2)))
                    .map_err(err)?
                    .label(*name)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            }
            chart.configure_series_labels().border_style(BLACK).draw().map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    std::fs::write(path, svg).map_err(|e| format!("cannot write {}: {e}", path.display()))
}
