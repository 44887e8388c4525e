//! Figures with plotters: stacked time plots in the layout of the paper's Figs. 4, 6, 10 and 11.

use anyhow::{Result, anyhow, bail};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Times [s].
    pub t: Vec<f64>,
    /// Values, in the panel's unit.
    pub y: Vec<f64>,
}

/// One panel: a quantity over time, several curves overlaid.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Axis label with its unit, e.g. `θ0 [rad]`.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// Colours that stay apart for colour-blind readers (Okabe & Ito).
const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// Checks that a figure's file name ends in .svg or .png.
pub fn check_extension(path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg" | "png") => Ok(()),
        _ => bail!("{}: the figure's file name must end in .svg or .png", path.display()),
    }
}

/// Writes the panels stacked over a shared time axis, as SVG or PNG (by the
/// file's extension), whole or not at all (through [`furuta_ident::report::write_file_with`]).
pub fn stacked(path: &Path, title: &str, panels: &[Panel]) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let size = (1000, 260 * panels.len() as u32 + 60);
    match ext.as_deref() {
        Some("svg") => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                draw(&root, title, panels)?;
                root.present().map_err(|e| anyhow!("cannot draw {}: {e}", path.display()))?;
            }
            crate::output::write_atomic(path, svg.as_bytes())
        }
        Some("png") => {
            // Drawn into the atomic writer's temporary file (named *.png, so the encoder picks PNG).
            let mut drawn = Ok(());
            let written = furuta_ident::report::write_file_with(path, |_, tmp| {
                let root = BitMapBackend::new(tmp, size).into_drawing_area();
                drawn = draw(&root, title, panels)
                    .and_then(|()| root.present().map_err(|e| anyhow!("cannot draw {}: {e}", path.display())));
                drawn.as_ref().map(|_| ()).map_err(|e| std::io::Error::other(e.to_string()))
            });
            drawn?;
            Ok(written?)
        }
        _ => bail!("{}: the figure's file name must end in .svg or .png", path.display()),
    }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, panels: &[Panel]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e}");
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(err)?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    let t_min =
        panels.iter().flat_map(|p| p.curves.iter().flat_map(|c| c.t.first().copied())).fold(f64::INFINITY, f64::min);
    let t_max =
        panels.iter().flat_map(|p| p.curves.iter().flat_map(|c| c.t.last().copied())).fold(f64::NEG_INFINITY, f64::max);
    let (t_min, t_max) = if t_min.is_finite() && t_max > t_min { (t_min, t_max) } else { (0.0, 1.0) };
    for (panel, area) in panels.iter().zip(&areas) {
        let ys = panel.curves.iter().flat_map(|c| c.y.iter().copied()).filter(|v| v.is_finite());
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if !lo.is_finite() {
            (-1.0, 1.0)
        } else if hi - lo < 1e-12 {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        };
        let mut chart = ChartBuilder::on(area)
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(t_min..t_max, lo..hi)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (i, c) in panel.curves.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let points = c.t.iter().copied().zip(c.y.iter().copied()).filter(|(_, y)| y.is_finite());
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map_err(err)?
                .label(c.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        if panel.curves.len() > 1 || panel.curves.iter().any(|c| !c.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(err)?;
        }
    }
    Ok(())
}

/// Wraps an angle into (−π, π] [rad].
pub fn wrap(a: f64) -> f64 {
    let w = (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
    if w == -std::f64::consts::PI { std::f64::consts::PI } else { w }
}

/// The paper's Figs. 10 and 11 for a fit: measured and simulated (free-run)
/// θ0, θ1 of the first log, and their errors e0 = |θ0e − θ0sm|, e1 = |θ1e − θ1sm|.
pub fn fit_figure(logs: &[furuta_ident::RigLog], fit: &furuta_ident::Fit, path: &Path) -> Result<()> {
    let (Some(log), Some(x0)) = (logs.first(), fit.initial_states.first()) else {
        bail!("no fitted trajectory to plot (the fit estimated no initial state)");
    };
    let sim = furuta_ident::pipeline::free_run(log, &fit.parameters, *x0)?;
    let t = log.t.clone();
    let curve = |label: &str, y: Vec<f64>| Curve { label: label.into(), t: t.clone(), y };
    let mut panels = Vec::new();
    if !log.arm_locked {
        panels.push(Panel {
            y_label: "θ0 [rad]".into(),
            curves: vec![curve("measured", log.theta0.clone()), curve("simulated", sim.iter().map(|s| s.0).collect())],
        });
    }
    panels.push(Panel {
        y_label: "θ1 [rad]".into(),
        curves: vec![curve("measured", log.theta1.clone()), curve("simulated", sim.iter().map(|s| s.1).collect())],
    });
    if !log.arm_locked {
        panels.push(Panel {
            y_label: "e0 [rad]".into(),
            curves: vec![curve("|θ0e − θ0sm|", log.theta0.iter().zip(&sim).map(|(m, s)| (m - s.0).abs()).collect())],
        });
    }
    panels.push(Panel {
        y_label: "e1 [rad]".into(),
        curves: vec![curve("|θ1e − θ1sm|", log.theta1.iter().zip(&sim).map(|(m, s)| (m - s.1).abs()).collect())],
    });
    stacked(path, &format!("{}: measured and simulated (free run)", log.source), &panels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_maps_into_the_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn writes_svg_and_png_and_refuses_other_names() {
        let dir = tempfile::tempdir().unwrap();
        let panel = Panel {
            y_label: "θ0 [rad]".into(),
            curves: vec![Curve { label: "a".into(), t: vec![0.0, 1.0, 2.0], y: vec![0.0, 1.0, 0.5] }],
        };
        for name in ["f.svg", "f.png"] {
            let path = dir.path().join(name);
            stacked(&path, "test", std::slice::from_ref(&panel)).unwrap();
            assert!(std::fs::metadata(&path).unwrap().len() > 1000, "{name}");
        }
        let svg = std::fs::read_to_string(dir.path().join("f.svg")).unwrap();
        assert!(svg.contains("θ0 [rad]"));
        assert!(stacked(&dir.path().join("f.pdf"), "x", &[panel]).is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "no temporary files left");
    }
}
