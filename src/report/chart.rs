//! Line charts with plotters, as PNG (bitmap backend into an RGB buffer, encoded by `png`) and
//! SVG, with the embedded DejaVu Sans (plotters' `ab_glyph` feature: no system fonts needed).
//! Same input, same bytes.
//!
//! Layout: the plot on the left with headroom above the data (the axes never end on a line),
//! the legend in a panel on the right, so it never covers data. In PNG a thick line is drawn
//! segment by segment in pixel coordinates (consecutive points on the same pixel merged):
//! plotters' bitmap backend fills a whole thick polyline as one polygon, which leaves gaps where
//! a dense, back-and-forth line (fig. 15a's LTR) overlaps itself and where two points share a
//! pixel (a zero-length direction); the SVG backend writes a polyline and has neither problem.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::ReportError;

/// The font every label uses (registered once as `sans-serif`).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
pub(super) const FAMILY: &str = "sans-serif";

pub(super) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded file is a valid TrueType font; a failure would be a build defect, and
        // plotters then draws no text rather than failing.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// A limit or reference curve: dashed, black.
    pub reference: bool,
    /// Draw a marker at each point.
    pub markers: bool,
}

/// A chart.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label with its unit.
    pub x_label: String,
    /// y-axis label with its unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// The lines.
    pub series: Vec<Series>,
}

pub(super) const WIDTH: u32 = 1200;
pub(super) const HEIGHT: u32 = 640;
/// The legend panel right of the plot, px.
const LEGEND_WIDTH: u32 = 250;
/// Headroom above the data (and room below it unless the axis starts at 0), as a share of the
/// data range (linear) or of its decades (log; at least 0.1 decade).
const HEADROOM: f64 = 0.08;
/// Legend text wraps at this many characters.
const LEGEND_CHARS: usize = 28;

pub(super) const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

impl Chart {
    fn bounds(&self) -> Option<((f64, f64), (f64, f64))> {
        let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
        let pts = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| ok(*x, self.x_log) && ok(*y, self.y_log));
        let mut b: Option<((f64, f64), (f64, f64))> = None;
        for &(x, y) in pts {
            b = Some(match b {
                None => ((x, x), (y, y)),
                Some(((x0, x1), (y0, y1))) => ((x0.min(x), x1.max(x)), (y0.min(y), y1.max(y))),
            });
        }
        let ((x0, x1), (y0, y1)) = b?;
        let pad = |lo: f64, hi: f64, log: bool, zero: bool| {
            if log {
                let (l, h) = (lo.log10(), hi.log10());
                let d = ((h - l) * HEADROOM).max(0.1);
                (10f64.powf(l - d), 10f64.powf(h + d))
            } else {
                // The headroom is a share of the range shown (from 0 when the axis starts there).
                let from_zero = zero && lo >= 0.0;
                let base = if from_zero { 0.0 } else { lo };
                let d = if hi > base {
                    (hi - base) * HEADROOM
                } else {
                    lo.abs().max(1.0) * 0.1
                };
                (if from_zero { 0.0 } else { lo - d }, hi + d)
            }
        };
        Some((
            pad(x0, x1, self.x_log, false),
            pad(y0, y1, self.y_log, true),
        ))
    }

    /// Writes `stem.png` and/or `stem.svg` in `dir`; returns the files written.
    pub fn write(
        &self,
        dir: &Path,
        stem: &str,
        formats: &[String],
    ) -> Result<Vec<PathBuf>, ReportError> {
        let batch = crate::config::SyncBatch::default();
        let out = self.write_into(&batch, dir, stem, formats)?;
        batch
            .persist()
            .map_err(|(path, source)| ReportError::Io { path, source })?;
        Ok(out)
    }

    /// As [`Chart::write`], the files into `batch` (synced and renamed by its `persist`).
    pub fn write_into(
        &self,
        batch: &crate::config::SyncBatch,
        dir: &Path,
        stem: &str,
        formats: &[String],
    ) -> Result<Vec<PathBuf>, ReportError> {
        register_font();
        let mut out = Vec::new();
        for f in formats {
            let path = dir.join(format!("{stem}.{f}"));
            let bytes = match f.as_str() {
                "svg" => {
                    let mut text = String::new();
                    {
                        let root =
                            SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
                        self.draw(&root, false)
                            .map_err(|m| ReportError::draw(stem, m))?;
                        root.present()
                            .map_err(|e| ReportError::draw(stem, e.to_string()))?;
                    }
                    text.into_bytes()
                }
                _ => {
                    let mut rgb = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
                    {
                        let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT))
                            .into_drawing_area();
                        self.draw(&root, true)
                            .map_err(|m| ReportError::draw(stem, m))?;
                        root.present()
                            .map_err(|e| ReportError::draw(stem, e.to_string()))?;
                    }
                    encode_png(&rgb).map_err(|m| ReportError::draw(stem, m))?
                }
            };
            batch
                .write(&path, &bytes)
                .map_err(|source| ReportError::Io {
                    path: path.clone(),
                    source,
                })?;
            out.push(path);
        }
        Ok(out)
    }

    /// Draws the chart; `segments`: thick lines as pixel segments (the bitmap backend).
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        segments: bool,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (plot, legend) = root.split_horizontally(WIDTH - LEGEND_WIDTH);
        // Without data: the axes and their labels anyway, and a note.
        let empty = |log: bool| if log { (1.0, 10.0) } else { (0.0, 1.0) };
        let ((x0, x1), (y0, y1)) = self
            .bounds()
            .unwrap_or((empty(self.x_log), empty(self.y_log)));
        let entries = match (self.x_log, self.y_log) {
            (false, false) => self.draw_in(&plot, x0..x1, y0..y1, segments),
            (true, false) => self.draw_in(&plot, (x0..x1).log_scale(), y0..y1, segments),
            (false, true) => self.draw_in(&plot, x0..x1, (y0..y1).log_scale(), segments),
            (true, true) => {
                self.draw_in(&plot, (x0..x1).log_scale(), (y0..y1).log_scale(), segments)
            }
        }?;
        draw_legend(&legend, &entries)
    }

    /// Draws axes and lines; returns the legend entries (name, colour, reference).
    fn draw_in<DB, X, Y>(
        &self,
        root: &DrawingArea<DB, Shift>,
        x: X,
        y: Y,
        segments: bool,
    ) -> Result<Vec<(String, RGBColor, bool)>, String>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FAMILY, 22).into_font())
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x, y)
            .map_err(e)?;
        let tick = |v: &f64| tick_label(*v);
        chart
            .configure_mesh()
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style((FAMILY, 14).into_font())
            .axis_desc_style((FAMILY, 16).into_font())
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        let mut colour = 0;
        let mut entries = Vec::new();
        for s in &self.series {
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(a, b)| {
                    a.is_finite()
                        && b.is_finite()
                        && (!self.x_log || *a > 0.0)
                        && (!self.y_log || *b > 0.0)
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            let color = if s.reference {
                BLACK
            } else {
                let c = COLORS[colour % COLORS.len()];
                colour += 1;
                c
            };
            let style = ShapeStyle::from(&color).stroke_width(2);
            if s.reference {
                chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
                    .map_err(e)?;
            } else if segments {
                let mut pixels: Vec<(i32, i32)> =
                    pts.iter().map(|p| chart.backend_coord(p)).collect();
                pixels.dedup();
                for pair in pixels.windows(2) {
                    root.draw(&PathElement::new(vec![pair[0], pair[1]], style))
                        .map_err(e)?;
                }
            } else {
                chart
                    .draw_series(LineSeries::new(pts.clone(), style))
                    .map_err(e)?;
            }
            entries.push((s.name.clone(), color, s.reference));
            if s.markers {
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled())))
                    .map_err(e)?;
            }
        }
        if self.series.iter().all(|s| s.points.is_empty()) {
            root.draw(&Text::new(
                "no data in the tables for this figure",
                (120, 80),
                (FAMILY, 18).into_font(),
            ))
            .map_err(e)?;
        }
        Ok(entries)
    }
}

/// The legend panel: a line sample (dashed for references) and the wrapped name per entry.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, RGBColor, bool)],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = (FAMILY, 14).into_font();
    let mut y = 64;
    for (name, color, reference) in entries {
        let style = ShapeStyle::from(color).stroke_width(2);
        let samples: &[(i32, i32)] = if *reference {
            &[(4, 14), (20, 30)]
        } else {
            &[(4, 30)]
        };
        for (a, b) in samples {
            area.draw(&PathElement::new(vec![(*a, y), (*b, y)], style))
                .map_err(e)?;
        }
        for text in wrap(name, LEGEND_CHARS) {
            area.draw(&Text::new(text, (38, y - 8), font.clone()))
                .map_err(e)?;
            y += 17;
        }
        y += 8;
    }
    Ok(())
}

/// Words into lines of at most `width` characters (a longer word is cut into pieces).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let pieces = text.split_whitespace().flat_map(|w| {
        let chars: Vec<char> = w.chars().collect();
        chars
            .chunks(width)
            .map(|c| c.iter().collect::<String>())
            .collect::<Vec<_>>()
    });
    for word in pieces {
        let word = word.as_str();
        match lines.last_mut() {
            Some(l) if l.chars().count() + 1 + word.chars().count() <= width => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// A short tick label: plain decimals from 1e-3 to 1e5, else `1e-7`.
pub(super) fn tick_label(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

fn encode_png(rgb: &[u8]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, WIDTH, HEIGHT);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| e.to_string())?;
        w.write_image_data(rgb).map_err(|e| e.to_string())?;
        w.finish().map_err(|e| e.to_string())?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(points: Vec<(f64, f64)>, y_log: bool) -> Chart {
        Chart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_log: false,
            y_log,
            series: vec![Series {
                name: "a".into(),
                points,
                reference: false,
                markers: false,
            }],
        }
    }

    /// The y axis ends above the data by the headroom share of the range shown: from 0 for
    /// positive data (the frame never sits on the top line), one tenth of a decade at least on
    /// a log axis.
    #[test]
    fn headroom_above_the_data() {
        let (_, (y0, y1)) = chart(vec![(0.0, 1.25), (1.0, 1.32)], false)
            .bounds()
            .unwrap();
        assert_eq!(y0, 0.0);
        assert!((y1 - 1.32 * (1.0 + HEADROOM)).abs() < 1e-12, "{y1}");
        let (_, (_, y1)) = chart(vec![(0.0, -2.0), (1.0, 1.0)], false)
            .bounds()
            .unwrap();
        assert!((y1 - (1.0 + 3.0 * HEADROOM)).abs() < 1e-12, "{y1}");
        let (_, (_, y1)) = chart(vec![(1.0, 0.01), (2.0, 0.02)], true)
            .bounds()
            .unwrap();
        assert!(y1 >= 0.02 * 10f64.powf(0.1) * (1.0 - 1e-12), "{y1}");
    }

    #[test]
    fn legend_text_wraps_and_cuts_long_words() {
        assert_eq!(
            wrap("U_b = 10 m/s", LEGEND_CHARS),
            vec!["U_b = 10 m/s".to_string()]
        );
        let lines = wrap("iso2631_1978_reduced_comfort_1min_lateral curve", 28);
        assert_eq!(
            lines,
            vec![
                "iso2631_1978_reduced_comfort".to_string(),
                "_1min_lateral curve".to_string()
            ]
        );
        assert!(lines.iter().all(|l| l.chars().count() <= 28));
    }
}
