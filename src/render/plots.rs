//! Plots that read: SVG charts with axes, tick labels and titles, drawn with
//! `plotters` (its SVG backend: text stays text, no fonts are rasterised, so
//! the same data give the same bytes on every machine).
//!
//! - [`wrench_svg`]: the grasp wrench space's force and torque projections
//!   (3-D axes), the hull's points and edges, the origin and the largest
//!   ball of radius ε, with ε, force closure and the contact model in the
//!   title;
//! - [`bars_svg`]: one bar per label (the validation's held fraction per
//!   push direction);
//! - [`scatter_svg`]: a score against success (0/1, jittered
//!   deterministically), with the ROC AUC in the title.
//!
//! The data come in as plain numbers: this module knows nothing of grasps
//! or validation.

use plotters::prelude::*;

/// A plot that could not be drawn (plotters' error, as text).
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(String);

fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

const BLUE: RGBColor = RGBColor(60, 110, 190);
const RED: RGBColor = RGBColor(200, 80, 60);
const GREEN: RGBColor = RGBColor(40, 160, 70);
const GREY: RGBColor = RGBColor(120, 120, 120);

/// The grasp wrench space as two 3-D charts (forces fx, fy, fz left;
/// torques τx, τy, τz right): every primitive wrench's projection (dots),
/// the edges of each projection's convex hull, the origin (black) and the
/// largest ball's projection, a sphere of radius `epsilon` (green, three
/// great circles). `subtitle` names the contact model and cone; the title
/// gives ε and whether the grasp is force closure. Units: the wrench
/// space's (forces of unit sum; torques scaled by the torque scale).
pub fn wrench_svg(
    wrenches: &[[f64; 6]],
    epsilon: f64,
    force_closure: bool,
    subtitle: &str,
    size: (u32, u32),
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let title = format!(
            "grasp wrench space: ε = {epsilon:.4}, {} — {subtitle}",
            if force_closure {
                "force closure"
            } else {
                "not force closure"
            }
        );
        let root = root.titled(&title, ("sans-serif", 18)).map_err(err)?;
        let halves = root.split_evenly((1, 2));
        for (k, area) in halves.iter().enumerate() {
            let pts: Vec<(f64, f64, f64)> = wrenches
                .iter()
                .map(|w| (w[3 * k], w[3 * k + 1], w[3 * k + 2]))
                .collect();
            let e = pts
                .iter()
                .flat_map(|p| [p.0.abs(), p.1.abs(), p.2.abs()])
                .fold(epsilon, f64::max)
                .max(1e-9)
                * 1.1;
            let names = if k == 0 {
                ["fx", "fy", "fz"]
            } else {
                ["τx", "τy", "τz"]
            };
            let mut chart = ChartBuilder::on(area)
                .caption(
                    if k == 0 {
                        "force subspace (fx, fy, fz)"
                    } else {
                        "torque subspace (τx, τy, τz)"
                    },
                    ("sans-serif", 14),
                )
                .margin(12)
                .build_cartesian_3d(-e..e, -e..e, -e..e)
                .map_err(err)?;
            chart.with_projection(|mut p| {
                p.pitch = 0.45;
                p.yaw = 0.65;
                p.scale = 0.75;
                p.into_matrix()
            });
            chart
                .configure_axes()
                .max_light_lines(2)
                .tick_size(4)
                .label_style(("sans-serif", 10))
                .draw()
                .map_err(err)?;
            // Axis names at the positive ends.
            let label = ("sans-serif", 13).into_font().color(&BLACK);
            for (i, n) in names.iter().enumerate() {
                let mut at = [0.0; 3];
                at[i] = e;
                chart
                    .draw_series(std::iter::once(Text::new(
                        n.to_string(),
                        (at[0], at[1], at[2]),
                        label.clone(),
                    )))
                    .map_err(err)?;
            }
            let colour = if k == 0 { BLUE } else { RED };
            for (a, b) in hull_edges(&pts) {
                chart
                    .draw_series(LineSeries::new([pts[a], pts[b]], colour.mix(0.35)))
                    .map_err(err)?;
            }
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 2, colour.filled())))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (0.0, 0.0, 0.0),
                    3,
                    BLACK.filled(),
                )))
                .map_err(err)?;
            if epsilon > 0.0 {
                for plane in 0..3 {
                    let circle = (0..=64).map(|i| {
                        let t = std::f64::consts::TAU * i as f64 / 64.0;
                        let (c, s) = (epsilon * t.cos(), epsilon * t.sin());
                        match plane {
                            0 => (c, s, 0.0),
                            1 => (c, 0.0, s),
                            _ => (0.0, c, s),
                        }
                    });
                    chart
                        .draw_series(LineSeries::new(circle, GREEN.stroke_width(2)))
                        .map_err(err)?
                        .label(if plane == 0 {
                            "largest ball (radius ε)"
                        } else {
                            ""
                        });
                }
            }
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The edges of the convex hull of `pts` (index pairs, sorted, each once):
/// the hull's triangles ([`super::grasp::hull_mesh`]), or none when the
/// points span less than three dimensions.
fn hull_edges(pts: &[(f64, f64, f64)]) -> Vec<(usize, usize)> {
    let v: Vec<[f64; 3]> = pts.iter().map(|p| [p.0, p.1, p.2]).collect();
    // hull_mesh keeps the input's vertex indices.
    let mesh = super::grasp::hull_mesh(&v);
    let mut edges: Vec<(usize, usize)> = Vec::new();
    for t in &mesh.triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (i, j) = (a as usize, b as usize);
            edges.push((i.min(j), i.max(j)));
        }
    }
    edges.sort_unstable();
    edges.dedup();
    edges
}

/// One bar per `(label, value)` with values in [0, 1] (a fraction), the
/// count `n` under each label, a title and the y axis' name.
pub fn bars_svg(
    bars: &[(String, f64, usize)],
    title: &str,
    y_name: &str,
    size: (u32, u32),
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let n = bars.len().max(1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d((0..n - 1).into_segmented(), 0.0..1.05)
            .map_err(err)?;
        let labels: Vec<String> = bars
            .iter()
            .map(|(l, _, k)| format!("{l} (n={k})"))
            .collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_desc("push direction")
            .y_desc(y_name)
            .x_labels(n)
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                    labels.get(*i).cloned().unwrap_or_default()
                }
                SegmentValue::Last => String::new(),
            })
            .y_label_formatter(&|v| format!("{:.0} %", 100.0 * v))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(bars.iter().enumerate().map(|(i, (_, v, _))| {
                let mut r = Rectangle::new(
                    [
                        (SegmentValue::Exact(i), 0.0),
                        (SegmentValue::Exact(i + 1), *v),
                    ],
                    BLUE.mix(0.8).filled(),
                );
                r.set_margin(0, 0, 12, 12);
                r
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// `points` of (score, success) as dots at y = 1 (held, green) or 0
/// (failed, red), spread vertically by a deterministic jitter so equal
/// scores stay visible; the title gets the ROC AUC of the score predicting
/// success (`auc`, or "–" with one class only).
pub fn scatter_svg(
    points: &[(f64, bool)],
    x_name: &str,
    title: &str,
    auc: Option<f64>,
    size: (u32, u32),
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (mut lo, mut hi) = points
            .iter()
            .filter(|p| p.0.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.0), b.max(p.0))
            });
        if lo > hi {
            (lo, hi) = (0.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(1e-6);
        let caption = format!(
            "{title} (n = {}, ROC AUC {})",
            points.len(),
            auc.map(|a| format!("{a:.3}")).unwrap_or_else(|| "–".into())
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(lo - pad..hi + pad, -0.4..1.4)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_name)
            .y_desc("validated")
            .y_labels(3)
            .y_label_formatter(&|v: &f64| {
                if (*v - 1.0).abs() < 1e-9 {
                    "held".into()
                } else if v.abs() < 1e-9 {
                    "failed".into()
                } else {
                    String::new()
                }
            })
            .draw()
            .map_err(err)?;
        let mut rng = crate::util::SplitMix64::new(0x5CA7_7E12);
        let dots: Vec<(f64, f64, bool)> = points
            .iter()
            .filter(|p| p.0.is_finite())
            .map(|&(x, ok)| (x, if ok { 1.0 } else { 0.0 } + rng.range(-0.25, 0.25), ok))
            .collect();
        chart
            .draw_series(dots.iter().map(|&(x, y, ok)| {
                Circle::new((x, y), 3, if ok { GREEN } else { RED }.mix(0.7).filled())
            }))
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new(
                [(lo - pad, 0.5), (hi + pad, 0.5)],
                GREY.mix(0.4),
            ))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// One tile of [`captioned_sheet_svg`]: a PNG, its size in pixels, and the
/// caption's lines.
pub type Tile = (Vec<u8>, (u32, u32), Vec<String>);

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A contact sheet as one self-contained SVG: the tiles' PNGs (inline
/// `data:` images, shown at half size) in rows of `columns`, each captioned
/// with its lines under it, and `title` on top. Nothing is fetched to view
/// it; the text stays text.
pub fn captioned_sheet_svg(title: &str, tiles: &[Tile], columns: usize) -> String {
    use base64::Engine;
    let cols = columns.clamp(1, tiles.len().max(1));
    let (tw, th) = tiles
        .iter()
        .fold((1, 1), |(w, h), t| (w.max(t.1 .0 / 2), h.max(t.1 .1 / 2)));
    let lines = tiles.iter().map(|t| t.2.len()).max().unwrap_or(0) as u32;
    let cell_h = th + 8 + 16 * lines + 8;
    // Cells wide enough for their captions (≈ 7 px per character at 12 px),
    // the sheet for its title (≈ 9 px per character at 16 px).
    let longest = tiles
        .iter()
        .flat_map(|t| t.2.iter())
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0) as u32;
    let cw = tw.max(7 * longest + 8);
    let rows = tiles.len().div_ceil(cols) as u32;
    let w = (cols as u32 * (cw + 10) + 10).max(9 * title.chars().count() as u32 + 20);
    let h = 40 + rows * cell_h;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n\
         <text x=\"{}\" y=\"26\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"16\">{}</text>\n",
        w / 2,
        xml(title)
    );
    for (i, (png, _, caption)) in tiles.iter().enumerate() {
        let (c, r) = ((i % cols) as u32, (i / cols) as u32);
        let (x, y) = (10 + c * (cw + 10), 40 + r * cell_h);
        s += &format!(
            "<image x=\"{}\" y=\"{y}\" width=\"{tw}\" height=\"{th}\" href=\"data:image/png;base64,{}\"/>\n",
            x + (cw - tw) / 2,
            base64::engine::general_purpose::STANDARD.encode(png)
        );
        for (k, line) in caption.iter().enumerate() {
            s += &format!(
                "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"12\">{}</text>\n",
                x + cw / 2,
                y + th + 20 + 16 * k as u32,
                xml(line)
            );
        }
    }
    s += "</svg>\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let a = t.find('>')? + 1;
                let b = t.find("</text>")?;
                Some(t[a..b].trim().to_string())
            })
            .collect()
    }

    #[test]
    fn the_wrench_plot_has_its_title_axes_ticks_and_ball() {
        // The six unit force and torque directions: ε = 1/√2·... any positive value.
        let mut w = Vec::new();
        for k in 0..6 {
            for s in [-1.0, 1.0] {
                let mut v = [0.0; 6];
                v[k] = s;
                w.push(v);
            }
        }
        let svg = wrench_svg(&w, 0.4082, true, "SFCE, 8 edges, μ 0.5", (900, 450)).unwrap();
        let t = texts(&svg);
        assert!(
            t.iter().any(|s| s.contains("ε = 0.4082")
                && s.contains("force closure")
                && s.contains("SFCE")),
            "{t:?}"
        );
        for n in ["fx", "fy", "fz", "τx", "τy", "τz"] {
            assert!(t.iter().any(|s| s == n), "axis {n} named: {t:?}");
        }
        // Tick labels: numbers on the axes.
        assert!(
            t.iter().filter(|s| s.trim().parse::<f64>().is_ok()).count() >= 6,
            "{t:?}"
        );
        // The ball's three great circles per chart, in green.
        assert!(
            svg.matches("#28A046").count() >= 6,
            "largest-ball circles drawn"
        );
        assert_eq!(
            svg,
            wrench_svg(&w, 0.4082, true, "SFCE, 8 edges, μ 0.5", (900, 450)).unwrap()
        );
        let no = wrench_svg(&w, 0.0, false, "PF", (900, 450)).unwrap();
        assert!(texts(&no).iter().any(|s| s.contains("not force closure")));
        assert!(!no.contains("#28A046"), "no ball without ε");
    }

    #[test]
    fn a_captioned_sheet_places_every_tile_with_its_caption() {
        let tiles: Vec<Tile> = (0..5)
            .map(|i| {
                (
                    vec![i as u8; 4],
                    (200, 100),
                    vec![format!("rank {i}"), "ε 0.2 <held>".into()],
                )
            })
            .collect();
        let svg = captioned_sheet_svg("plan", &tiles, 4);
        assert_eq!(svg.matches("<image").count(), 5);
        assert!(svg.contains("rank 4") && svg.contains("ε 0.2 &lt;held&gt;"));
        // Two rows of 4 columns, each as wide as its longest caption
        // (12 characters: 7 · 12 + 8 = 92 < the 100-pixel tiles).
        assert!(svg.contains("width=\"450\""), "{}", &svg[..200]);
        assert_eq!(
            svg.matches("<image x=\"10\"").count(),
            2,
            "column 1 of both rows"
        );
    }

    #[test]
    fn bars_and_scatter_label_what_they_show() {
        let bars: Vec<(String, f64, usize)> = ["+x", "-x"]
            .iter()
            .map(|l| (l.to_string(), 0.5, 4))
            .collect();
        let svg = bars_svg(&bars, "held per direction", "held", (600, 400)).unwrap();
        let t = texts(&svg);
        assert!(t.iter().any(|s| s.contains("+x (n=4)")), "{t:?}");
        assert!(t.iter().any(|s| s == "push direction"), "{t:?}");
        assert!(t.iter().any(|s| s.contains("50 %")), "{t:?}");
        let pts = vec![(0.1, false), (0.2, true), (0.3, true)];
        let svg = scatter_svg(&pts, "ε", "ε vs success", Some(1.0), (600, 400)).unwrap();
        let t = texts(&svg);
        assert!(
            t.iter()
                .any(|s| s.contains("ROC AUC 1.000") && s.contains("n = 3")),
            "{t:?}"
        );
        assert!(
            t.iter().any(|s| s == "held") && t.iter().any(|s| s == "failed"),
            "{t:?}"
        );
        assert_eq!(svg.matches("<circle").count(), 3);
    }
}
