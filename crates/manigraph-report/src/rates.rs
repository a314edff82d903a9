//! Detection rates per ground-truth class as bars, with the paper's 90 % beside them (its
//! Fig. 10).

use plotters::prelude::*;

use crate::{PALETTE, ReportError, draw_legend, register_font};

/// One bar: its label, its rate in `[0, 1]`, and how many executions it is over.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// Label under the bar, e.g. `skill 2: success`.
    pub label: String,
    /// Rate in `[0, 1]`.
    pub rate: f64,
    /// Executions behind it.
    pub executions: usize,
    /// Whether the class is a success (drawn green) or a failure (red).
    pub success: bool,
}

/// The SVG of `bars` with a dashed line at `reference` (the paper's rate).
///
/// ```
/// use manigraph_report::rates::{Bar, plot};
/// let bars = vec![Bar { label: "skill 0: success".into(), rate: 0.95, executions: 20, success: true }];
/// let svg = plot(&bars, 0.9, "grasp").unwrap();
/// assert!(svg.contains("<svg") && svg.contains("detection rate"));
/// ```
pub fn plot(bars: &[Bar], reference: f64, title: &str) -> Result<String, ReportError> {
    register_font();
    if bars.is_empty() {
        return Err(ReportError::Data("no classes to draw".into()));
    }
    let mut svg = String::new();
    {
        let width = (160 + 150 * bars.len() as u32).max(600);
        let root = SVGBackend::with_string(&mut svg, (width, 420)).into_drawing_area();
        root.fill(&WHITE)?;
        let n = bars.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5..n - 0.5, 0.0..1.3)?;
        let labels: Vec<String> = bars
            .iter()
            .map(|b| format!("{} (n = {})", b.label, b.executions))
            .collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(bars.len())
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                    labels[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .x_label_style(
                ("sans-serif", 10)
                    .into_font()
                    .transform(FontTransform::Rotate90),
            )
            .y_desc("detection rate (share of executions labelled correctly)")
            .label_style(("sans-serif", 11))
            .draw()?;
        let (green, red) = (PALETTE[2], PALETTE[3]);
        for (success, colour, label) in [
            (true, green, "success classes"),
            (false, red, "failure classes"),
        ] {
            chart
                .draw_series(
                    bars.iter()
                        .enumerate()
                        .filter(|(_, b)| b.success == success)
                        .map(|(i, b)| {
                            Rectangle::new(
                                [(i as f64 - 0.35, 0.0), (i as f64 + 0.35, b.rate)],
                                colour.filled(),
                            )
                        }),
                )?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-0.5, reference), (n - 0.5, reference)],
                BLACK.stroke_width(1),
            )))?
            .label(format!("paper: {:.0} %", reference * 100.0))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.stroke_width(1)));
        draw_legend(&mut chart)?;
        root.present()?;
    }
    Ok(svg)
}
