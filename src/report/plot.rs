//! SVG plots for the design report: line charts, stacked panels sharing the time axis, and the
//! design-space heat map.
//!
//! Rendering uses `plotters` with only its SVG backend (no font rasteriser is compiled in). That is
//! enough for readable text: the SVG backend writes every label as an SVG `<text>` element that the
//! viewer (browser, `rsvg-convert`) renders with its own `sans-serif` font; plotters only needs a
//! crude width estimate for layout, which its built-in "naive" font provides when neither the `ttf`
//! nor the `ab_glyph` feature is enabled.
//!
//! Every function returns the SVG document as a `String`. Output is deterministic (same input, same
//! bytes): no clock, no randomness, no hash-map iteration. Coordinates are integer pixels (the
//! plotters SVG backend rounds to `i32`), and long series are reduced with [`decimate`] to at most
//! [`MAX_POINTS_PER_LINE`] points (the envelope: every bucket's lowest and highest sample, so peaks
//! and peak-to-peak values read off a plot are the data's). Plotters writes each line as a
//! `<polyline>` of absolute pixel pairs; every one is rewritten as a `<path>` that draws the same
//! pixels with only the points that shape them, in relative coordinates (`compact_polylines`),
//! about a third of the text. A vibration plot of two 15 000-sample lines is about 16 kB.
//!
//! Non-finite samples (NaN, ±inf) are skipped; empty charts still draw axes with a "no data" note.
//! If plotters reports an error, a minimal SVG stating the error is returned instead of panicking.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Largest number of points drawn per line; more are reduced with [`decimate`] (min/max
/// preserving). 2 000 points over a ~800 px wide plot is more than two points per pixel column, so
/// the decimated trace is visually identical to the full one.
pub const MAX_POINTS_PER_LINE: usize = 2000;

/// Smallest accepted chart width \[px\]; smaller requests are enlarged so the axes still fit.
const MIN_WIDTH_PX: u32 = 240;
/// Smallest accepted chart height \[px\]; smaller requests are enlarged so the axes still fit.
const MIN_HEIGHT_PX: u32 = 160;
/// Relative padding added above and below the y data range so traces do not touch the frame.
const Y_PAD_FRACTION: f64 = 0.05;
/// Font family written into every `<text>`; resolved by the viewer, no web font is embedded.
const FONT: &str = "sans-serif";
/// Plotters font size for titles (the SVG backend writes `size / 1.24` px, here ≈ 19 px). The sizes
/// are chosen for print: a 900 px wide chart printed across an A4 text width (about 680 CSS px) keeps
/// its tick labels and legend at about 12 px, its titles at about 15 px.
const TITLE_FONT: f64 = 24.0;
/// Plotters font size for axis descriptions (≈ 17 px in the SVG).
const DESC_FONT: f64 = 21.0;
/// Plotters font size for tick labels and legend entries (≈ 16 px in the SVG).
const LABEL_FONT: f64 = 20.0;
/// Height of the legend strip under a panel title \[px\].
const LEGEND_ROW_PX: i32 = 26;
/// Generous advance width of one character of [`LABEL_FONT`] text \[px\] (≈ 0.66 em of the
/// 16 px SVG font; DejaVu Sans digits are 0.64 em), used for legend and heat-map layout.
const LABEL_CHAR_PX: f64 = 10.7;
/// Generous advance width of one character of bold title text \[px\] (≈ 0.62 em of 21 px).
const TITLE_CHAR_PX: f64 = 13.2;

/// Colour-blind-safe line palette (Okabe–Ito order, black last); line `i` uses entry `i % 8`.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(120, 120, 120), // grey
    RGBColor(0, 0, 0),       // black
];

/// One data series of a [`Chart`].
#[derive(Debug, Clone)]
pub struct Line<'a> {
    /// Legend text; an empty label leaves the line out of the legend.
    pub label: String,
    /// Abscissa values, in the unit named by [`Chart::x_label`].
    pub x: &'a [f64],
    /// Ordinate values, in the unit named by [`Chart::y_label`]; paired with `x` by index (the
    /// shorter of the two slices sets the number of points).
    pub y: &'a [f64],
    /// Draw dashed (e.g. the baseline design against the recommended one).
    pub dashed: bool,
}

/// A line chart: title, axis labels with units, and its lines.
#[derive(Debug, Clone)]
pub struct Chart<'a> {
    /// Title drawn above the plot.
    pub title: String,
    /// Horizontal axis description including the unit, e.g. `"t [s]"`.
    pub x_label: String,
    /// Vertical axis description including the unit, e.g. `"a [m/s²]"`.
    pub y_label: String,
    /// Series to draw, in legend order.
    pub lines: Vec<Line<'a>>,
    /// Total width of the chart \[px\].
    pub width: u32,
    /// Total height of the chart \[px\].
    pub height: u32,
}

/// A line after decimation and removal of non-finite samples.
struct Prepared {
    label: String,
    points: Vec<(f64, f64)>,
    dashed: bool,
    color: RGBColor,
    /// Position in the chart's line list (selects the dash sentinel colour).
    index: usize,
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Renders one line chart as a standalone SVG document.
///
/// Each line is decimated to at most [`MAX_POINTS_PER_LINE`] points, keeping its extrema.
pub fn line_chart(chart: &Chart) -> String {
    line_chart_with_regions(chart, &[])
}

/// [`line_chart`] with the x intervals `regions` (`(start, end)` in x units, e.g. the time regions a
/// check evaluates) shaded light grey under the lines.
pub fn line_chart_with_regions(chart: &Chart, regions: &[(f64, f64)]) -> String {
    let (w, h) = clamp_size(chart.width, chart.height);
    let lines = prepare(&chart.lines);
    let x_range = x_extent(&lines);
    render(w, h, &chart.title, |root| {
        draw_panel(root, chart, &lines, x_range, true, regions)
    })
}

/// Renders several charts stacked vertically under one `title`, sharing one x range (the union of
/// the x ranges of all panels), e.g. position, speed, acceleration and jerk against time.
///
/// The document is as wide as the widest panel and as tall as the sum of the panel heights plus
/// the title band. Every panel keeps its own title, y label and legend; the x description is
/// written under the bottom panel only (tick labels appear on every panel).
pub fn stacked_charts(title: &str, charts: &[Chart]) -> String {
    const TITLE_BAND_PX: u32 = 36;
    let width = charts.iter().map(|c| c.width).max().unwrap_or(0);
    let panel_heights: Vec<u32> = charts
        .iter()
        .map(|c| c.height.max(MIN_HEIGHT_PX / 2 + 40))
        .collect();
    let (w, _) = clamp_size(width, MIN_HEIGHT_PX);
    let h = TITLE_BAND_PX + panel_heights.iter().sum::<u32>().max(MIN_HEIGHT_PX);
    let prepared: Vec<Vec<Prepared>> = charts.iter().map(|c| prepare(&c.lines)).collect();
    let x_range = union_extent(prepared.iter().map(|p| x_extent(p)));
    render(w, h, title, |root| {
        let body = root
            .titled(
                title,
                (FONT, TITLE_FONT + 2.0).into_font().style(FontStyle::Bold),
            )
            .map_err(|e| e.to_string())?;
        let mut rest = body;
        let n = charts.len();
        for (i, (chart, lines)) in charts.iter().zip(&prepared).enumerate() {
            let is_last = i + 1 == n;
            let (panel, below) = if is_last {
                let (_, h_rest) = rest.dim_in_pixel();
                rest.split_vertically(h_rest)
            } else {
                rest.split_vertically(panel_heights[i])
            };
            draw_panel(&panel, chart, lines, x_range, is_last, &[])?;
            rest = below;
        }
        if charts.is_empty() {
            note(&rest, "no data")?;
        }
        Ok(())
    })
}

/// Renders the design-space map: one cell per (row, column) coloured by its value, with the value
/// written in the cell.
///
/// `values[r][c]` belongs to row label `y_labels[r]` and column label `x_labels[c]` (e.g. rows =
/// rope types, columns = rope counts). `None` marks a combination without a result (infeasible or
/// screened out) and is drawn grey and hatched with a dash in it. Missing rows/columns in `values`
/// count as `None`; non-finite numbers are treated as `None`. The lowest value (the best, since
/// every objective is minimised) gets a bold outline. `value_label` (with unit) names what the
/// numbers are and is written under the title together with the key.
pub fn heatmap(
    title: &str,
    x_labels: &[String],
    y_labels: &[String],
    values: &[Vec<Option<f64>>],
    value_label: &str,
) -> String {
    const CELL_H: i32 = 40;
    const TOP: i32 = 92;
    const BOTTOM: i32 = 20;
    const COLORBAR_W: i32 = 120;
    const GAP: i32 = 12;
    let nx = x_labels.len();
    let ny = y_labels.len();
    let cell = |r: usize, c: usize| -> Option<f64> {
        values
            .get(r)
            .and_then(|row| row.get(c))
            .copied()
            .flatten()
            .filter(|v| v.is_finite())
    };
    let finite: Vec<(usize, usize, f64)> = (0..ny)
        .flat_map(|r| (0..nx).map(move |c| (r, c)))
        .filter_map(|(r, c)| cell(r, c).map(|v| (r, c, v)))
        .collect();
    let lo = finite.iter().map(|t| t.2).fold(f64::INFINITY, f64::min);
    let hi = finite.iter().map(|t| t.2).fold(f64::NEG_INFINITY, f64::max);
    // First (row-major) cell holding the minimum: deterministic tie-break.
    let best = finite.iter().find(|t| t.2 == lo).map(|t| (t.0, t.1));

    let text_px = |s: &str| (s.chars().count() as f64 * LABEL_CHAR_PX).ceil() as i32;
    let left = 16
        + y_labels
            .iter()
            .map(|s| text_px(s))
            .max()
            .unwrap_or(0)
            .max(30);
    let widest_value = finite
        .iter()
        .map(|t| text_px(&fmt_sig(t.2, 4)))
        .max()
        .unwrap_or(0);
    let cell_w = x_labels
        .iter()
        .map(|s| text_px(s) + 12)
        .chain([widest_value + 16, 64])
        .max()
        .unwrap_or(64);
    let grid_w = cell_w * nx as i32;
    let header_h = 30;
    let grid_top = TOP + header_h;
    let subtitle = format!("Cell value: {value_label}");
    let key = "grey hatched: infeasible or screened out; bold outline: lowest value";
    let title_w = (title.chars().count() as f64 * TITLE_CHAR_PX).ceil() as i32;
    let content_w = left + grid_w + GAP + COLORBAR_W;
    let w = content_w
        .max(title_w + 40)
        .max(text_px(&subtitle) + 40)
        .max(text_px(key) + 20)
        .max(MIN_WIDTH_PX as i32);
    // Centre the grid and colour bar under the centred title.
    let left = left + (w - content_w) / 2;
    let h = (grid_top + CELL_H * ny as i32 + BOTTOM).max(MIN_HEIGHT_PX as i32);
    render(w as u32, h as u32, title, |root| {
        let style = |size: f64, h: HPos, v: VPos| {
            (FONT, size).into_font().color(&BLACK).pos(Pos::new(h, v))
        };
        let draw_err = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.draw(&Text::new(
            title.to_string(),
            (w / 2, 8),
            (FONT, TITLE_FONT + 2.0)
                .into_font()
                .style(FontStyle::Bold)
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(draw_err)?;
        root.draw(&Text::new(
            subtitle.clone(),
            (w / 2, 40),
            style(LABEL_FONT, HPos::Center, VPos::Top),
        ))
        .map_err(draw_err)?;
        root.draw(&Text::new(
            key.to_string(),
            (w / 2, 64),
            style(LABEL_FONT, HPos::Center, VPos::Top),
        ))
        .map_err(draw_err)?;
        for (c, label) in x_labels.iter().enumerate() {
            let cx = left + cell_w * c as i32 + cell_w / 2;
            root.draw(&Text::new(
                label.clone(),
                (cx, grid_top - 6),
                style(LABEL_FONT, HPos::Center, VPos::Bottom),
            ))
            .map_err(draw_err)?;
        }
        for (r, label) in y_labels.iter().enumerate() {
            let cy = grid_top + CELL_H * r as i32 + CELL_H / 2;
            root.draw(&Text::new(
                label.clone(),
                (left - 8, cy),
                style(LABEL_FONT, HPos::Right, VPos::Center),
            ))
            .map_err(draw_err)?;
            for c in 0..nx {
                let x0 = left + cell_w * c as i32;
                let y0 = grid_top + CELL_H * r as i32;
                let (x1, y1) = (x0 + cell_w, y0 + CELL_H);
                heat_cell(root, (x0, y0), (x1, y1), cell(r, c), lo, hi)?;
                root.draw(&Rectangle::new([(x0, y0), (x1, y1)], WHITE.stroke_width(1)))
                    .map_err(draw_err)?;
            }
        }
        if let Some((r, c)) = best {
            let x0 = left + cell_w * c as i32;
            let y0 = grid_top + CELL_H * r as i32;
            root.draw(&Rectangle::new(
                [(x0 + 1, y0 + 1), (x0 + cell_w - 1, y0 + CELL_H - 1)],
                BLACK.stroke_width(3),
            ))
            .map_err(draw_err)?;
        }
        if nx == 0 || ny == 0 {
            note(root, "no combinations")?;
        }
        if !finite.is_empty() {
            let bar_h = (CELL_H * ny as i32).max(60);
            colour_bar(root, (left + grid_w + GAP, grid_top), bar_h, lo, hi)?;
        }
        Ok(())
    })
}

/// Min/max-preserving decimation of the series `(x[i], y[i])` to at most `max_points` points.
///
/// If the series already has at most `max_points` points it is returned unchanged. Otherwise the
/// first and last points are kept, the interior is cut into `(max_points - 2) / 2` buckets of
/// consecutive samples, and from every bucket the sample with the smallest and the one with the
/// largest `y` are kept, in their original order. The global minimum and maximum of `y` therefore
/// survive exactly (same sample, same x), peaks are not shaved, and the output is a subsequence of
/// the input. NaN values of `y` are never chosen as a bucket's extreme unless the bucket holds
/// nothing else. Slices of unequal length are paired up to the shorter one.
///
/// For `max_points < 4` the output is the global minimum and maximum samples (one point if they
/// coincide, or only the sample of largest |y| when `max_points == 1`); `max_points == 0` gives
/// empty vectors.
pub fn decimate(x: &[f64], y: &[f64], max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(y.len());
    if n <= max_points {
        return (x[..n].to_vec(), y[..n].to_vec());
    }
    let pick = |idx: &[usize]| -> (Vec<f64>, Vec<f64>) {
        (
            idx.iter().map(|&i| x[i]).collect(),
            idx.iter().map(|&i| y[i]).collect(),
        )
    };
    if max_points == 0 {
        return (Vec::new(), Vec::new());
    }
    if max_points < 4 {
        let (imin, imax) = extremes(y, 0, n);
        if max_points == 1 {
            let i = if y[imin].abs() > y[imax].abs() {
                imin
            } else {
                imax
            };
            return pick(&[i]);
        }
        let mut idx = vec![imin.min(imax), imin.max(imax)];
        idx.dedup();
        return pick(&idx);
    }
    let buckets = (max_points - 2) / 2;
    let interior = n - 2;
    let mut idx = Vec::with_capacity(2 * buckets + 2);
    idx.push(0);
    for b in 0..buckets {
        let start = 1 + b * interior / buckets;
        let end = 1 + (b + 1) * interior / buckets;
        if start >= end {
            continue;
        }
        let (imin, imax) = extremes(y, start, end);
        idx.push(imin.min(imax));
        if imax != imin {
            idx.push(imin.max(imax));
        }
    }
    idx.push(n - 1);
    pick(&idx)
}

/// Indices of the smallest and largest `y` in `start..end` (first occurrence; NaN loses against
/// any number). `start < end` is required.
fn extremes(y: &[f64], start: usize, end: usize) -> (usize, usize) {
    let (mut imin, mut imax) = (start, start);
    for i in start + 1..end {
        if y[i] < y[imin] || y[imin].is_nan() {
            imin = i;
        }
        if y[i] > y[imax] || y[imax].is_nan() {
            imax = i;
        }
    }
    (imin, imax)
}

/// Decimates each line, drops non-finite samples and assigns palette colours.
fn prepare(lines: &[Line]) -> Vec<Prepared> {
    lines
        .iter()
        .enumerate()
        .map(|(i, line)| {
            let n = line.x.len().min(line.y.len());
            let (xs, ys): (Vec<f64>, Vec<f64>) = line.x[..n]
                .iter()
                .zip(&line.y[..n])
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (*x, *y))
                .unzip();
            let (xd, yd) = decimate(&xs, &ys, MAX_POINTS_PER_LINE);
            Prepared {
                label: line.label.clone(),
                points: xd.into_iter().zip(yd).collect(),
                dashed: line.dashed,
                color: PALETTE[i % PALETTE.len()],
                index: i,
            }
        })
        .collect()
}

/// Range of all x values of `lines`, or `None` when there are no points.
fn x_extent(lines: &[Prepared]) -> Option<(f64, f64)> {
    extent(lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)))
}

/// Min and max of finite values, or `None` for an empty iterator.
fn extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Union of optional ranges.
fn union_extent(ranges: impl Iterator<Item = Option<(f64, f64)>>) -> Option<(f64, f64)> {
    extent(ranges.flatten().flat_map(|(a, b)| [a, b]))
}

/// Turns a data range into a drawable, non-degenerate axis range, optionally padded.
fn axis_range(range: Option<(f64, f64)>, pad: f64) -> (f64, f64) {
    match range {
        None => (0.0, 1.0),
        Some((lo, hi)) if hi > lo => {
            let p = (hi - lo) * pad;
            (lo - p, hi + p)
        }
        Some((v, _)) => {
            let half = if v == 0.0 { 1.0 } else { 0.1 * v.abs() };
            (v - half, v + half)
        }
    }
}

/// Enforces the minimum drawable size.
fn clamp_size(w: u32, h: u32) -> (u32, u32) {
    (w.max(MIN_WIDTH_PX), h.max(MIN_HEIGHT_PX))
}

/// Runs `draw` on a fresh SVG canvas; on error returns a small SVG that states the error.
fn render<F>(w: u32, h: u32, title: &str, draw: F) -> String
where
    F: FnOnce(&Area) -> Result<(), String>,
{
    let mut buf = String::new();
    let result = {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|_| draw(&root))
            .and_then(|_| root.present().map_err(|e| e.to_string()))
    };
    match result {
        Ok(()) => compact_polylines(&apply_dashes(&buf)),
        Err(msg) => error_svg(w, h, title, &msg),
    }
}

/// Dash pattern of dashed lines: 7 px dash, 5 px gap.
const DASH_ARRAY: &str = "7 5";

/// Sentinel stroke colour of dashed line `i`: `#01D5xx`, never used by anything else we draw
/// (the palette, greys and the heat-map colours all differ in the red channel). [`apply_dashes`]
/// replaces it by the real palette colour plus `stroke-dasharray`.
fn dash_sentinel(i: usize) -> RGBColor {
    RGBColor(1, 0xD5, (i % 256) as u8)
}

/// Stroke colour to draw `line` with: its palette colour, or its dash sentinel if dashed.
fn stroke_color(line: &Prepared) -> RGBColor {
    if line.dashed {
        dash_sentinel(line.index)
    } else {
        line.color
    }
}

/// Turns every sentinel-coloured stroke into the palette colour with a dash pattern. The
/// plotters SVG backend has no dash attribute of its own; this keeps a dashed series as one
/// `<polyline>` (its own dashed element emits one element per dash, which for a 2 000-point
/// oscillating trace is over 1 000 elements).
fn apply_dashes(svg: &str) -> String {
    let mut out = svg.to_string();
    for i in 0..PALETTE.len().max(256) {
        let RGBColor(r, g, b) = dash_sentinel(i);
        let sentinel = format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"");
        if out.contains(&sentinel) {
            let RGBColor(r, g, b) = PALETTE[i % PALETTE.len()];
            let real =
                format!("stroke=\"#{r:02X}{g:02X}{b:02X}\" stroke-dasharray=\"{DASH_ARRAY}\"");
            out = out.replace(&sentinel, &real);
        }
    }
    out
}

/// Rewrites every `<polyline points="…"/>` of the plotters SVG as a `<path d="…"/>` (same
/// attributes) that draws the same pixels with fewer points, in relative coordinates
/// ([`pixel_points`], [`path_data`]). Plotters writes integer pixels, `x,y ` per point: after the
/// data decimation a 2 000-point line still has two or three points per pixel column, most of which
/// cannot change the drawing. An element that does not parse is left as it is.
fn compact_polylines(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(i) = rest.find("<polyline ") {
        let Some(len) = rest[i..].find("/>") else {
            break;
        };
        let element = &rest[i..i + len + 2];
        out.push_str(&rest[..i]);
        out.push_str(&polyline_as_path(element).unwrap_or_else(|| element.to_string()));
        rest = &rest[i + len + 2..];
    }
    out.push_str(rest);
    out
}

/// `<polyline A points="x,y x,y "/>` → `<path A d="…"/>`; `None` if the points do not parse.
fn polyline_as_path(element: &str) -> Option<String> {
    const POINTS: &str = " points=\"";
    let at = element.find(POINTS)?;
    let body = &element[at + POINTS.len()..];
    let end = body.find('"')?;
    let mut points = Vec::new();
    for pair in body[..end].split_whitespace() {
        let (x, y) = pair.split_once(',')?;
        points.push((x.parse::<i32>().ok()?, y.parse::<i32>().ok()?));
    }
    if points.is_empty() {
        return None;
    }
    let attributes = &element["<polyline".len()..at];
    Some(format!(
        "<path{attributes} d=\"{}\"{}",
        path_data(&pixel_points(&points)),
        &body[end + 1..]
    ))
}

/// The points of a polyline on integer pixels reduced to those that shape the drawing: in every
/// run of consecutive points in one pixel column only the first, the lowest, the highest and the
/// last are kept (in their order; the run draws the column from its lowest to its highest point
/// either way, and enters and leaves it at the same points), then repeated points and points in
/// the middle of a straight stretch (on the segment between their neighbours) are dropped. The
/// result draws the same set of pixels: every kept segment is the union of the segments it replaces.
fn pixel_points(points: &[(i32, i32)]) -> Vec<(i32, i32)> {
    let mut column = Vec::with_capacity(points.len());
    let mut i = 0;
    while i < points.len() {
        let mut j = i + 1;
        while j < points.len() && points[j].0 == points[i].0 {
            j += 1;
        }
        let run = &points[i..j];
        let low = (0..run.len()).min_by_key(|&k| run[k].1).unwrap_or(0);
        let high = (0..run.len()).max_by_key(|&k| run[k].1).unwrap_or(0);
        let mut keep = [0, low, high, run.len() - 1];
        keep.sort_unstable();
        let mut last = None;
        for k in keep {
            if last != Some(k) {
                column.push(run[k]);
                last = Some(k);
            }
        }
        i = j;
    }
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(column.len());
    for p in column {
        if out.last() == Some(&p) {
            continue;
        }
        // Drop the last kept point while it lies on the segment from the one before it to `p`.
        while out.len() >= 2 {
            let (a, b) = (out[out.len() - 2], out[out.len() - 1]);
            let (ux, uy) = (i64::from(b.0 - a.0), i64::from(b.1 - a.1));
            let (vx, vy) = (i64::from(p.0 - b.0), i64::from(p.1 - b.1));
            if ux * vy == uy * vx && ux * vx + uy * vy >= 0 {
                out.pop();
            } else {
                break;
            }
        }
        out.push(p);
    }
    out
}

/// SVG path data through `points` (at least one): `M x y`, then each point relative to the one
/// before, as `h dx`, `v dy` or `l dx dy`; a command repeated is written once (`l1 2 1-3`), and a
/// number is separated from the one before by a space unless its minus sign separates it.
fn path_data(points: &[(i32, i32)]) -> String {
    use std::fmt::Write as _;
    let mut d = String::with_capacity(5 * points.len() + 8);
    let (mut x, mut y) = points[0];
    let _ = write!(d, "M{x} {y}");
    let mut last = 'M';
    let push = |d: &mut String, n: i32, separate: bool| {
        if separate && n >= 0 {
            d.push(' ');
        }
        let _ = write!(d, "{n}");
    };
    for &(px, py) in &points[1..] {
        let (dx, dy) = (px - x, py - y);
        let (command, numbers, count) = match (dx, dy) {
            (0, _) => ('v', [dy, 0], 1),
            (_, 0) => ('h', [dx, 0], 1),
            _ => ('l', [dx, dy], 2),
        };
        let repeated = command == last;
        if !repeated {
            d.push(command);
        }
        for (k, &n) in numbers[..count].iter().enumerate() {
            push(&mut d, n, repeated || k > 0);
        }
        last = command;
        (x, y) = (px, py);
    }
    d
}

/// Minimal hand-written SVG used when plotters fails: the title and the error message.
fn error_svg(w: u32, h: u32, title: &str, msg: &str) -> String {
    format!(
        "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\">\n\
         <rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#FFFFFF\"/>\n\
         <text x=\"10\" y=\"24\" font-family=\"{FONT}\" font-size=\"16\">{}</text>\n\
         <text x=\"10\" y=\"48\" font-family=\"{FONT}\" font-size=\"13\" fill=\"#B00000\">plot could not be drawn: {}</text>\n\
         </svg>\n",
        xml_escape(title),
        xml_escape(msg)
    )
}

/// Escapes text for SVG/XML content and attribute values.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            other => out.push(other),
        }
    }
    out
}

/// Writes a grey note in the middle of `area`.
fn note(area: &Area, text: &str) -> Result<(), String> {
    let (w, h) = area.dim_in_pixel();
    area.draw(&Text::new(
        text.to_string(),
        (w as i32 / 2, h as i32 / 2),
        (FONT, DESC_FONT)
            .into_font()
            .color(&RGBColor(120, 120, 120))
            .pos(Pos::new(HPos::Center, VPos::Center)),
    ))
    .map_err(|e| e.to_string())
}

/// Draws one chart (title, legend strip, axes, grid, lines) into `area`.
fn draw_panel(
    area: &Area,
    chart: &Chart,
    lines: &[Prepared],
    x_range: Option<(f64, f64)>,
    show_x_desc: bool,
    regions: &[(f64, f64)],
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let body = area
        .titled(
            &chart.title,
            (FONT, TITLE_FONT).into_font().style(FontStyle::Bold),
        )
        .map_err(err)?;
    let labelled: Vec<&Prepared> = lines.iter().filter(|l| !l.label.is_empty()).collect();
    let (plot_area, legend_area) = if labelled.is_empty() {
        (body, None)
    } else {
        let (w, _) = body.dim_in_pixel();
        let rows = legend_rows(&labelled, w as i32 - 80);
        let (legend, rest) = body.split_vertically(LEGEND_ROW_PX * rows.len() as i32 + 4);
        (rest, Some((legend, rows)))
    };
    if let Some((legend, rows)) = legend_area {
        draw_legend(&legend, &rows)?;
    }

    let (x0, x1) = axis_range(x_range, 0.0);
    let y_data = extent(lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)));
    let (y0, y1) = axis_range(y_data, Y_PAD_FRACTION);
    let x_fmt = tick_formatter(x1 - x0);
    let y_fmt = tick_formatter(y1 - y0);
    let mut ctx = ChartBuilder::on(&plot_area)
        .margin_left(6)
        .margin_right(18)
        .margin_top(6)
        .margin_bottom(4)
        .x_label_area_size(if show_x_desc { 54 } else { 30 })
        .y_label_area_size(92)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    let mut mesh = ctx.configure_mesh();
    mesh.x_labels(10)
        .y_labels(6)
        .max_light_lines(1)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .axis_style(BLACK.stroke_width(1))
        .label_style((FONT, LABEL_FONT))
        .axis_desc_style((FONT, DESC_FONT))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .y_desc(chart.y_label.as_str());
    if show_x_desc {
        mesh.x_desc(chart.x_label.as_str());
    }
    mesh.draw().map_err(err)?;
    for &(a, b) in regions {
        let (a, b) = (a.max(x0), b.min(x1));
        if a.is_finite() && b.is_finite() && b > a {
            ctx.draw_series(std::iter::once(Rectangle::new(
                [(a, y0), (b, y1)],
                RGBColor(225, 232, 245).filled(),
            )))
            .map_err(err)?;
        }
    }

    // Zero line, when zero is inside the y range: a reference for signed quantities.
    if y0 < 0.0 && y1 > 0.0 {
        ctx.draw_series(LineSeries::new(
            [(x0, 0.0), (x1, 0.0)],
            RGBColor(150, 150, 150).stroke_width(1),
        ))
        .map_err(err)?;
    }
    for line in lines {
        // Dashed lines are drawn solid in their sentinel colour and dashed afterwards by
        // [`apply_dashes`]: one `<polyline>` instead of one element per dash.
        ctx.draw_series(LineSeries::new(
            line.points.iter().copied(),
            stroke_color(line).stroke_width(2),
        ))
        .map_err(err)?;
    }
    if lines.iter().all(|l| l.points.is_empty()) {
        note(&plot_area, "no data")?;
    }
    Ok(())
}

/// One heat-map cell from `p0` to `p1` \[px\]: the value on its colour (`lo`..`hi` of the map), or
/// hatched grey with a dash when there is no value.
fn heat_cell(
    root: &Area,
    p0: (i32, i32),
    p1: (i32, i32),
    value: Option<f64>,
    lo: f64,
    hi: f64,
) -> Result<(), String> {
    let draw_err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let ((x0, y0), (x1, y1)) = (p0, p1);
    let center = ((x0 + x1) / 2, (y0 + y1) / 2);
    let centred = |ink: &RGBColor| {
        (FONT, LABEL_FONT)
            .into_font()
            .color(ink)
            .pos(Pos::new(HPos::Center, VPos::Center))
    };
    match value {
        Some(v) => {
            let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            let fill = colormap(t);
            root.draw(&Rectangle::new([p0, p1], fill.filled()))
                .map_err(draw_err)?;
            let ink = if luminance(fill) < 0.5 { WHITE } else { BLACK };
            root.draw(&Text::new(fmt_sig(v, 4), center, centred(&ink)))
                .map_err(draw_err)?;
        }
        None => {
            root.draw(&Rectangle::new([p0, p1], RGBColor(225, 225, 225).filled()))
                .map_err(draw_err)?;
            for seg in hatch_segments(x0, y0, x1, y1, 8) {
                root.draw(&PathElement::new(
                    seg.to_vec(),
                    RGBColor(160, 160, 160).stroke_width(1),
                ))
                .map_err(draw_err)?;
            }
            root.draw(&Text::new("–".to_string(), center, centred(&BLACK)))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// The heat map's colour bar at `top_left` \[px\], `height` px high: low value at the bottom, high
/// at the top, both written beside it.
fn colour_bar(
    root: &Area,
    top_left: (i32, i32),
    height: i32,
    lo: f64,
    hi: f64,
) -> Result<(), String> {
    const STEPS: i32 = 20;
    let draw_err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (bar_x0, top) = top_left;
    let bar_x1 = bar_x0 + 18;
    for k in 0..STEPS {
        let y_top = top + height * k / STEPS;
        let y_bot = top + height * (k + 1) / STEPS;
        let t = 1.0 - (f64::from(k) + 0.5) / f64::from(STEPS);
        root.draw(&Rectangle::new(
            [(bar_x0, y_top), (bar_x1, y_bot)],
            colormap(t).filled(),
        ))
        .map_err(draw_err)?;
    }
    root.draw(&Rectangle::new(
        [(bar_x0, top), (bar_x1, top + height)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_err)?;
    for (value, y, v) in [(hi, top, VPos::Top), (lo, top + height, VPos::Bottom)] {
        root.draw(&Text::new(
            fmt_sig(value, 4),
            (bar_x1 + 6, y),
            (FONT, LABEL_FONT)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, v)),
        ))
        .map_err(draw_err)?;
    }
    Ok(())
}

/// Splits legend entries into rows that fit in `width` px (at least one entry per row).
fn legend_rows<'p>(entries: &[&'p Prepared], width: i32) -> Vec<Vec<&'p Prepared>> {
    let mut rows: Vec<Vec<&Prepared>> = vec![Vec::new()];
    let mut used = 0;
    for e in entries {
        let need = legend_entry_px(e);
        let row = rows.last_mut().expect("rows starts non-empty");
        if !row.is_empty() && used + need > width {
            rows.push(vec![e]);
            used = need;
        } else {
            row.push(e);
            used += need;
        }
    }
    rows
}

/// Width of one legend entry: sample stroke, gap, text, spacing \[px\].
fn legend_entry_px(e: &Prepared) -> i32 {
    28 + (e.label.chars().count() as f64 * LABEL_CHAR_PX).ceil() as i32 + 22
}

/// Draws centred legend rows: a stroke sample (dashed if the line is) followed by the label.
fn draw_legend(area: &Area, rows: &[Vec<&Prepared>]) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (w, _) = area.dim_in_pixel();
    for (r, row) in rows.iter().enumerate() {
        let total: i32 = row.iter().map(|e| legend_entry_px(e)).sum();
        let mut x = (w as i32 - total).max(0) / 2;
        let y = LEGEND_ROW_PX * r as i32 + LEGEND_ROW_PX / 2 + 2;
        for e in row {
            area.draw(&PathElement::new(
                vec![(x, y), (x + 24, y)],
                stroke_color(e).stroke_width(2),
            ))
            .map_err(err)?;
            area.draw(&Text::new(
                e.label.clone(),
                (x + 28, y),
                (FONT, LABEL_FONT)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(err)?;
            x += legend_entry_px(e);
        }
    }
    Ok(())
}

/// Tick-label formatter for an axis spanning `span` (same unit as the values): enough decimals to
/// tell ticks apart (ticks are about `span / 10` apart), trailing zeros removed, and values that
/// are zero up to rounding noise written as `0`.
fn tick_formatter(span: f64) -> impl Fn(&f64) -> String {
    let span = if span.is_finite() && span > 0.0 {
        span
    } else {
        1.0
    };
    let decimals = (2.0 - span.log10().floor()).clamp(0.0, 12.0) as usize;
    move |v: &f64| {
        if v.abs() < span * 1e-9 {
            return "0".to_string();
        }
        trim_zeros(format!("{:.*}", decimals, v))
    }
}

/// Removes trailing zeros after a decimal point (`"1.2500"` → `"1.25"`, `"3.000"` → `"3"`) and
/// turns `"-0"` into `"0"`.
fn trim_zeros(s: String) -> String {
    let t = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if t == "-0" {
        "0".to_string()
    } else {
        t
    }
}

/// Formats `v` with `sig` significant digits; scientific notation outside 1e-3 ≤ |v| < 1e6.
pub fn fmt_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let mag = v.abs().log10().floor();
    if !(-3.0..6.0).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), v);
    }
    let decimals = (sig as f64 - 1.0 - mag).max(0.0) as usize;
    trim_zeros(format!("{:.*}", decimals, v))
}

/// Sequential colour map for `t` in [0, 1] (light yellow → green → dark blue, viridis-like
/// stops reversed so low = light), linear interpolation between five stops.
fn colormap(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (253.0, 231.0, 37.0),
        (94.0, 201.0, 98.0),
        (33.0, 145.0, 140.0),
        (59.0, 82.0, 139.0),
        (68.0, 1.0, 84.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let s = t * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Relative luminance in [0, 1] (Rec. 709 weights on the 8-bit channels), to pick a text colour
/// that stays readable on a cell.
fn luminance(c: RGBColor) -> f64 {
    (0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2)) / 255.0
}

/// "/"-diagonal hatch segments clipped to the rectangle, `spacing` px apart.
fn hatch_segments(x0: i32, y0: i32, x1: i32, y1: i32, spacing: i32) -> Vec<[(i32, i32); 2]> {
    let (w, h) = (x1 - x0, y1 - y0);
    let mut out = Vec::new();
    let mut k = spacing;
    while k < w + h {
        // Line u + v' = k, with u from the left edge and v' from the bottom edge.
        let (u_a, v_a) = (k.min(w), k - k.min(w));
        let (u_b, v_b) = (k - k.min(h), k.min(h));
        out.push([(x0 + u_a, y1 - v_a), (x0 + u_b, y1 - v_b)]);
        k += spacing;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decimation of a short series is the identity (nothing to reduce).
    #[test]
    fn decimate_short_series_unchanged() {
        let x = [0.0, 1.0, 2.0];
        let y = [3.0, -1.0, 4.0];
        assert_eq!(decimate(&x, &y, 10), (x.to_vec(), y.to_vec()));
    }

    /// The decimated series is a subsequence of the input: each output point is an input sample,
    /// in increasing index order (so a time axis stays monotonic).
    #[test]
    fn decimate_output_is_subsequence() {
        let x: Vec<f64> = (0..5000).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|t| (37.0 * t).sin() * (3.0 * t).cos())
            .collect();
        let (xd, yd) = decimate(&x, &y, 300);
        assert!(xd.len() <= 300);
        assert!(xd.windows(2).all(|w| w[0] < w[1]), "x strictly increasing");
        for (a, b) in xd.iter().zip(&yd) {
            let i = (a * 1e3).round() as usize;
            assert_eq!(y[i], *b, "point {i} must be an unmodified input sample");
        }
    }

    /// Tiny budgets: 0 gives nothing, 1 gives the sample of largest |y|, 2-3 give min and max.
    #[test]
    fn decimate_tiny_budgets() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.0, -5.0, 2.0, 3.0, 1.0];
        assert_eq!(decimate(&x, &y, 0).0.len(), 0);
        assert_eq!(decimate(&x, &y, 1), (vec![1.0], vec![-5.0]));
        assert_eq!(decimate(&x, &y, 3), (vec![1.0, 3.0], vec![-5.0, 3.0]));
    }

    /// The envelope decimation keeps, from every bucket of consecutive interior samples, the
    /// sample with the smallest and the one with the largest y, so the global minimum and maximum
    /// (and the peak-to-peak value read off the plot) are the data's exactly. The buckets are the
    /// ones `decimate` documents: `(max_points − 2) / 2` of them over the samples `1..n − 1`.
    #[test]
    fn decimate_keeps_every_bucket_extreme() {
        let n = 15_001;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 2e-3).collect();
        // Two rope-like modes and a spike, so extremes fall anywhere inside the buckets.
        let mut y: Vec<f64> = x
            .iter()
            .map(|t| 0.05 * (11.9 * t).sin() + 0.02 * (71.3 * t + 0.4).sin())
            .collect();
        y[7_777] = 0.4;
        y[12_345] = -0.3;
        for max_points in [2000, 601, 64] {
            let (xd, yd) = decimate(&x, &y, max_points);
            assert!(xd.len() <= max_points, "{} points", xd.len());
            let kept: Vec<usize> = xd.iter().map(|t| (t / 2e-3).round() as usize).collect();
            assert_eq!((kept[0], *kept.last().unwrap()), (0, n - 1));
            let buckets = (max_points - 2) / 2;
            for b in 0..buckets {
                let (start, end) = (1 + b * (n - 2) / buckets, 1 + (b + 1) * (n - 2) / buckets);
                let lo = y[start..end].iter().copied().fold(f64::INFINITY, f64::min);
                let hi = y[start..end]
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max);
                let inside: Vec<f64> = kept
                    .iter()
                    .filter(|&&i| (start..end).contains(&i))
                    .map(|&i| y[i])
                    .collect();
                assert!(inside.len() <= 2, "bucket {b}: {} points", inside.len());
                assert!(inside.contains(&lo) && inside.contains(&hi), "bucket {b}");
            }
            let range = |v: &[f64]| {
                let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                (lo, hi, hi - lo)
            };
            assert_eq!(range(&yd), range(&y), "global min, max and p-p");
            assert_eq!(range(&yd).1, 0.4);
            assert_eq!(range(&yd).0, -0.3);
        }
    }

    /// Absolute points of path data written by `path_data` (`M`, then relative `h`, `v`, `l`,
    /// a command repeated implicitly).
    fn decode_path(d: &str) -> Vec<(i32, i32)> {
        let mut numbers: Vec<(char, i32)> = Vec::new();
        let (mut command, mut number) = (' ', String::new());
        let flush = |command: char, number: &mut String, numbers: &mut Vec<(char, i32)>| {
            if !number.is_empty() {
                numbers.push((command, number.parse().unwrap()));
                number.clear();
            }
        };
        for c in d.chars() {
            match c {
                'M' | 'h' | 'v' | 'l' => {
                    flush(command, &mut number, &mut numbers);
                    command = c;
                }
                ' ' => flush(command, &mut number, &mut numbers),
                '-' => {
                    flush(command, &mut number, &mut numbers);
                    number.push(c);
                }
                _ => number.push(c),
            }
        }
        flush(command, &mut number, &mut numbers);
        let mut points = vec![(numbers[0].1, numbers[1].1)];
        let mut k = 2;
        while k < numbers.len() {
            let (x, y) = *points.last().unwrap();
            match numbers[k].0 {
                'h' => points.push((x + numbers[k].1, y)),
                'v' => points.push((x, y + numbers[k].1)),
                'l' => {
                    points.push((x + numbers[k].1, y + numbers[k + 1].1));
                    k += 1;
                }
                other => panic!("command {other}"),
            }
            k += 1;
        }
        points
    }

    /// Pixels on the segments of a polyline: the integer points on each segment (a segment
    /// between integer points passes through `gcd(|dx|, |dy|) + 1` of them).
    fn lattice(points: &[(i32, i32)]) -> std::collections::BTreeSet<(i32, i32)> {
        fn gcd(a: i32, b: i32) -> i32 {
            if b == 0 {
                a
            } else {
                gcd(b, a % b)
            }
        }
        let mut set: std::collections::BTreeSet<(i32, i32)> = points.iter().copied().collect();
        for w in points.windows(2) {
            let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            let g = gcd(dx.abs(), dy.abs()).max(1);
            for k in 0..=g {
                set.insert((w[0].0 + k * dx / g, w[0].1 + k * dy / g));
            }
        }
        set
    }

    /// The polyline compaction draws the same thing: the path's points, decoded, pass through
    /// exactly the integer points the original polyline passes through (every segment of a pixel
    /// polyline, its ends and its lattice points, so every pixel column's lowest and highest
    /// drawn point too) and start and end at the same points; and it is much shorter.
    #[test]
    fn compacted_polylines_draw_the_same_pixels() {
        // A 2 000-point decimated trace on an 800 px wide plot: two or three points per column.
        let points: Vec<(i32, i32)> = (0..2000)
            .map(|i| {
                let t = i as f64 / 2000.0;
                let y =
                    190.0 + 120.0 * (60.0 * t).sin() * (-2.0 * t).exp() + 2.0 * (977.0 * t).sin();
                ((78.0 + 800.0 * t) as i32, y.round() as i32)
            })
            .chain([(878, 190), (878, 190), (879, 190), (880, 190)])
            .collect();
        let element = format!(
            "<polyline fill=\"none\" stroke=\"#0072B2\" points=\"{}\"/>",
            points
                .iter()
                .map(|(x, y)| format!("{x},{y} "))
                .collect::<String>()
        );
        let path = polyline_as_path(&element).unwrap();
        assert!(path.starts_with("<path fill=\"none\" stroke=\"#0072B2\" d=\"M78 "));
        assert!(path.ends_with("\"/>"), "{}", &path[path.len() - 20..]);
        let d = &path[path.find(" d=\"").unwrap() + 4..path.len() - 3];
        let decoded = decode_path(d);
        assert_eq!(decoded, pixel_points(&points));
        assert_eq!(lattice(&decoded), lattice(&points));
        assert_eq!(decoded.first(), points.first());
        assert_eq!(decoded.last(), points.last());
        // Observed: 0.70 of the points and 0.27 of the text.
        assert!(
            decoded.len() * 10 < points.len() * 9,
            "{} points",
            decoded.len()
        );
        assert!(path.len() * 5 < element.len() * 2, "{} bytes", path.len());
        // Worked examples of the encoding: a legend stroke, and a column with a repeated command.
        assert_eq!(path_data(&[(324, 38), (348, 38)]), "M324 38h24");
        assert_eq!(
            path_data(&[(0, 0), (1, 2), (2, -1), (2, 5), (2, 3)]),
            "M0 0l1 2 1-3v6-2"
        );
        // Points in one column collapse to first, lowest, highest, last; a straight run to its ends.
        assert_eq!(
            pixel_points(&[
                (0, 0),
                (1, 5),
                (1, 8),
                (1, 3),
                (1, 7),
                (1, 2),
                (1, 6),
                (2, 6)
            ]),
            vec![(0, 0), (1, 5), (1, 8), (1, 2), (1, 6), (2, 6)]
        );
        assert_eq!(
            pixel_points(&[(0, 0), (1, 1), (2, 2), (3, 3), (3, 3), (4, 3)]),
            vec![(0, 0), (3, 3), (4, 3)]
        );
        // Not a polyline of integer points: left alone.
        assert_eq!(polyline_as_path("<polyline points=\"1.5,2 \"/>"), None);
    }

    /// Tick formatting: ticks 0.1 apart print with one decimal, rounding noise near zero prints
    /// as "0", and a span of 100 prints integers.
    #[test]
    fn tick_labels_are_clean() {
        let f = tick_formatter(1.0);
        assert_eq!(f(&0.30000000000000004), "0.3");
        assert_eq!(f(&5.551115123125783e-17), "0");
        assert_eq!(f(&-0.25), "-0.25");
        let g = tick_formatter(100.0);
        assert_eq!(g(&20.0), "20");
    }

    /// Significant-digit formatting used in heat-map cells.
    #[test]
    fn fmt_sig_examples() {
        assert_eq!(fmt_sig(0.123456, 4), "0.1235");
        assert_eq!(fmt_sig(12.0, 4), "12");
        assert_eq!(fmt_sig(1234.56, 4), "1235");
        assert_eq!(fmt_sig(2.5e-5, 3), "2.50e-5");
        assert_eq!(fmt_sig(0.0, 4), "0");
    }

    /// Colour map ends and readable ink: light end gets black text, dark end white text.
    #[test]
    fn colormap_ends_and_contrast() {
        assert_eq!(colormap(0.0), RGBColor(253, 231, 37));
        assert_eq!(colormap(1.0), RGBColor(68, 1, 84));
        assert!(luminance(colormap(0.0)) > 0.5);
        assert!(luminance(colormap(1.0)) < 0.5);
    }

    /// Hatch segments stay inside their cell (clipping is exact integer geometry).
    #[test]
    fn hatch_segments_inside_rectangle() {
        let segs = hatch_segments(10, 20, 74, 54, 8);
        assert!(!segs.is_empty());
        for s in segs {
            for (x, y) in s {
                assert!((10..=74).contains(&x) && (20..=54).contains(&y), "{x},{y}");
            }
        }
    }

    /// Degenerate or missing ranges still give a drawable axis range with positive length.
    #[test]
    fn axis_range_never_degenerate() {
        assert_eq!(axis_range(None, 0.05), (0.0, 1.0));
        assert_eq!(axis_range(Some((0.0, 0.0)), 0.05), (-1.0, 1.0));
        let (a, b) = axis_range(Some((2.0, 2.0)), 0.05);
        assert!(a < 2.0 && b > 2.0);
    }
}
