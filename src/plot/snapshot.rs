//! Map pictures of the ring (paper Fig. 3): every grain drawn as a disc at
//! its true size, shaded by its speed on a perceptual colour map
//! ([`write_snapshot_png`]), or the gas pressure on the polar grid with the
//! grains drawn over it as dots ([`write_gas_field_png`]); each with a colour
//! bar whose ticks are as legible as the line plots' (the labels and sizes of
//! [`super::text`]). Written atomically like the line plots.

use std::path::Path;

use plotters::prelude::*;

use super::{text, tick_label, ticks, AxisScale, TickedAxis};
use crate::{Error, Result};

/// Framing of a snapshot picture.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Caption.
    pub title: String,
    /// Centre of the pictured box (m).
    pub centre: [f64; 2],
    /// Half-width of the square box (m).
    pub half: f64,
    /// Side of the square plot area (pixels), 200..=8000.
    pub pixels: u32,
}

/// The chart a map is drawn on: axes in mm.
type MapChart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<TickedAxis, TickedAxis>>;

/// The colour bar of a map: its caption (quantity and unit) and the range of
/// values mapped onto the viridis colour map.
struct ColourBar<'a> {
    caption: &'a str,
    lo: f64,
    hi: f64,
}

impl ColourBar<'_> {
    /// The colour of `v` (values outside the range, or not finite, take the
    /// nearer end; NaN the low end).
    fn colour(&self, v: f64) -> RGBColor {
        let f = if v.is_finite() {
            ((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0)
        } else if v == f64::INFINITY {
            1.0
        } else {
            0.0
        };
        ViridisRGB::get_color(f)
    }
}

fn check_frame(what: &str, frame: &Frame) -> Result<()> {
    if !frame.half.is_finite() || frame.half <= 0.0 || !(200..=8000).contains(&frame.pixels) {
        return Err(Error::Invalid(format!(
            "{what}: half-width {} m must be > 0, size {} px in 200..=8000",
            frame.half, frame.pixels
        )));
    }
    Ok(())
}

/// Draw grains (`position` m, `radius` m, `speed` m/s) into a square PNG
/// framed by `frame`.
pub fn write_snapshot_png(
    path: &Path,
    frame: &Frame,
    position: &[[f64; 2]],
    radius: &[f64],
    speed: &[f64],
) -> Result<()> {
    if position.len() != radius.len() || position.len() != speed.len() {
        return Err(Error::Invalid(format!(
            "snapshot plot: {} positions, {} radii, {} speeds; need equal lengths",
            position.len(),
            radius.len(),
            speed.len()
        )));
    }
    check_frame("snapshot plot", frame)?;
    let v_max = speed
        .iter()
        .cloned()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-300);
    let bar = ColourBar {
        caption: "|v| (m/s)",
        lo: 0.0,
        hi: v_max,
    };
    write_map_png(path, frame, &bar, |chart, px_per_m| {
        chart
            .draw_series(position.iter().zip(radius).zip(speed).map(|((x, r), v)| {
                Circle::new(
                    (x[0] * 1e3, x[1] * 1e3),
                    ((r * px_per_m).round() as i32).max(1),
                    bar.colour(*v).filled(),
                )
            }))
            .map(|_| ())
            .map_err(|e| e.to_string())
    })
}

/// A cell-centred field on a gas grid, for [`write_gas_field_png`].
pub struct GridField<'a> {
    /// The grid (cell (i, j) at index `j * n_r + i`).
    pub grid: &'a gas::Grid,
    /// Grid origin in the picture's frame (m).
    pub origin: [f64; 2],
    /// One value per cell, in the unit of `caption`.
    pub values: &'a [f64],
    /// Colour-bar caption: quantity and unit, e.g. "p (kPa)".
    pub caption: &'a str,
}

/// Draw a gas field on its grid (cells filled by value on the colour map)
/// with the grains (`position` m, `radius` m) over it as black dots of half
/// their radius, so the field shows between and under them.
pub fn write_gas_field_png(
    path: &Path,
    frame: &Frame,
    field: &GridField<'_>,
    position: &[[f64; 2]],
    radius: &[f64],
) -> Result<()> {
    let grid = field.grid;
    if field.values.len() != grid.cells() || position.len() != radius.len() {
        return Err(Error::Invalid(format!(
            "gas field plot: {} values for {} cells, {} positions for {} radii; need equal counts",
            field.values.len(),
            grid.cells(),
            position.len(),
            radius.len()
        )));
    }
    check_frame("gas field plot", frame)?;
    let (lo, hi) = field
        .values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return Err(Error::Invalid(format!(
            "gas field plot ({}): no finite value in the field",
            field.caption
        )));
    }
    // A uniform field still gets a bar of some extent.
    let pad = if hi > lo {
        0.0
    } else {
        1e-6 * lo.abs().max(1.0)
    };
    let bar = ColourBar {
        caption: field.caption,
        lo: lo - pad,
        hi: hi + pad,
    };
    let faces = grid.r_faces();
    let dt = grid.d_theta();
    // Cells wider than 5° in θ are drawn as several polygons of straight
    // chords, so arcs look round.
    let arcs = match grid.geometry() {
        gas::Geometry::Cylindrical => (dt / 5f64.to_radians()).ceil().max(1.0) as usize,
        gas::Geometry::Planar => 1,
    };
    let mm = |p: [f64; 2]| {
        (
            (field.origin[0] + p[0]) * 1e3,
            (field.origin[1] + p[1]) * 1e3,
        )
    };
    write_map_png(path, frame, &bar, |chart, px_per_m| {
        let mut cells = Vec::with_capacity(grid.cells() * arcs);
        let mut outlines = Vec::with_capacity(grid.cells() * arcs);
        for j in 0..grid.n_theta() {
            for i in 0..grid.n_r() {
                let colour = bar.colour(field.values[grid.index(i, j)]);
                for a in 0..arcs {
                    let s0 = (j as f64 + a as f64 / arcs as f64) * dt;
                    let s1 = (j as f64 + (a + 1) as f64 / arcs as f64) * dt;
                    let corners = vec![
                        mm(grid.cartesian(faces[i], s0)),
                        mm(grid.cartesian(faces[i + 1], s0)),
                        mm(grid.cartesian(faces[i + 1], s1)),
                        mm(grid.cartesian(faces[i], s1)),
                        mm(grid.cartesian(faces[i], s0)),
                    ];
                    // The fill leaves out edge pixels that two neighbours
                    // share; the outline in the cell's colour closes the seams.
                    outlines.push(PathElement::new(corners.clone(), colour.stroke_width(1)));
                    cells.push(Polygon::new(corners, colour.filled()));
                }
            }
        }
        chart.draw_series(cells).map_err(|e| e.to_string())?;
        chart.draw_series(outlines).map_err(|e| e.to_string())?;
        chart
            .draw_series(position.iter().zip(radius).map(|(x, r)| {
                Circle::new(
                    (x[0] * 1e3, x[1] * 1e3),
                    ((0.5 * r * px_per_m).round() as i32).max(1),
                    BLACK.filled(),
                )
            }))
            .map(|_| ())
            .map_err(|e| e.to_string())
    })
}

/// Render a square map framed by `frame`: axes in mm, title, the colour bar
/// of `bar` at the right, and what `draw` puts on the chart (it is given the
/// chart and its pixels per metre, equal in x and y).
fn write_map_png(
    path: &Path,
    frame: &Frame,
    bar: &ColourBar<'_>,
    draw: impl FnOnce(&mut MapChart<'_, '_>, f64) -> std::result::Result<(), String>,
) -> Result<()> {
    let Frame {
        ref title,
        centre,
        half,
        pixels,
    } = *frame;
    super::register_fonts();
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let stem = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "snapshot".into());
    let tmp = dir.join(format!(".{stem}.{}.tmp.png", std::process::id()));
    let err = |e: String| Error::io(path, std::io::Error::other(e));
    // Axes in mm with the line plots' ticks and labels; the colour bar in m/s.
    let (lo_x, hi_x) = ((centre[0] - half) * 1e3, (centre[0] + half) * 1e3);
    let (lo_y, hi_y) = ((centre[1] - half) * 1e3, (centre[1] + half) * 1e3);
    let axis = |lo: f64, hi: f64| TickedAxis {
        lo,
        hi,
        ticks: ticks(lo, hi, AxisScale::Linear),
    };
    let bar_axis = axis(bar.lo, bar.hi);
    // Sizes as the line plots' at 600 px, so the tick labels are as legible
    // (see `text::tick_font`); the square plot area is `pixels` wide and high,
    // the labels, title and colour bar lie around it.
    let font = text::tick_font(((0.6 * pixels as f64) as u32).max(600));
    let title_font = 1.2 * font;
    let margin = (0.5 * font).round() as i32;
    let fmt = |v: &f64| tick_label(*v, AxisScale::Linear);
    let title_h = (1.5 * title_font).round() as i32;
    let desc_h = (1.4 * font).round() as i32;
    let top = title_h + desc_h;
    let bottom = (3.0 * font).round() as i32 + margin;
    {
        // Text widths need a drawing area: measure on a scratch one.
        let mut scratch = vec![255u8; 3 * 16 * 16];
        let probe = BitMapBackend::with_buffer(&mut scratch, (16, 16)).into_drawing_area();
        let widest = |axis: &TickedAxis| -> std::result::Result<i32, String> {
            let mut w = 0;
            for t in &axis.ticks {
                w = w.max(text::label_width(&probe, &fmt(t), font)?);
            }
            Ok(w)
        };
        let left = widest(&axis(lo_y, hi_y)).map_err(err)? + margin + 10;
        let bar_ticks = widest(&bar_axis).map_err(err)? + (0.3 * font).round() as i32 + 4;
        let bar_desc = text::label_width(&probe, bar.caption, font).map_err(err)?;
        let gap = (1.2 * font).round() as i32;
        let bar_w = (1.2 * font).round() as i32;
        let bar_col = gap + (bar_w + bar_ticks).max(bar_desc) + margin;
        let side = pixels as i32;
        let size = ((left + side + bar_col) as u32, (top + side + bottom) as u32);
        drop(probe);
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (main, bar_area) = root.split_horizontally(left + side);
        let mut chart = ChartBuilder::on(&main)
            .margin_top(top)
            .x_label_area_size(bottom)
            .y_label_area_size(left)
            .build_cartesian_2d(axis(lo_x, hi_x), axis(lo_y, hi_y))
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .label_style((super::FONT, font))
            .disable_mesh()
            .draw()
            .map_err(|e| err(e.to_string()))?;
        text::draw_label(
            &main,
            title,
            (left + side / 2, margin / 2 + (0.15 * title_font) as i32),
            title_font,
            text::Align::Centre,
        )
        .map_err(err)?;
        text::draw_label(
            &main,
            "y (mm)",
            (margin, title_h + (0.2 * font) as i32),
            font,
            text::Align::Left,
        )
        .map_err(err)?;
        text::draw_label(
            &main,
            "x (mm)",
            (
                left + side / 2,
                top + side + bottom - margin - (1.1 * font) as i32,
            ),
            font,
            text::Align::Centre,
        )
        .map_err(err)?;
        // Pixels per metre, to draw discs at their true radius (at least 1 px);
        // the plotting area is square, so x and y scales agree.
        let px_per_m = side as f64 / (2.0 * half);
        draw(&mut chart, px_per_m).map_err(err)?;
        // Colour bar: the map over the bar's range, its ticks at the
        // right, its quantity and unit above it.
        text::draw_label(
            &bar_area,
            bar.caption,
            (gap, title_h + (0.2 * font) as i32),
            font,
            text::Align::Left,
        )
        .map_err(err)?;
        let mut cb = ChartBuilder::on(&bar_area)
            .margin_top(top)
            .margin_bottom(bottom)
            .margin_left(gap)
            .margin_right(bar_col - gap - bar_w)
            .build_cartesian_2d(0.0..1.0, bar.lo..bar.hi)
            .map_err(|e| err(e.to_string()))?;
        let n = 200;
        cb.draw_series((0..n).map(|k| {
            let a = bar.lo + (bar.hi - bar.lo) * k as f64 / n as f64;
            let b = bar.lo + (bar.hi - bar.lo) * (k + 1) as f64 / n as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                ViridisRGB::get_color((k as f64 + 0.5) / n as f64).filled(),
            )
        }))
        .map_err(|e| err(e.to_string()))?;
        // Ticks and their labels right of the bar, drawn here so that they sit
        // a tick mark's length away from it at the plots' label size.
        let base = bar_area.get_base_pixel();
        let tick = (0.3 * font).round() as i32;
        for t in &bar_axis.ticks {
            let (x, y) = cb.backend_coord(&(1.0, *t));
            let (x, y) = (x - base.0, y - base.1);
            bar_area
                .draw(&PathElement::new(
                    vec![(x, y), (x + tick, y)],
                    BLACK.stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
            text::draw_label(
                &bar_area,
                &fmt(t),
                (x + tick + 4, y - (0.45 * font).round() as i32),
                font,
                text::Align::Left,
            )
            .map_err(err)?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            title: "p".into(),
            centre: [0.0, 0.0],
            half: 1.1e-3,
            pixels: 300,
        }
    }

    #[test]
    fn gas_field_picture_is_written_and_bad_fields_are_refused() {
        let dir = std::env::temp_dir().join(format!("shockjet-gasmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let grid = gas::Grid::polar(2e-4, 1e-3, 4, 8, gas::RadialSpacing::Uniform).unwrap();
        let values: Vec<f64> = (0..grid.cells()).map(|c| 100.0 + c as f64).collect();
        let field = |values| GridField {
            grid: &grid,
            origin: [0.0, 0.0],
            values,
            caption: "p (kPa)",
        };
        let grains = [[5e-4, 0.0], [0.0, -5e-4]];
        let radii = [5e-5, 5e-5];
        write_gas_field_png(&path, &frame(), &field(&values), &grains, &radii).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // One value short, and a field with no finite value: errors, no panic.
        let short = &values[1..];
        let e = write_gas_field_png(&path, &frame(), &field(short), &grains, &radii).unwrap_err();
        assert!(e.to_string().contains("31 values for 32 cells"), "{e}");
        let nan = vec![f64::NAN; grid.cells()];
        let e = write_gas_field_png(&path, &frame(), &field(&nan), &grains, &radii).unwrap_err();
        assert!(e.to_string().contains("no finite value"), "{e}");
        // A uniform field still draws (its bar gets a small extent).
        let flat = vec![101.325; grid.cells()];
        write_gas_field_png(&path, &frame(), &field(&flat), &grains, &radii).unwrap();
        let _ = std::fs::remove_dir_all(dir);
    }
}
