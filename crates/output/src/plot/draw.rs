//! Drawing helpers shared by the panels and legends: the bundled font, markers, pixel samples.

use super::{Marker, Style};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A drawing step's result: plotters' errors as text.
pub(super) type DrawResult<T> = std::result::Result<T, String>;

/// A plotters error as text.
pub(super) fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Registers the bundled DejaVu font as "sans-serif" (once per process).
pub fn init_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// The text size of legends and captions (px).
pub(super) const FONT: u32 = 14;
/// The text size of tick labels (px).
pub(super) const TICK_FONT: u32 = 13;

/// The legend and caption font.
pub(super) fn font<'a>() -> TextStyle<'a> {
    ("sans-serif", FONT).into_font().into()
}

/// The size (px) of `text` in the sans-serif font of `size` px (an estimate of 0.6 em per
/// character if the font cannot measure it).
pub(super) fn text_size(text: &str, size: u32) -> (i32, i32) {
    init_fonts();
    let f = ("sans-serif", size).into_font();
    f.box_size(text).map_or_else(
        |_| {
            let n = i32::try_from(text.chars().count()).unwrap_or(i32::MAX / 16);
            (
                n.saturating_mul(i32::try_from(size).unwrap_or(14)) * 3 / 5,
                i32::try_from(size).unwrap_or(14),
            )
        },
        |(w, h)| {
            (
                i32::try_from(w).unwrap_or(i32::MAX),
                i32::try_from(h).unwrap_or(i32::MAX),
            )
        },
    )
}

/// Marker radius (px).
pub(super) const MARKER: i32 = 4;

/// Draws `st`'s marker centred at `c` (coordinates of `area`).
pub(super) fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    st: &Style,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let col = st.color.plotters();
    let r = MARKER;
    let (x, y) = c;
    match st.marker {
        Marker::None => Ok(()),
        Marker::Disc => area
            .draw(&Circle::new(c, r, col.filled()))
            .map_err(err)
            .and_then(|()| {
                area.draw(&Circle::new(c, r, WHITE.stroke_width(1)))
                    .map_err(err)
            }),
        Marker::Circle => area
            .draw(&Circle::new(c, r, WHITE.filled()))
            .map_err(err)
            .and_then(|()| {
                area.draw(&Circle::new(c, r, col.stroke_width(2)))
                    .map_err(err)
            }),
        Marker::Square => area
            .draw(&Rectangle::new(
                [(x - r, y - r), (x + r, y + r)],
                col.filled(),
            ))
            .map_err(err),
        Marker::Triangle => area
            .draw(&Polygon::new(
                vec![(x, y - r - 1), (x - r - 1, y + r), (x + r + 1, y + r)],
                col.filled(),
            ))
            .map_err(err),
        Marker::Diamond => area
            .draw(&Polygon::new(
                vec![
                    (x, y - r - 1),
                    (x - r - 1, y),
                    (x, y + r + 1),
                    (x + r + 1, y),
                ],
                col.filled(),
            ))
            .map_err(err),
        Marker::Cross => {
            area.draw(&PathElement::new(
                vec![(x - r, y - r), (x + r, y + r)],
                col.stroke_width(2),
            ))
            .map_err(err)?;
            area.draw(&PathElement::new(
                vec![(x - r, y + r), (x + r, y - r)],
                col.stroke_width(2),
            ))
            .map_err(err)
        }
    }
}

/// Pixels along a polyline (absolute px), every ≤ 3 px, consecutive duplicates removed.
pub(super) fn sample_polyline(px: &[(i32, i32)], out: &mut Vec<[i32; 2]>) {
    for w in px.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = (b.0 - a.0).abs().max((b.1 - a.1).abs());
        let steps = (d / 3).max(1);
        for k in 0..=steps {
            let t = f64::from(k) / f64::from(steps);
            let p = [
                a.0 + (t * f64::from(b.0 - a.0)).round() as i32,
                a.1 + (t * f64::from(b.1 - a.1)).round() as i32,
            ];
            if out.last() != Some(&p) {
                out.push(p);
            }
        }
    }
    if px.len() == 1 {
        out.push([px[0].0, px[0].1]);
    }
}

pub(super) fn inside(p: (i32, i32), plot: [i32; 4]) -> bool {
    p.0 >= plot[0] && p.0 <= plot[2] && p.1 >= plot[1] && p.1 <= plot[3]
}
