//! Legends: the boxed legend of a panel (placed by the panel where it hides no data), the
//! legend in columns (a strip below a panel, a 3D panel's strip, a legend cell), their sizes.

use super::draw::{DrawResult, FONT, draw_marker, err, font, text_size};
use super::layout::{LEGEND_CLEARANCE, LegendLayout};
use super::{Line, Style};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Height of one legend row (px).
pub(super) const ROW: i32 = FONT as i32 + 6;
/// The width of an entry besides its text: the key (line and marker) and paddings (px).
const KEY: i32 = 30 + 16;

/// Legend entries of labelled series.
pub(super) fn legend_entries<'a>(
    styles: impl Iterator<Item = (&'a str, Style)>,
) -> Vec<(String, Style)> {
    styles
        .filter(|(l, _)| !l.is_empty())
        .map(|(l, s)| (l.to_string(), s))
        .collect()
}

/// Size (px) of the one-column legend box for these entries.
pub(super) fn legend_size(entries: &[(String, Style)]) -> (i32, i32) {
    let tw = entries
        .iter()
        .map(|(l, _)| text_size(l, FONT).0)
        .max()
        .unwrap_or(0);
    (tw + KEY, entries.len() as i32 * ROW + 10)
}

/// Columns of a legend of `n` entries in a box at most `max_height` px tall (at least one).
fn columns_for(n: usize, max_height: i32) -> i32 {
    let per_column = ((max_height - 10) / ROW).max(1);
    (n as i32 + per_column - 1) / per_column.max(1)
}

/// The size (width, height) in px of a legend cell listing `entries` in as many columns as a
/// cell at most `max_height` px tall needs (with a margin of 12 px around the box): what
/// [`super::Figure::grid`] reserves beside the panels.
pub fn legend_box(entries: &[(String, Style)], max_height: u32) -> (u32, u32) {
    let (w, _) = legend_size(entries);
    let cols = columns_for(entries.len(), max_height as i32 - 24);
    let rows = (entries.len() as i32 + cols - 1) / cols.max(1);
    let col_w = w - 16;
    (
        (cols * col_w + 16 + 24) as u32,
        (rows * ROW + 10 + 24) as u32,
    )
}

/// Candidate legend positions inside `plot` (absolute px), best first: the four corners, then
/// the middles of the edges.
pub(super) fn candidates(plot: [i32; 4], size: (i32, i32)) -> Vec<[i32; 4]> {
    let [x0, y0, x1, y1] = plot;
    let (w, h) = size;
    let m = 8;
    let (l, r) = (x0 + m, x1 - m - w);
    let (t, b) = (y0 + m, y1 - m - h);
    let (cx, cy) = ((x0 + x1 - w) / 2, (y0 + y1 - h) / 2);
    [
        (r, t),
        (l, t),
        (r, b),
        (l, b),
        (cx, t),
        (cx, b),
        (r, cy),
        (l, cy),
    ]
    .into_iter()
    .filter(|&(x, y)| x >= x0 && y >= y0)
    .map(|(x, y)| [x, y, x + w, y + h])
    .collect()
}

pub(super) fn clear_of(rect: [i32; 4], pixels: &[[i32; 2]]) -> bool {
    let c = LEGEND_CLEARANCE + 1;
    !pixels.iter().any(|[x, y]| {
        *x >= rect[0] - c && *x <= rect[2] + c && *y >= rect[1] - c && *y <= rect[3] + c
    })
}

/// Draws a legend box at `rect` (absolute px) on `area`.
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rect: [i32; 4],
    entries: &[(String, Style)],
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    let r = |x: i32, y: i32| (x - bx, y - by);
    area.draw(&Rectangle::new(
        [r(rect[0], rect[1]), r(rect[2], rect[3])],
        WHITE.mix(0.92).filled(),
    ))
    .map_err(err)?;
    area.draw(&Rectangle::new(
        [r(rect[0], rect[1]), r(rect[2], rect[3])],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(err)?;
    for (k, e) in entries.iter().enumerate() {
        draw_legend_entry(area, (rect[0], rect[1] + ROW * k as i32), e)?;
    }
    Ok(())
}

/// Draws a legend cell: the entries in columns, in a box at the cell's top left (12 px in).
///
/// # Errors
/// A message if plotters fails.
pub(super) fn draw_legend_cell<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Style)],
) -> DrawResult<LegendLayout>
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    let (_, h) = area.dim_in_pixel();
    let (w, _) = legend_size(entries);
    let cols = columns_for(entries.len(), h as i32 - 24);
    let rows = (entries.len() as i32 + cols - 1) / cols.max(1);
    let col_w = w - 16;
    let rect = [
        bx + 12,
        by + 12,
        bx + 12 + cols * col_w + 16,
        by + 12 + rows * ROW + 10,
    ];
    draw_legend_grid(area, rect, entries, cols, col_w)?;
    Ok(LegendLayout {
        rect,
        entries: entries.to_vec(),
    })
}

/// The columns and box of a legend in a strip `width` px wide whose top left is `at`.
pub(super) fn strip_box(
    entries: &[(String, Style)],
    at: (i32, i32),
    width: i32,
) -> (i32, [i32; 4]) {
    let (w, _) = legend_size(entries);
    let col_w = w - 16;
    let cols = ((width - 20) / col_w.max(1)).clamp(1, entries.len().max(1) as i32);
    let rows = (entries.len() as i32 + cols - 1) / cols;
    let bw = cols * col_w + 16;
    let x0 = at.0 + (width - bw) / 2;
    (cols, [x0, at.1, x0 + bw, at.1 + rows * ROW + 10])
}

/// The height (px) of a strip below a panel that holds these entries in columns across
/// `width` px.
pub(super) fn strip_height(entries: &[(String, Style)], width: i32) -> i32 {
    let (_, r) = strip_box(entries, (0, 0), width);
    r[3] - r[1] + 8
}

/// A legend in `cols` columns of width `col_w`.
pub(super) fn draw_legend_grid<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rect: [i32; 4],
    entries: &[(String, Style)],
    cols: i32,
    col_w: i32,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    area.draw(&Rectangle::new(
        [(rect[0] - bx, rect[1] - by), (rect[2] - bx, rect[3] - by)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(err)?;
    for (k, e) in entries.iter().enumerate() {
        let (c, r) = (k as i32 % cols, k as i32 / cols);
        let x = rect[0] + c * col_w;
        let y = rect[1] + r * ROW;
        // One-entry legend boxes without their own frame.
        draw_legend_entry(area, (x, y), e)?;
    }
    Ok(())
}

pub(super) fn draw_legend_entry<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    entry: &(String, Style),
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    // One legend row whose top-left corner is `at` (absolute px): the boxed legend draws its
    // rows with it, the grid legend its cells.
    let (label, st) = entry;
    let (bx, by) = area.get_base_pixel();
    let r = |x: i32, y: i32| (x - bx, y - by);
    let y = at.1 + 5 + ROW / 2;
    let x = at.0 + 8;
    let c = st.color.plotters();
    match st.line {
        Line::None => {}
        Line::Solid => area
            .draw(&PathElement::new(
                vec![r(x, y), r(x + 26, y)],
                c.stroke_width(st.width),
            ))
            .map_err(err)?,
        Line::Dashed => {
            for a in [x, x + 10, x + 20] {
                area.draw(&PathElement::new(
                    vec![r(a, y), r(a + 6, y)],
                    c.stroke_width(st.width),
                ))
                .map_err(err)?;
            }
        }
        Line::Dotted => {
            for a in (x..x + 26).step_by(5) {
                area.draw(&PathElement::new(
                    vec![r(a, y), r(a + 2, y)],
                    c.stroke_width(st.width),
                ))
                .map_err(err)?;
            }
        }
    }
    draw_marker(area, r(x + 13, y), st)?;
    area.draw(&Text::new(
        label.clone(),
        r(x + 34, y - FONT as i32 / 2 - 2),
        font(),
    ))
    .map_err(err)?;
    Ok(())
}
