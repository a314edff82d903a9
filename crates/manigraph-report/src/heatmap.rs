//! A similarity matrix as a heat map, rows and columns grouped by cluster (the paper's
//! Fig. 7: the tactile signatures of explorations, grouped by contact mode).

use plotters::prelude::*;

use crate::{ReportError, register_font};

/// The SVG of the `n × n` matrix `similarity` (row-major, values in `[0, 1]`), its rows and
/// columns in the order given, with a line wherever `groups` (one per row) changes.
///
/// ```
/// use manigraph_report::heatmap::plot;
/// let s = vec![1.0, 0.2, 0.2, 1.0];
/// let svg = plot(&s, &[0, 1], "modes").unwrap();
/// assert!(svg.contains("<svg") && svg.contains("similarity"));
/// ```
pub fn plot(similarity: &[f64], groups: &[usize], title: &str) -> Result<String, ReportError> {
    register_font();
    let n = groups.len();
    if n == 0 || similarity.len() != n * n {
        return Err(ReportError::Data(format!(
            "a heat map needs an n × n matrix for {n} groups, got {} values",
            similarity.len()
        )));
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (700, 620)).into_drawing_area();
        root.fill(&WHITE)?;
        let (map, bar) = root.split_horizontally(600);
        let mut chart = ChartBuilder::on(&map)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..n as f64, 0.0..n as f64)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("training exploration (grouped by contact mode)")
            .y_desc("training exploration (grouped by contact mode)")
            .label_style(("sans-serif", 11))
            .draw()?;
        let colour = |v: f64| {
            let v = v.clamp(0.0, 1.0);
            // White (0) to dark blue (1).
            RGBColor(
                (255.0 * (1.0 - 0.9 * v)) as u8,
                (255.0 * (1.0 - 0.7 * v)) as u8,
                (255.0 * (1.0 - 0.3 * v)) as u8,
            )
        };
        chart.draw_series((0..n * n).map(|k| {
            let (i, j) = (k / n, k % n);
            let y = (n - 1 - i) as f64;
            Rectangle::new(
                [(j as f64, y), (j as f64 + 1.0, y + 1.0)],
                colour(similarity[k]).filled(),
            )
        }))?;
        // Mode boundaries.
        for i in 1..n {
            if groups[i] != groups[i - 1] {
                let x = i as f64;
                let y = (n - i) as f64;
                chart.draw_series([
                    PathElement::new(vec![(x, 0.0), (x, n as f64)], RED.stroke_width(1)),
                    PathElement::new(vec![(0.0, y), (n as f64, y)], RED.stroke_width(1)),
                ])?;
            }
        }
        // Colour scale.
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(50)
            .margin_right(30)
            .y_label_area_size(40)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc("similarity")
            .label_style(("sans-serif", 10))
            .draw()?;
        scale.draw_series((0..50).map(|k| {
            let v = k as f64 / 50.0;
            Rectangle::new([(0.0, v), (1.0, v + 0.02)], colour(v).filled())
        }))?;
        root.present()?;
    }
    Ok(svg)
}
