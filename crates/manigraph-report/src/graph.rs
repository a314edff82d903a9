//! Directed graphs drawn on a grid: the skill graph (the paper's Fig. 6 D–F, right: skills in
//! the order they happen, edges with their probabilities) and the manipulation graph (its
//! Fig. 9: a column per skill, a row per contact mode, successes and failures coloured).

use plotters::prelude::*;

use crate::{PALETTE, ReportError, draw_legend, register_font};

/// A node to draw: where (column, row), its label, and its class (index into the legend).
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Column (left to right).
    pub column: usize,
    /// Row (top to bottom).
    pub row: usize,
    /// Text in the node.
    pub label: String,
    /// Index into the `classes` of [`plot`]: its colour and legend entry.
    pub class: usize,
}

/// An edge to draw, between node indices, with its label.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrow {
    /// Node index.
    pub from: usize,
    /// Node index.
    pub to: usize,
    /// Label at its middle (e.g. the probability).
    pub label: String,
}

/// The SVG of `nodes` and `arrows` on a grid, with a legend naming each class
/// (`classes[k]` for nodes of class `k`), the axes naming what columns and rows stand for
/// (no row axis where its name is empty).
///
/// ```
/// use manigraph_report::graph::{Arrow, Node, plot};
/// let nodes = vec![
///     Node { column: 0, row: 0, label: "0".into(), class: 0 },
///     Node { column: 1, row: 0, label: "1".into(), class: 0 },
/// ];
/// let arrows = vec![Arrow { from: 0, to: 1, label: "1.00".into() }];
/// let svg = plot(&nodes, &arrows, &["skill"], ("skill (in order)", "mode"), "chain").unwrap();
/// assert!(svg.contains("<svg") && svg.contains("1.00"));
/// ```
pub fn plot(
    nodes: &[Node],
    arrows: &[Arrow],
    classes: &[&str],
    axes: (&str, &str),
    title: &str,
) -> Result<String, ReportError> {
    register_font();
    if nodes.is_empty() {
        return Err(ReportError::Data("no nodes to draw".into()));
    }
    if let Some(a) = arrows
        .iter()
        .find(|a| a.from >= nodes.len() || a.to >= nodes.len())
    {
        return Err(ReportError::Data(format!(
            "an edge {} → {} names a node beyond the {} given",
            a.from,
            a.to,
            nodes.len()
        )));
    }
    let columns = nodes.iter().map(|n| n.column).max().unwrap_or(0) + 1;
    let rows = nodes.iter().map(|n| n.row).max().unwrap_or(0) + 1;
    let mut svg = String::new();
    {
        let width = (140 + 120 * columns as u32).max(600);
        let height = (160 + 70 * rows as u32).max(300);
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-0.6..columns as f64 - 0.4, -0.6..rows as f64 - 0.4)?;
        let column_label = |x: &f64| format!("{}", x.round());
        let row_label = |y: &f64| format!("{}", (rows as f64 - 1.0 - y).round());
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .x_labels(columns)
            .y_labels(rows)
            .x_label_formatter(&column_label)
            .y_label_formatter(&row_label)
            .x_desc(axes.0)
            .y_desc(axes.1)
            .label_style(("sans-serif", 11));
        // Rows that stand for nothing (a chain drawn on one) get no axis.
        if axes.1.is_empty() {
            mesh.disable_y_axis();
        }
        mesh.draw()?;
        let at = |n: &Node| (n.column as f64, rows as f64 - 1.0 - n.row as f64);
        for a in arrows {
            let (p, q) = (at(&nodes[a.from]), at(&nodes[a.to]));
            // Edges bow upwards so that a chain's long jumps stay apart from its steps.
            let bow = 0.12 * ((q.0 - p.0).abs() - 1.0).max(0.0) + 0.0;
            let mid = ((p.0 + q.0) / 2.0, (p.1 + q.1) / 2.0 + bow);
            let line: Vec<(f64, f64)> = (0..=20)
                .map(|k| {
                    let t = k as f64 / 20.0;
                    let u = 1.0 - t;
                    (
                        u * u * p.0 + 2.0 * u * t * mid.0 + t * t * q.0,
                        u * u * p.1 + 2.0 * u * t * mid.1 + t * t * q.1,
                    )
                })
                .collect();
            let head = line[17];
            chart.draw_series(std::iter::once(PathElement::new(
                line,
                BLACK.mix(0.6).stroke_width(1),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(head, 3, BLACK.filled())))?;
            chart.draw_series(std::iter::once(Text::new(
                a.label.clone(),
                (mid.0, mid.1 + 0.08),
                ("sans-serif", 10).into_font().color(&BLACK),
            )))?;
        }
        for (k, class) in classes.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(
                    nodes
                        .iter()
                        .filter(|n| n.class == k)
                        .map(|n| Circle::new(at(n), 14, colour.mix(0.85).filled())),
                )?
                .label(*class)
                .legend(move |(x, y)| Circle::new((x + 6, y), 5, colour.filled()));
        }
        chart.draw_series(nodes.iter().map(|n| {
            let (x, y) = at(n);
            Text::new(
                n.label.clone(),
                (x - 0.06, y - 0.05),
                ("sans-serif", 11).into_font().color(&BLACK),
            )
        }))?;
        draw_legend(&mut chart)?;
        root.present()?;
    }
    Ok(svg)
}
