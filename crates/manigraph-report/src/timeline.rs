//! Segments of every demonstration coloured by the skill they were assigned to (the
//! paper's Fig. 6 D–F, left): one row per demonstration, time on the horizontal axis.

use plotters::prelude::*;

use crate::{PALETTE, ReportError, draw_legend, register_font};

/// One demonstration's segments: `(start, end, skill)` in seconds from its start.
pub type Row = Vec<(f64, f64, usize)>;

/// The SVG of `rows` (one per demonstration, top to bottom), each segment a bar coloured by
/// its skill, with a legend of the skills.
///
/// ```
/// use manigraph_report::timeline::plot;
/// let rows = vec![vec![(0.0, 1.0, 0), (1.0, 2.5, 1)], vec![(0.0, 1.2, 0), (1.2, 2.0, 1)]];
/// let svg = plot(&rows, "grasp").unwrap();
/// assert!(svg.contains("<svg") && svg.contains("skill 1"));
/// ```
pub fn plot(rows: &[Row], title: &str) -> Result<String, ReportError> {
    register_font();
    let end = rows
        .iter()
        .flatten()
        .map(|s| s.1)
        .fold(f64::NEG_INFINITY, f64::max);
    if rows.is_empty() || end.is_nan() || end <= 0.0 {
        return Err(ReportError::Data("no segments to draw".into()));
    }
    let skills = rows
        .iter()
        .flatten()
        .map(|s| s.2)
        .max()
        .map_or(0, |m| m + 1);
    let n = rows.len() as f64;
    let mut svg = String::new();
    {
        let height = (120 + 22 * rows.len() as u32).max(300);
        let root = SVGBackend::with_string(&mut svg, (1000, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..end * 1.18, 0.0..n)?;
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(rows.len().min(20))
            .y_label_formatter(&|y| format!("{}", (n - y).floor() as usize))
            .x_desc("time since the demonstration began (s)")
            .y_desc("demonstration")
            .label_style(("sans-serif", 11))
            .draw()?;
        for (r, row) in rows.iter().enumerate() {
            let y0 = n - 1.0 - r as f64;
            chart.draw_series(row.iter().map(|&(a, b, skill)| {
                Rectangle::new(
                    [(a, y0 + 0.12), (b, y0 + 0.88)],
                    PALETTE[skill % PALETTE.len()].filled(),
                )
            }))?;
        }
        for skill in 0..skills {
            let colour = PALETTE[skill % PALETTE.len()];
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
                .label(format!("skill {skill}"))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
        }
        draw_legend(&mut chart)?;
        root.present()?;
    }
    Ok(svg)
}
