//! Figures to files: PNG (encoded in memory) and SVG, written atomically, with the layout rules
//! checked before anything is written.

use super::draw::{DrawResult, err, init_fonts};
use super::layout::Layout;
use super::legend::draw_legend_cell;
use super::{Chart, Figure, draw_panel, draw_panel3};
use crate::{Error, Result, write_atomic};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Renders `fig` to `stem.png` and `stem.svg` (atomically) and returns its layout.
///
/// # Errors
/// [`Error::Io`] naming the path.
pub fn render(fig: &Figure, stem: &Path) -> Result<Layout> {
    init_fonts();
    let plot_err = |message: String| Error::Plot {
        path: stem.to_path_buf(),
        message,
    };
    let (w, h) = fig.size;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    let layout = {
        let root = BitMapBackend::with_buffer(&mut buf, fig.size).into_drawing_area();
        let l = draw_figure(&root, fig).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
        l
    };
    let problems = layout.problems();
    if !problems.is_empty() {
        return Err(plot_err(problems.join("; ")));
    }
    write_png(stem, (w, h), buf)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size).into_drawing_area();
        draw_figure(&root, fig).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
    }
    write_atomic(&stem.with_extension("svg"), svg.as_bytes())?;
    Ok(layout)
}

/// Renders a hand-drawn figure (a graph, a diagram) to `stem.png` and `stem.svg` atomically:
/// `draw` is called once per backend on a white canvas.
///
/// # Errors
/// [`Error::Plot`] if drawing fails; [`Error::Io`] naming the path.
pub fn render_custom(
    stem: &Path,
    size: (u32, u32),
    draw_png: &dyn Fn(&DrawingArea<BitMapBackend, Shift>) -> DrawResult<()>,
    draw_svg: &dyn Fn(&DrawingArea<SVGBackend, Shift>) -> DrawResult<()>,
) -> Result<()> {
    init_fonts();
    let plot_err = |message: String| Error::Plot {
        path: stem.to_path_buf(),
        message,
    };
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(err(e)))?;
        draw_png(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
    }
    write_png(stem, size, buf)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(err(e)))?;
        draw_svg(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
    }
    write_atomic(&stem.with_extension("svg"), svg.as_bytes())
}

/// Writes a layout as JSON beside the figure (`stem.layout.json`), for checks.
///
/// # Errors
/// As [`crate::write_json`].
pub fn write_layout(stem: &Path, layout: &Layout) -> Result<()> {
    let name = stem
        .file_name()
        .map_or_else(|| "figure".into(), |n| n.to_string_lossy().into_owned());
    crate::write_json(&stem.with_file_name(format!("{name}.layout.json")), layout)
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> DrawResult<Layout>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let mut layout = Layout {
        size: fig.size,
        panels: Vec::new(),
        legends: Vec::new(),
    };
    for cell in &fig.cells {
        let (x, y) = (cell.at.0 as i32, cell.at.1 as i32);
        let area = root.clone().shrink((x, y), cell.size);
        match &cell.chart {
            Chart::D2(p) => layout.panels.push(draw_panel(&area, p)?),
            Chart::D3(p) => layout.panels.push(draw_panel3(&area, p)?),
            Chart::Legend(entries) => layout.legends.push(draw_legend_cell(&area, entries)?),
            Chart::Text(lines) => {
                let font = ("sans-serif", super::draw::FONT)
                    .into_font()
                    .color(&RGBColor(60, 60, 60));
                for (k, l) in lines.iter().enumerate() {
                    area.draw(&Text::new(l.clone(), (14, 8 + 18 * k as i32), font.clone()))
                        .map_err(err)?;
                }
            }
        }
    }
    Ok(layout)
}

/// Encodes an RGB bitmap of `size` as PNG in memory and writes `stem.png` atomically.
fn write_png(stem: &Path, size: (u32, u32), buf: Vec<u8>) -> Result<()> {
    let plot_err = |message: String| Error::Plot {
        path: stem.to_path_buf(),
        message,
    };
    let img = image::RgbImage::from_raw(size.0, size.1, buf)
        .ok_or_else(|| plot_err("the bitmap has the wrong size".into()))?;
    let mut png = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut png),
        image::ImageOutputFormat::Png,
    )
    .map_err(|e| plot_err(e.to_string()))?;
    write_atomic(&stem.with_extension("png"), &png)
}
