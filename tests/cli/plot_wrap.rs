//! `furuta plot --wrap` as a process: the SVG it writes, parsed. Wrapped angles stay inside
//! their panels, the line is broken where it crosses ±π instead of joined across the panel,
//! and with `--errors` the error of wrapped angles is the short way round (≤ π, no 2π spikes).

use super::{furuta, ok, p};
use std::f64::consts::PI;
use std::path::Path;

/// A polyline of the figure: its stroke colour and points [px].
struct Polyline {
    stroke: String,
    points: Vec<(f64, f64)>,
}

/// One panel's plotting area [px] and its y axis: value = a + b·y_px, from the tick labels.
struct PanelArea {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    a: f64,
    b: f64,
}

impl PanelArea {
    fn value(&self, y: f64) -> f64 {
        self.a + self.b * y
    }

    fn contains(&self, (x, y): (f64, f64)) -> bool {
        (self.left - 1.0..=self.right + 1.0).contains(&x) && (self.top - 1.0..=self.bottom + 1.0).contains(&y)
    }
}

/// The value of attribute `name` in the tag text `tag`.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// Every element `<name …>` of the SVG, as its tag text, and the text up to the next `<`.
fn elements<'a>(svg: &'a str, name: &str) -> Vec<(&'a str, &'a str)> {
    let open = format!("<{name} ");
    svg.match_indices(&open)
        .map(|(i, _)| {
            let end = i + svg[i..].find('>').expect("tag end");
            let text_end = end + 1 + svg[end + 1..].find('<').unwrap_or(0);
            (&svg[i..=end], svg[end + 1..text_end].trim())
        })
        .collect()
}

fn polylines(svg: &str) -> Vec<Polyline> {
    elements(svg, "polyline")
        .into_iter()
        .map(|(tag, _)| Polyline {
            stroke: attribute(tag, "stroke").expect("stroke").to_string(),
            points: attribute(tag, "points")
                .expect("points")
                .split_whitespace()
                .map(|pt| {
                    let (x, y) = pt.split_once(',').expect("x,y");
                    (x.parse().expect("x"), y.parse().expect("y"))
                })
                .collect(),
        })
        .collect()
}

/// The panels, top to bottom: each plotting area is bounded by its black y axis (a long
/// vertical polyline) and x axis (a long horizontal one below it); the y scale comes from the
/// numeric tick labels right-aligned left of the y axis.
fn panels(svg: &str, lines: &[Polyline]) -> Vec<PanelArea> {
    let black: Vec<&Polyline> = lines.iter().filter(|l| l.stroke == "#000000" && l.points.len() == 2).collect();
    let ticks: Vec<(f64, f64)> = elements(svg, "text")
        .into_iter()
        .filter(|(tag, _)| attribute(tag, "text-anchor") == Some("end"))
        .filter_map(|(tag, text)| Some((attribute(tag, "y")?.parse().ok()?, text.parse().ok()?)))
        .collect();
    let mut out = Vec::new();
    for y_axis in black.iter().filter(|l| l.points[0].0 == l.points[1].0 && l.points[1].1 - l.points[0].1 > 100.0) {
        let (left, top, bottom) = (y_axis.points[0].0, y_axis.points[0].1, y_axis.points[1].1);
        let x_axis = black
            .iter()
            .find(|l| l.points[0].1 == l.points[1].1 && (l.points[0].1 - bottom).abs() <= 2.0 && l.points[1].0 > left)
            .expect("an x axis under each y axis");
        let own: Vec<(f64, f64)> =
            ticks.iter().copied().filter(|(y, _)| (top - 1.0..=bottom + 1.0).contains(y)).collect();
        let (lo, hi) = (
            own.iter().copied().fold((f64::NAN, f64::NAN), |m, t| if m.0.is_nan() || t.0 > m.0 { t } else { m }),
            own.iter().copied().fold((f64::NAN, f64::NAN), |m, t| if m.0.is_nan() || t.0 < m.0 { t } else { m }),
        );
        assert!(own.len() >= 2 && hi.0 < lo.0, "two y tick labels in the panel at {top}..{bottom} px");
        let b = (hi.1 - lo.1) / (hi.0 - lo.0);
        out.push(PanelArea { left, right: x_axis.points[1].0, top, bottom, a: lo.1 - b * lo.0, b });
    }
    out.sort_by(|u, v| u.top.total_cmp(&v.top));
    out
}

/// The curves: coloured polylines that are not a legend's sample line (inside a legend box).
fn curves<'a>(svg: &str, lines: &'a [Polyline]) -> Vec<&'a Polyline> {
    let boxes: Vec<[f64; 4]> = elements(svg, "rect")
        .into_iter()
        .filter(|(tag, _)| attribute(tag, "stroke") == Some("#000000"))
        .filter_map(|(tag, _)| {
            let v = |k| attribute(tag, k).and_then(|s| s.parse::<f64>().ok());
            Some([v("x")?, v("y")?, v("x")? + v("width")?, v("y")? + v("height")?])
        })
        .collect();
    let in_box = |&(x, y): &(f64, f64)| boxes.iter().any(|b| (b[0]..=b[2]).contains(&x) && (b[1]..=b[3]).contains(&y));
    lines.iter().filter(|l| l.stroke != "#000000" && !l.points.iter().all(in_box)).collect()
}

/// The header and rows (as text) of a CSV file `furuta simulate` wrote.
fn read_csv(csv: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(csv).expect("trajectory");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("header").split(',').map(str::to_string).collect();
    (header, lines.map(|l| l.split(',').map(str::to_string).collect()).collect())
}

/// How often the angle `a` [rad] crosses ±π (+ 2πk): where wrapped drawing must break.
fn crossings(a: &[f64]) -> usize {
    a.windows(2).filter(|w| ((w[0] + PI) / (2.0 * PI)).floor() != ((w[1] + PI) / (2.0 * PI)).floor()).count()
}

#[test]
fn wrapped_angles_are_broken_at_the_wrap_and_stay_in_their_panels() {
    let dir = tempfile::tempdir().unwrap();
    let spin = dir.path().join("spin.csv");
    let other = dir.path().join("other.csv");
    let logged = dir.path().join("logged.csv");
    let fig = dir.path().join("fig.svg");
    // A pulse strong enough to spin the arm round many times.
    ok(&furuta(&["simulate", "--amplitude", "0.6", "--stop", "3", "-o", p(&spin)]));
    ok(&furuta(&["simulate", "--amplitude", "0.5", "--stop", "3", "-o", p(&other)]));
    // The same run as a logger that wraps the arm angle into [0, 2π) records it.
    let (header, rows) = read_csv(&spin);
    let c0 = header.iter().position(|h| h == "theta0").expect("theta0 column");
    let theta0: Vec<f64> = rows.iter().map(|r| r[c0].parse().unwrap()).collect();
    let mut text = header.join(",") + "\n";
    for (row, a) in rows.iter().zip(&theta0) {
        let mut row = row.clone();
        row[c0] = a.rem_euclid(2.0 * PI).to_string();
        text += &(row.join(",") + "\n");
    }
    std::fs::write(&logged, text).unwrap();
    let wraps = crossings(&theta0);
    assert!(wraps >= 10, "the arm turns round: {wraps} crossings of ±π");

    ok(&furuta(&["plot", p(&spin), p(&logged), "--wrap", "--errors", "-o", p(&fig)]));
    let svg = std::fs::read_to_string(&fig).unwrap();
    let lines = polylines(&svg);
    let areas = panels(&svg, &lines);
    assert_eq!(areas.len(), 5, "θ0, θ1, τ, e0, e1");
    let drawn = curves(&svg, &lines);
    let colours: Vec<&str> = {
        let mut c: Vec<&str> = drawn.iter().map(|l| l.stroke.as_str()).collect();
        c.dedup();
        c.sort();
        c.dedup();
        c
    };
    assert_eq!(colours.len(), 2, "one colour per input file: {colours:?}");
    let mut runs_in_theta0 = vec![0; colours.len()];
    for curve in &drawn {
        let k = areas.iter().position(|a| a.contains(curve.points[0])).expect("each curve starts in a panel");
        let area = &areas[k];
        for &pt in &curve.points {
            assert!(area.contains(pt), "point {pt:?} of a curve in panel {k} lies outside it");
        }
        if k < 2 {
            // Wrapped angles: within [−π, π] (a pixel of rounding), and no segment spans more than π.
            let px = area.b.abs();
            for w in curve.points.windows(2) {
                let (u, v) = (area.value(w[0].1), area.value(w[1].1));
                assert!(u.abs() <= PI + 2.0 * px && v.abs() <= PI + 2.0 * px, "panel {k}: {u} or {v} outside [−π, π]");
                assert!((v - u).abs() <= PI, "panel {k}: a segment joins {u} rad to {v} rad across the panel");
            }
        }
        if k == 0 {
            runs_in_theta0[colours.iter().position(|&c| c == curve.stroke).unwrap()] += 1;
        }
        if k == 3 {
            // e0 of one run against the same run logged wrapped: the short way round, zero.
            let e = curve.points.iter().map(|pt| area.value(pt.1).abs()).fold(0.0, f64::max);
            assert!(e < 0.01, "e0 of a run against itself wrapped by the logger reaches {e} rad");
        }
    }
    assert_eq!(runs_in_theta0, vec![wraps + 1; colours.len()], "θ0 is broken at each of its {wraps} wraps, once");

    // Two different spinning runs: their wrapped error stays within [0, π].
    ok(&furuta(&["plot", p(&spin), p(&other), "--wrap", "--errors", "-o", p(&fig)]));
    let svg = std::fs::read_to_string(&fig).unwrap();
    let lines = polylines(&svg);
    let areas = panels(&svg, &lines);
    let e0: Vec<f64> = curves(&svg, &lines)
        .iter()
        .filter(|c| areas[3].contains(c.points[0]))
        .flat_map(|c| c.points.iter().map(|pt| areas[3].value(pt.1)))
        .collect();
    let (lo, hi) = e0.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let px = areas[3].b.abs();
    assert!(lo >= -2.0 * px && hi <= PI + 2.0 * px && hi > 1.0, "e0 spans {lo}..{hi} rad: within [0, π]");
}
