//! PNG plots without system dependencies.
//!
//! plotters with the bitmap backend and the `ab_glyph` text renderer; the font
//! (Ubuntu Light from the `epaint_default_fonts` crate) is compiled into the
//! binary and registered from bytes, so a fresh machine with only cargo can
//! draw text: no fontconfig, no system fonts.
//!
//! API: a [`LinePlot`] holds a title, axis labels, [`AxisScale`]s and
//! [`Series`] (x, y) polylines with optional markers; [`LinePlot::write_png`]
//! writes one chart, [`write_panels_png`] several side by side.
//!
//! Legibility at the written size: text sizes follow each panel's height with
//! a floor that keeps tick-label digits ≥ 14 px high (`text::tick_font`); the
//! y-axis description is written horizontally above the axis; the legend goes
//! into the corner that hides the least data, and when every corner would
//! hide some, the y range is raised to give it a band of its own; labels may
//! carry combining hats (ΔV̂_r), which the embedded font lacks and `text`
//! draws. Files are
//! written atomically: rendered to a temporary file in the target directory,
//! then renamed over the target, so a reader never sees half a PNG.
//! Log axes skip non-positive and non-finite values (documented, not an error).

pub mod snapshot;
mod text;

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::prelude::*;

use crate::{Error, Result};

/// Font family name under which the embedded font is registered.
const FONT: &str = "sans-serif";

static REGISTER_FONT: Once = Once::new();

/// Register the embedded font once per process (idempotent).
fn register_fonts() {
    REGISTER_FONT.call_once(|| {
        // The bytes are a valid TrueType font shipped by the crate; failure would be
        // a packaging bug, and text then simply fails to draw with a clear error.
        for name in [FONT, "serif", "monospace"] {
            let _ = plotters::style::register_font(
                name,
                FontStyle::Normal,
                epaint_default_fonts::UBUNTU_LIGHT,
            );
        }
    });
}

/// Scale of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisScale {
    Linear,
    /// log10 axis: ticks at 1, 2, 5 × 10^k (or decades only for wide ranges).
    Log10,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    Line,
    Markers,
    LineAndMarkers,
}

/// One labelled polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Data points (x, y) in axis units.
    pub points: Vec<(f64, f64)>,
    pub style: SeriesStyle,
    /// Colour index into the built-in palette (cycled); `None`: the series index.
    pub colour: Option<usize>,
    /// Half-widths of vertical error bars at the points (y units, e.g. a 95 %
    /// confidence interval); non-finite entries draw no bar.
    pub y_errors: Option<Vec<f64>>,
}

impl Series {
    /// A line through `points` with markers at the points.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: SeriesStyle::LineAndMarkers,
            colour: None,
            y_errors: None,
        }
    }

    /// Same series with vertical error bars of half-width `errors[k]` at
    /// point k.
    pub fn with_y_errors(mut self, errors: Vec<f64>) -> Self {
        self.y_errors = Some(errors);
        self
    }

    /// Same series with another drawing style.
    pub fn with_style(mut self, style: SeriesStyle) -> Self {
        self.style = style;
        self
    }

    /// Same series with a fixed palette colour.
    pub fn with_colour(mut self, colour: usize) -> Self {
        self.colour = Some(colour);
        self
    }
}

/// A chart with several series.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: AxisScale,
    pub y_scale: AxisScale,
    pub series: Vec<Series>,
    /// Image size in pixels for [`LinePlot::write_png`].
    pub size: (u32, u32),
}

/// Distinct colours (Tableau 10), readable on white.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

impl LinePlot {
    /// An empty linear-linear chart of 900 × 600 pixels.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: String::new(),
            y_label: String::new(),
            x_scale: AxisScale::Linear,
            y_scale: AxisScale::Linear,
            series: Vec::new(),
            size: (900, 600),
        }
    }

    /// Set the axis labels.
    pub fn labels(mut self, x: impl Into<String>, y: impl Into<String>) -> Self {
        self.x_label = x.into();
        self.y_label = y.into();
        self
    }

    /// Set the axis scales.
    pub fn scales(mut self, x: AxisScale, y: AxisScale) -> Self {
        self.x_scale = x;
        self.y_scale = y;
        self
    }

    /// Add a series (a consuming builder step, not arithmetic: the name is
    /// kept because callers across the crate use it).
    #[allow(clippy::should_implement_trait)]
    pub fn add(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Set the image size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width, height);
        self
    }

    /// Render to `path` (PNG), atomically.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        write_panels_png(std::slice::from_ref(self), 1, self.size, path)
    }
}

/// Render `panels` in a grid of `columns` columns into one PNG of `size`
/// pixels at `path`, atomically (temporary file in the same directory, then rename).
pub fn write_panels_png(
    panels: &[LinePlot],
    columns: usize,
    size: (u32, u32),
    path: &Path,
) -> Result<()> {
    if panels.is_empty() || columns == 0 {
        return Err(Error::Invalid(
            "plot: need at least one panel and one column".into(),
        ));
    }
    if size.0 < 100 || size.1 < 100 || size.0 > 20_000 || size.1 > 20_000 {
        return Err(Error::Invalid(format!(
            "plot size {}x{}: allowed 100..=20000 pixels per side",
            size.0, size.1
        )));
    }
    register_fonts();
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let stem = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plot".into());
    // The bitmap backend picks the encoder from the extension: keep ".png" last.
    let tmp: PathBuf = dir.join(format!(".{stem}.{}.tmp.png", std::process::id()));
    let draw_err = |e: String| Error::io(path, std::io::Error::other(e));
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(e.to_string()))?;
        let rows = panels.len().div_ceil(columns);
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_panel(panel, area).map_err(draw_err)?;
        }
        root.present().map_err(|e| draw_err(e.to_string()))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Axis value → plotting coordinate (log10 for log axes); `None` if not drawable.
fn to_axis(v: f64, scale: AxisScale) -> Option<f64> {
    match scale {
        AxisScale::Linear if v.is_finite() => Some(v),
        AxisScale::Log10 if v.is_finite() && v > 0.0 => Some(v.log10()),
        _ => None,
    }
}

/// Range of the plotting coordinate with a margin; degenerate ranges widened.
fn axis_range(values: impl Iterator<Item = f64>, scale: AxisScale) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let pad = if scale == AxisScale::Log10 {
            0.5
        } else {
            0.5 * lo.abs().max(1.0)
        };
        lo -= pad;
        hi += pad;
    } else {
        let pad = 0.05 * (hi - lo);
        lo -= pad;
        hi += pad;
    }
    (lo, hi)
}

/// Tick positions in plotting coordinates.
fn ticks(lo: f64, hi: f64, scale: AxisScale) -> Vec<f64> {
    match scale {
        AxisScale::Linear => {
            let raw = (hi - lo) / 6.0;
            let mag = 10f64.powf(raw.log10().floor());
            let step = [1.0, 2.0, 5.0, 10.0]
                .into_iter()
                .map(|m| m * mag)
                .find(|s| *s >= raw)
                .unwrap_or(10.0 * mag);
            let first = (lo / step).ceil() as i64;
            let last = (hi / step).floor() as i64;
            (first..=last).map(|k| k as f64 * step).collect()
        }
        AxisScale::Log10 => {
            let decades = hi - lo;
            let mantissas: &[f64] = if decades > 2.5 {
                &[1.0]
            } else if decades > 1.2 {
                &[1.0, 2.0, 5.0]
            } else if decades > 0.6 {
                &[1.0, 2.0, 3.0, 5.0]
            } else {
                &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
            };
            let every = if decades > 12.0 {
                (decades / 8.0).ceil() as i64
            } else {
                1
            };
            let mut t = Vec::new();
            for k in (lo.floor() as i64)..=(hi.ceil() as i64) {
                if k.rem_euclid(every) != 0 {
                    continue;
                }
                for m in mantissas {
                    let v = k as f64 + m.log10();
                    if v >= lo && v <= hi {
                        t.push(v);
                    }
                }
            }
            if t.len() < 3 {
                // Less than a factor ~3 in range: nice linear ticks of the values.
                t = ticks(10f64.powf(lo), 10f64.powf(hi), AxisScale::Linear)
                    .into_iter()
                    .filter(|v| *v > 0.0)
                    .map(f64::log10)
                    .collect();
            }
            t
        }
    }
}

/// A linear plotting coordinate with our own tick positions (log axes are
/// drawn as linear axes of log10 values, so one type serves all four combinations).
struct TickedAxis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let frac = (value - self.lo) / (self.hi - self.lo);
        limit.0 + (frac * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Tick label of a plotting coordinate.
fn tick_label(v: f64, scale: AxisScale) -> String {
    let value = match scale {
        AxisScale::Linear => v,
        AxisScale::Log10 => 10f64.powf(v),
    };
    if value == 0.0 {
        return "0".into();
    }
    let a = value.abs();
    if (1e-2..1e4).contains(&a) {
        let s = format!("{value:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{value:.2e}");
        let (mant, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mant = mant.trim_end_matches('0').trim_end_matches('.');
        format!("{mant}e{exp}")
    }
}

/// One legend entry: label, colour, drawn as a line and/or a marker.
pub(crate) struct LegendEntry<'a> {
    pub label: &'a str,
    pub colour: RGBColor,
    pub line: bool,
    pub marker: bool,
}

/// Size and spacing of a boxed legend at a font size.
struct LegendLayout {
    pad: i32,
    sample: i32,
    row: i32,
    width: i32,
    height: i32,
}

impl LegendLayout {
    fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, plotters::coord::Shift>,
        entries: &[LegendEntry<'_>],
        font: f64,
    ) -> std::result::Result<Self, String> {
        let pad = (0.4 * font).round() as i32;
        let sample = (1.4 * font).round() as i32;
        let row = (1.3 * font).round() as i32;
        let mut label_w = 0;
        for e in entries {
            label_w = label_w.max(text::label_width(area, e.label, font)?);
        }
        Ok(Self {
            pad,
            sample,
            row,
            width: 3 * pad + sample + label_w,
            height: 2 * pad + row * entries.len() as i32,
        })
    }

    /// The top-left corner, inside `rect` (x0, y0, x1, y1), of the corner box
    /// covering the fewest of `points`, and that number; ties go to upper
    /// right, upper left, lower right, lower left.
    fn place(&self, rect: (i32, i32, i32, i32), points: &[(i32, i32)]) -> ((i32, i32), usize) {
        let (x0, y0, x1, y1) = rect;
        let (bw, bh, inset) = (self.width, self.height, self.pad);
        [
            (x1 - inset - bw, y0 + inset),
            (x0 + inset, y0 + inset),
            (x1 - inset - bw, y1 - inset - bh),
            (x0 + inset, y1 - inset - bh),
        ]
        .into_iter()
        .map(|(cx, cy)| {
            let n = points
                .iter()
                .filter(|&&(px, py)| px >= cx && px <= cx + bw && py >= cy && py <= cy + bh)
                .count();
            ((cx, cy), n)
        })
        .min_by_key(|c| c.1)
        .expect("four corners")
    }
}

/// Draw `entries` as a boxed legend with its top-left corner at `at` (in the
/// coordinates of `area`).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[LegendEntry<'_>],
    layout: &LegendLayout,
    (bx, by): (i32, i32),
    font: f64,
    marker: i32,
) -> std::result::Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let corner = [(bx, by), (bx + layout.width, by + layout.height)];
    area.draw(&Rectangle::new(corner, WHITE.mix(0.9).filled()))
        .map_err(|e| err(&e))?;
    area.draw(&Rectangle::new(corner, BLACK.mix(0.4).stroke_width(1)))
        .map_err(|e| err(&e))?;
    for (k, e) in entries.iter().enumerate() {
        let top = by + layout.pad + layout.row * k as i32;
        let mid = top + layout.row / 2;
        let (sx0, sx1) = (bx + layout.pad, bx + layout.pad + layout.sample);
        if e.line {
            area.draw(&PathElement::new(
                vec![(sx0, mid), (sx1, mid)],
                ShapeStyle::from(&e.colour).stroke_width(3),
            ))
            .map_err(|x| err(&x))?;
        }
        if e.marker {
            area.draw(&Circle::new(
                ((sx0 + sx1) / 2, mid),
                marker,
                e.colour.filled(),
            ))
            .map_err(|x| err(&x))?;
        }
        text::draw_label(
            area,
            e.label,
            (sx1 + layout.pad, mid - (0.45 * font).round() as i32),
            font,
            text::Align::Left,
        )?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    plot: &LinePlot,
    area: &DrawingArea<DB, plotters::coord::Shift>,
) -> std::result::Result<(), String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let pts: Vec<Vec<(f64, f64)>> = plot
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .filter_map(|&(x, y)| Some((to_axis(x, plot.x_scale)?, to_axis(y, plot.y_scale)?)))
                .collect()
        })
        .collect();
    // Error bars (x, y_lo, y_hi) in axis coordinates; their ends count in
    // the y range so that no bar is cut off.
    let bars: Vec<Vec<(f64, f64, f64)>> = plot
        .series
        .iter()
        .map(|s| {
            let Some(errors) = &s.y_errors else {
                return Vec::new();
            };
            s.points
                .iter()
                .zip(errors)
                .filter(|(_, e)| e.is_finite() && **e > 0.0)
                .filter_map(|(&(x, y), &e)| {
                    Some((
                        to_axis(x, plot.x_scale)?,
                        to_axis(y - e, plot.y_scale)?,
                        to_axis(y + e, plot.y_scale)?,
                    ))
                })
                .collect()
        })
        .collect();
    let (x0, x1) = axis_range(pts.iter().flatten().map(|p| p.0), plot.x_scale);
    let (y0, y1) = axis_range(
        pts.iter()
            .flatten()
            .map(|p| p.1)
            .chain(bars.iter().flatten().flat_map(|b| [b.1, b.2])),
        plot.y_scale,
    );
    let (w, h) = area.dim_in_pixel();
    // Sizes for the written image (see `text::tick_font`): tick labels and axis
    // descriptions at the tick font, the title a fifth larger, legends 0.9 of it.
    let font = text::tick_font(h);
    let title_font = 1.2 * font;
    let legend_font = 0.9 * font;
    let margin = (0.5 * font).round() as i32;
    let marker = (w.min(h) as i32 / 150).clamp(3, 6);
    // Header: the title, then the y-axis description written horizontally
    // above the axis (legible without turning the page, with room for its
    // symbols).
    let title_h = if plot.title.is_empty() {
        0
    } else {
        (1.5 * title_font).round() as i32
    };
    let y_desc_h = if plot.y_label.is_empty() {
        0
    } else {
        (1.4 * font).round() as i32
    };
    let (_, body) = area.split_vertically(title_h + y_desc_h);
    let x_desc_h = if plot.x_label.is_empty() {
        0.0
    } else {
        1.4 * font
    };
    let x_fmt = |v: &f64| tick_label(*v, plot.x_scale);
    let y_fmt = |v: &f64| tick_label(*v, plot.y_scale);
    let base = area.get_base_pixel();
    let entries: Vec<LegendEntry<'_>> = plot
        .series
        .iter()
        .enumerate()
        // A series with nothing to draw (all points non-finite, or off a log
        // axis) gets no legend entry: it would name a line the reader cannot find.
        .filter(|(k, s)| !s.label.is_empty() && !pts[*k].is_empty())
        .map(|(k, s)| LegendEntry {
            label: &s.label,
            colour: PALETTE[s.colour.unwrap_or(k) % PALETTE.len()],
            line: matches!(s.style, SeriesStyle::Line | SeriesStyle::LineAndMarkers),
            marker: matches!(s.style, SeriesStyle::Markers | SeriesStyle::LineAndMarkers),
        })
        .collect();
    let legend = LegendLayout::new(area, &entries, legend_font)?;
    // The chart for a y range, the plotting area in `area`'s coordinates, and
    // the data there (with points along the segments, so that the legend
    // avoids lines as well as markers).
    let build = |y_lo: f64, y_hi: f64| -> std::result::Result<_, String> {
        let y_coord = TickedAxis {
            lo: y_lo,
            hi: y_hi,
            ticks: ticks(y_lo, y_hi, plot.y_scale),
        };
        let mut tick_w = 0;
        for t in &y_coord.ticks {
            tick_w = tick_w.max(text::label_width(area, &y_fmt(t), font)?);
        }
        let chart = ChartBuilder::on(&body)
            .margin(margin)
            .margin_top(margin / 2)
            .x_label_area_size(1.6 * font + x_desc_h)
            .y_label_area_size(tick_w + margin + 10)
            .build_cartesian_2d(
                TickedAxis {
                    lo: x0,
                    hi: x1,
                    ticks: ticks(x0, x1, plot.x_scale),
                },
                y_coord,
            )
            .map_err(|e| err(&e))?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        let rect = (
            px.start - base.0,
            py.start - base.1,
            px.end - base.0,
            py.end - base.1,
        );
        let mut data = Vec::new();
        for points in &pts {
            let px: Vec<(i32, i32)> = points
                .iter()
                .map(|p| {
                    let (x, y) = chart.backend_coord(p);
                    (x - base.0, y - base.1)
                })
                .collect();
            for pair in px.windows(2) {
                for s in 1..8 {
                    data.push((
                        pair[0].0 + (pair[1].0 - pair[0].0) * s / 8,
                        pair[0].1 + (pair[1].1 - pair[0].1) * s / 8,
                    ));
                }
            }
            data.extend(px);
        }
        Ok((chart, rect, data))
    };
    let (mut chart, mut rect, mut data) = build(y0, y1)?;
    let mut spot = legend.place(rect, &data);
    if !entries.is_empty() && spot.1 > 0 {
        // Every corner hides data: raise the top of the y range so that the
        // legend gets a band of its own above the data.
        let band = (legend.height + 2 * legend.pad) as f64 / (rect.3 - rect.1).max(1) as f64;
        if band < 0.6 {
            let y_hi = y1 + (y1 - y0) * band / (1.0 - band);
            (chart, rect, data) = build(y0, y_hi)?;
            spot = legend.place(rect, &data);
        }
    }
    chart
        .configure_mesh()
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, font))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12))
        .draw()
        .map_err(|e| err(&e))?;
    text::draw_label(
        area,
        &plot.title,
        (w as i32 / 2, margin / 2 + (0.15 * title_font) as i32),
        title_font,
        text::Align::Centre,
    )?;
    text::draw_label(
        area,
        &plot.y_label,
        (margin, title_h + (0.2 * font) as i32),
        font,
        text::Align::Left,
    )?;
    text::draw_label(
        area,
        &plot.x_label,
        (
            (rect.0 + rect.2) / 2,
            h as i32 - margin - (1.1 * font).round() as i32,
        ),
        font,
        text::Align::Centre,
    )?;
    for (k, (series, points)) in plot.series.iter().zip(pts.iter()).enumerate() {
        let colour = PALETTE[series.colour.unwrap_or(k) % PALETTE.len()];
        let style = ShapeStyle::from(&colour).stroke_width(2);
        if matches!(
            series.style,
            SeriesStyle::Line | SeriesStyle::LineAndMarkers
        ) {
            chart
                .draw_series(LineSeries::new(points.iter().copied(), style))
                .map_err(|e| err(&e))?;
        }
        if matches!(
            series.style,
            SeriesStyle::Markers | SeriesStyle::LineAndMarkers
        ) {
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&p| Circle::new(p, marker, colour.filled())),
                )
                .map_err(|e| err(&e))?;
        }
        // Error bars with caps 2 % of the x range wide.
        let cap = 0.01 * (x1 - x0);
        for &(x, lo, hi) in &bars[k] {
            for segment in [
                vec![(x, lo), (x, hi)],
                vec![(x - cap, lo), (x + cap, lo)],
                vec![(x - cap, hi), (x + cap, hi)],
            ] {
                chart
                    .draw_series(std::iter::once(PathElement::new(segment, style)))
                    .map_err(|e| err(&e))?;
            }
        }
    }
    if !entries.is_empty() {
        draw_legend(area, &entries, &legend, spot.0, legend_font, marker)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_are_powers_and_labels_read_back() {
        let t = ticks(-4.2, -0.9, AxisScale::Log10);
        assert_eq!(t, vec![-4.0, -3.0, -2.0, -1.0]);
        assert_eq!(tick_label(-3.0, AxisScale::Log10), "1e-3");
        assert_eq!(tick_label(2.0, AxisScale::Log10), "100");
        let t = ticks(0.0, 1.0, AxisScale::Linear);
        assert_eq!(t.len(), 6);
        assert_eq!(tick_label(0.2, AxisScale::Linear), "0.2");
    }

    #[test]
    fn writes_a_png_atomically_and_skips_bad_log_points() {
        let dir = std::env::temp_dir().join(format!("shockjet-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.png");
        let plot = LinePlot::new("test")
            .labels("N", "L1")
            .scales(AxisScale::Log10, AxisScale::Log10)
            .add(Series::new(
                "a",
                vec![
                    (100.0, 1e-2),
                    (200.0, 5e-3),
                    (400.0, 0.0),
                    (800.0, f64::NAN),
                ],
            ))
            .add(
                Series::new("b", vec![(100.0, 2e-2), (800.0, 2e-3)])
                    .with_style(SeriesStyle::Markers),
            )
            .size(400, 300);
        plot.write_png(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // Only the target remains in the directory: the temporary was renamed.
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The legend goes to the corner with the fewest data points under it,
    /// upper right first among equals.
    #[test]
    fn legend_takes_the_emptiest_corner() {
        let layout = LegendLayout {
            pad: 5,
            sample: 20,
            row: 20,
            width: 100,
            height: 50,
        };
        let rect = (0, 0, 400, 300);
        assert_eq!(layout.place(rect, &[]), ((295, 5), 0));
        // Data in the upper right: the upper left is free.
        assert_eq!(layout.place(rect, &[(350, 20), (360, 30)]), ((5, 5), 0));
        // Data in both upper corners, more in the upper left: lower right.
        let pts = [(350, 20), (20, 20), (30, 30), (200, 150)];
        assert_eq!(layout.place(rect, &pts), ((295, 245), 0));
        // Every corner covered: the one covering fewest.
        let pts = [
            (350, 20),
            (20, 20),
            (30, 30),
            (350, 280),
            (360, 270),
            (20, 280),
            (30, 270),
        ];
        assert_eq!(layout.place(rect, &pts), ((295, 5), 1));
    }

    #[test]
    fn refuses_bad_sizes() {
        let p = LinePlot::new("x").size(10, 10);
        assert!(matches!(
            p.write_png(Path::new("/nonexistent/x.png")),
            Err(Error::Invalid(_))
        ));
    }
}
