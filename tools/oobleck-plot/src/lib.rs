//! Plots of oobleck outputs with the `plotters` crate: PNG (bitmap backend, encoded
//! by the `png` crate) or SVG, chosen by the output file's extension. Text is drawn
//! with the bundled DejaVu Sans Mono font (assets/, its licence beside it) through
//! plotters' `ab_glyph` backend, so no system font is needed.
//!
//! Figures: [`LinePlot`] (series, flow curve with error bars on log axes, g(r),
//! P(f), cluster sizes), [`Scatter`] (labelled points on log-log axes: cost against error), [`PolarMap`] (g(r, theta) in the flow-gradient plane) and
//! [`Slice`] (particles as circles, contact forces as lines whose width follows the
//! force). The table readers that fill them are in [`figures`].

pub mod figures;

use std::path::Path;

use anyhow::Context;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The font, registered once as "sans-serif".
static FONT: &[u8] = include_bytes!("../assets/DejaVuSansMono.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // the bundled file is a valid TrueType font: failure is a build defect
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).unwrap_or_else(|_| panic!("bundled font is not readable"));
    });
}

/// Something that draws itself on any plotters backend.
pub trait Figure {
    /// Draw on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Render `fig` to `path` (`.png` or `.svg`) at `size` pixels, atomically. The
/// key-values `meta` (the provenance) go into PNG `tEXt` chunks, or into an XML
/// comment before the SVG root element.
pub fn render(fig: &impl Figure, path: &Path, size: (u32, u32), meta: &[(String, String)]) -> anyhow::Result<()> {
    register_font();
    if size.0 < 100 || size.1 < 100 || size.0 > 10_000 || size.1 > 10_000 {
        anyhow::bail!("option --width/--height = {}x{} is out of range: each must be in [100, 10000] pixels", size.0, size.1);
    }
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "png" => {
            let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
                fig.draw(&root).map_err(|e| anyhow::anyhow!("{}: drawing failed: {e}", path.display()))?;
                root.present().map_err(|e| anyhow::anyhow!("{}: {e:?}", path.display()))?;
            }
            oobleck_formats::write_atomically(path, |tmp| -> anyhow::Result<()> {
                let file = std::io::BufWriter::new(std::fs::File::create(tmp)?);
                let mut enc = png::Encoder::new(file, size.0, size.1);
                enc.set_color(png::ColorType::Rgb);
                enc.set_depth(png::BitDepth::Eight);
                for (k, v) in meta {
                    enc.add_text_chunk(k.clone(), v.clone())?;
                }
                let mut w = enc.write_header()?;
                w.write_image_data(&buf)?;
                w.finish()?;
                Ok(())
            })
            .with_context(|| format!("{}", path.display()))
            .context(oobleck_cli::exit::OutputFailure)
        }
        "svg" => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                fig.draw(&root).map_err(|e| anyhow::anyhow!("{}: drawing failed: {e}", path.display()))?;
                root.present().map_err(|e| anyhow::anyhow!("{}: {e:?}", path.display()))?;
            }
            let mut comment = String::from("<!--\n");
            for (k, v) in meta {
                comment.push_str(&format!("{k}: {}\n", v.replace("--", "- -")));
            }
            comment.push_str("-->\n");
            let text = comment + &text;
            oobleck_formats::write_atomically(path, |tmp| std::fs::write(tmp, &text).map_err(anyhow::Error::from))
                .with_context(|| format!("{}", path.display()))
                .context(oobleck_cli::exit::OutputFailure)
        }
        _ => anyhow::bail!("{}: unknown image type: the output must end in .png or .svg", path.display()),
    }
}

/// Colours of successive lines.
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// A line (or points) plot of one or more series, optionally with vertical error
/// bars and logarithmic axes.
#[derive(Clone, Debug, Default)]
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// (legend, points) of each series.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Error half-widths of each series' points (same order; an empty list: no error bars).
    pub errors: Vec<Vec<f64>>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Draw markers at the points.
    pub markers: bool,
}

impl LinePlot {
    fn usable(&self, p: &(f64, f64)) -> bool {
        p.0.is_finite() && p.1.is_finite() && (!self.log_x || p.0 > 0.0) && (!self.log_y || p.1 > 0.0)
    }

    /// The axis ranges covering every usable point (and error bar), padded.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for (k, (_, pts)) in self.series.iter().enumerate() {
            for (i, p) in pts.iter().enumerate() {
                if self.usable(p) {
                    xs.push(p.0);
                    ys.push(p.1);
                    if let Some(e) = self.errors.get(k).and_then(|e| e.get(i)) {
                        let e = e.abs();
                        if e.is_finite() {
                            ys.push(p.1 + e);
                            if !self.log_y || p.1 - e > 0.0 {
                                ys.push(p.1 - e);
                            }
                        }
                    }
                }
            }
        }
        let span = |v: &[f64], log: bool| {
            let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
            if !lo.is_finite() {
                return if log { (0.1, 10.0) } else { (0.0, 1.0) };
            }
            if log {
                let (l, h) = (lo.log10(), hi.log10());
                let pad = ((h - l) * 0.05).max(0.05);
                (10f64.powf(l - pad), 10f64.powf(h + pad))
            } else {
                let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
                (lo - pad, hi + pad)
            }
        };
        (span(&xs, self.log_x), span(&ys, self.log_y))
    }

    fn body<DB: DrawingBackend, X, Y>(&self, root: &DrawingArea<DB, Shift>, xr: X, yr: Y) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr, yr)
            .map_err(err)?;
        chart.configure_mesh().x_desc(&self.x_label).y_desc(&self.y_label).label_style(("sans-serif", 14)).draw().map_err(err)?;
        for (k, (name, pts)) in self.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let good: Vec<(f64, f64)> = pts.iter().copied().filter(|p| self.usable(p)).collect();
            let s = chart.draw_series(LineSeries::new(good.clone(), colour.stroke_width(2))).map_err(err)?;
            if self.series.len() > 1 {
                s.label(name.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            }
            if self.markers {
                chart.draw_series(good.iter().map(|p| Circle::new(*p, 3, colour.filled()))).map_err(err)?;
            }
            if let Some(e) = self.errors.get(k).filter(|e| !e.is_empty()) {
                let bars: Vec<PathElement<(f64, f64)>> = pts
                    .iter()
                    .zip(e)
                    .filter(|(p, e)| self.usable(p) && e.is_finite())
                    .map(|(p, e)| {
                        let lo = if self.log_y && p.1 - e.abs() <= 0.0 { p.1 * 1e-3 } else { p.1 - e.abs() };
                        PathElement::new(vec![(p.0, lo), (p.0, p.1 + e.abs())], colour.stroke_width(2))
                    })
                    .collect();
                chart.draw_series(bars).map_err(err)?;
            }
        }
        if self.series.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(err)?;
        }
        Ok(())
    }
}

impl Figure for LinePlot {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        match (self.log_x, self.log_y) {
            (false, false) => self.body(root, x0..x1, y0..y1),
            (true, false) => self.body(root, (x0..x1).log_scale(), y0..y1),
            (false, true) => self.body(root, x0..x1, (y0..y1).log_scale()),
            (true, true) => self.body(root, (x0..x1).log_scale(), (y0..y1).log_scale()),
        }
    }
}

/// A tick label of a log axis: the shortest decimal of `v` at 3 significant digits, in
/// exponent form below 1e-2 and from 1e4 (the default label prints a rounded `1e-4` as
/// `0.0000999999999e-5`).
pub fn log_tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-2..1e4).contains(&a) {
        let e = format!("{v:.2e}");
        let (m, x) = e.split_once('e').unwrap_or((&e, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{x}")
    } else {
        let digits = (2 - a.log10().floor() as i32).max(0) as usize;
        let t = format!("{v:.digits$}");
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    }
}

/// One group of labelled points of a [`Scatter`], with an optional horizontal threshold line.
#[derive(Clone, Debug, Default)]
pub struct ScatterGroup {
    /// Legend.
    pub name: String,
    /// (x, y, vertical error half-width, label) of each point.
    pub points: Vec<(f64, f64, f64, String)>,
    /// A horizontal line at this y, drawn in the group's colour (e.g. a statistical error).
    pub threshold: Option<f64>,
}

/// Labelled points on log-log axes, in groups (one colour each), with vertical error bars.
#[derive(Clone, Debug, Default)]
pub struct Scatter {
    /// Title.
    pub title: String,
    /// Axis label.
    pub x_label: String,
    /// Axis label.
    pub y_label: String,
    /// The groups.
    pub groups: Vec<ScatterGroup>,
}

impl Scatter {
    /// Points with positive finite coordinates (drawable on log axes).
    fn usable(p: &(f64, f64, f64, String)) -> bool {
        p.0.is_finite() && p.1.is_finite() && p.0 > 0.0 && p.1 > 0.0
    }

    /// Log ranges covering every usable point, error bar top and threshold, padded.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let as_line = LinePlot {
            series: self
                .groups
                .iter()
                .map(|g| {
                    let mut pts: Vec<(f64, f64)> =
                        g.points.iter().filter(|p| Self::usable(p)).flat_map(|p| [(p.0, p.1), (p.0, p.1 + p.2.abs())]).collect();
                    if let (Some(t), Some(x)) = (g.threshold, pts.first().map(|p| p.0)) {
                        pts.push((x, t));
                    }
                    (g.name.clone(), pts)
                })
                .collect(),
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        as_line.ranges()
    }
}

impl Figure for Scatter {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&|v| log_tick(*v))
            .y_label_formatter(&|v| log_tick(*v))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        for (k, g) in self.groups.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let good: Vec<&(f64, f64, f64, String)> = g.points.iter().filter(|p| Self::usable(p)).collect();
            let s = chart.draw_series(good.iter().map(|p| Circle::new((p.0, p.1), 4, colour.filled()))).map_err(err)?;
            s.label(g.name.clone()).legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
            let bars = good.iter().filter(|p| p.2.is_finite() && p.2 != 0.0).map(|p| {
                let lo = if p.1 - p.2.abs() > y0 { p.1 - p.2.abs() } else { y0 };
                PathElement::new(vec![(p.0, lo), (p.0, p.1 + p.2.abs())], colour.stroke_width(1))
            });
            chart.draw_series(bars).map_err(err)?;
            let labels = good
                .iter()
                .map(|p| EmptyElement::at((p.0, p.1)) + Text::new(p.3.clone(), (6, -6), ("sans-serif", 12).into_font().color(&colour)));
            chart.draw_series(labels).map_err(err)?;
            if let Some(t) = g.threshold.filter(|t| t.is_finite() && *t > 0.0) {
                chart.draw_series(LineSeries::new([(x0, t), (x1, t)], colour.mix(0.6).stroke_width(1))).map_err(err)?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        Ok(())
    }
}

/// The part of `root` whose plotting region (inside the label areas and margins of
/// the spatial figures: 60 + 30 px across, 45 + 30 + 40 px down) has the data aspect
/// ratio `aspect` = width / height, centred; so that circles stay circles.
fn with_aspect<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, aspect: f64) -> DrawingArea<DB, Shift> {
    let (w, h) = root.dim_in_pixel();
    let (pw, ph) = (w.saturating_sub(90) as f64, h.saturating_sub(115) as f64);
    if !(pw > 0.0 && ph > 0.0 && aspect.is_finite() && aspect > 0.0) {
        return root.clone();
    }
    if pw / ph > aspect {
        let extra = (pw - ph * aspect) as u32;
        root.margin(0u32, 0u32, extra / 2, extra - extra / 2)
    } else {
        let extra = (ph - pw / aspect) as u32;
        root.margin(extra / 2, extra - extra / 2, 0u32, 0u32)
    }
}

/// A simple perceptual colour map (dark blue - teal - yellow) of t in [0, 1].
pub fn colour_map(t: f64) -> RGBColor {
    let stops = [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (stops.len() - 1) as f64;
    let k = (x.floor() as usize).min(stops.len() - 2);
    let f = x - k as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(mix(stops[k].0, stops[k + 1].0), mix(stops[k].1, stops[k + 1].1), mix(stops[k].2, stops[k + 1].2))
}

/// g(r, theta) drawn in the flow-gradient plane: each (r, theta) cell as an annular
/// sector at theta and theta + pi (a pair distribution is centrosymmetric), coloured
/// by g from 0 to `g_max`.
#[derive(Clone, Debug)]
pub struct PolarMap {
    /// Title.
    pub title: String,
    /// Cells: r_lo, r_hi, theta_lo, theta_hi (rad), g.
    pub cells: Vec<[f64; 5]>,
    /// Upper end of the colour scale.
    pub g_max: f64,
}

impl Figure for PolarMap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        let r = self.cells.iter().map(|c| c[1]).fold(1e-9, f64::max);
        let title = format!("{} (colour: g from 0 to {:.2})", self.title, self.g_max);
        let area = with_aspect(root, 1.0);
        let mut chart = ChartBuilder::on(&area)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(-r..r, -r..r)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (flow) / a")
            .y_desc("y (gradient) / a")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let mut polys = Vec::new();
        for c in &self.cells {
            let colour = colour_map(c[4] / self.g_max);
            for shift in [0.0, std::f64::consts::PI] {
                let steps = 6;
                let mut pts = Vec::with_capacity(2 * steps + 2);
                for s in 0..=steps {
                    let t = c[2] + (c[3] - c[2]) * s as f64 / steps as f64 + shift;
                    pts.push((c[1] * t.cos(), c[1] * t.sin()));
                }
                for s in (0..=steps).rev() {
                    let t = c[2] + (c[3] - c[2]) * s as f64 / steps as f64 + shift;
                    pts.push((c[0] * t.cos(), c[0] * t.sin()));
                }
                polys.push(Polygon::new(pts, colour.filled()));
            }
        }
        chart.draw_series(polys).map_err(err)?;
        Ok(())
    }
}

/// A slice of a frame: particle cross-sections as circles (colour by species) and
/// contacts as lines between centres whose width grows with the normal force.
#[derive(Clone, Debug)]
pub struct Slice {
    /// Title.
    pub title: String,
    /// Box edges lx, ly (units of a).
    pub lx: f64,
    /// Box height.
    pub ly: f64,
    /// Circles: x, y, radius of the cross-section, species.
    pub circles: Vec<(f64, f64, f64, u32)>,
    /// Contact lines: x1, y1, x2, y2, normal force (force unit of the run).
    pub lines: Vec<(f64, f64, f64, f64, f64)>,
    /// Largest line width, pixels.
    pub max_width: f64,
}

impl Slice {
    /// Line width in pixels of a force: 1 px plus up to `max_width` in proportion to
    /// the force over the largest force of the picture (non-positive forces: 1 px).
    pub fn width_of(&self, f: f64) -> u32 {
        let fmax = self.lines.iter().map(|l| l.4).fold(0.0, f64::max);
        if fmax > 0.0 && f > 0.0 {
            1 + (self.max_width * f / fmax).round() as u32
        } else {
            1
        }
    }
}

impl Figure for Slice {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(err)?;
        let area = with_aspect(root, self.lx / self.ly);
        let mut chart = ChartBuilder::on(&area)
            .caption(&self.title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..self.lx, 0.0..self.ly)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (flow) / a")
            .y_desc("y (gradient) / a")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let fills = [RGBColor(200, 200, 230), RGBColor(230, 200, 170), RGBColor(190, 225, 190), RGBColor(225, 190, 225)];
        let circles = self.circles.iter().map(|&(x, y, r, s)| {
            let pts: Vec<(f64, f64)> = (0..32)
                .map(|k| {
                    let t = 2.0 * std::f64::consts::PI * k as f64 / 32.0;
                    (x + r * t.cos(), y + r * t.sin())
                })
                .collect();
            Polygon::new(pts, fills[s as usize % fills.len()].filled())
        });
        chart.draw_series(circles).map_err(err)?;
        let outlines = self.circles.iter().map(|&(x, y, r, _)| {
            let pts: Vec<(f64, f64)> = (0..=32)
                .map(|k| {
                    let t = 2.0 * std::f64::consts::PI * k as f64 / 32.0;
                    (x + r * t.cos(), y + r * t.sin())
                })
                .collect();
            PathElement::new(pts, RGBColor(90, 90, 90).stroke_width(1))
        });
        chart.draw_series(outlines).map_err(err)?;
        let lines = self
            .lines
            .iter()
            .map(|&(x1, y1, x2, y2, f)| PathElement::new(vec![(x1, y1), (x2, y2)], RGBColor(180, 20, 20).stroke_width(self.width_of(f))));
        chart.draw_series(lines).map_err(err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::log_tick;

    /// Ticks of decades and in between, as written by hand.
    #[test]
    fn log_ticks_read_as_written() {
        let cases = [
            (1e-4, "1e-4"),
            (0.0000999999999, "1e-4"),
            (2.5e-6, "2.5e-6"),
            (0.01, "0.01"),
            (0.1, "0.1"),
            (1.0, "1"),
            (10.0, "10"),
            (1000.0, "1000"),
            (1e5, "1e5"),
            (0.05, "0.05"),
        ];
        for (v, want) in cases {
            assert_eq!(log_tick(v), want, "{v}");
        }
    }

    use super::*;

    #[test]
    fn line_width_follows_the_force_and_colours_span_the_map() {
        let s = Slice {
            title: String::new(),
            lx: 1.0,
            ly: 1.0,
            circles: vec![],
            lines: vec![(0.0, 0.0, 1.0, 1.0, 4.0), (0.0, 0.0, 1.0, 1.0, 1.0)],
            max_width: 6.0,
        };
        assert_eq!(s.width_of(4.0), 7);
        assert_eq!(s.width_of(2.0), 4);
        assert_eq!(s.width_of(-1.0), 1);
        assert!(s.width_of(1.0) < s.width_of(2.0));
        assert_eq!(colour_map(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour_map(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour_map(f64::NAN), colour_map(0.0));
    }

    #[test]
    fn log_ranges_skip_non_positive_points() {
        let p = LinePlot {
            series: vec![("a".into(), vec![(0.0, 1.0), (1.0, 10.0), (10.0, 100.0)])],
            log_x: true,
            log_y: true,
            ..Default::default()
        };
        let ((x0, x1), (y0, y1)) = p.ranges();
        assert!(x0 > 0.0 && x0 < 1.0 && x1 > 10.0, "x range {x0}..{x1}");
        assert!(y0 > 0.0 && y0 < 10.0 && y1 > 100.0);
    }
}
