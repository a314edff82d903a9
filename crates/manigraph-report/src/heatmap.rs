//! A similarity matrix as a heat map, rows and columns grouped by cluster (the paper's
//! Fig. 7: the tactile signatures of explorations, grouped by contact mode).

use plotters::prelude::*;

use crate::{ReportError, draw_legend_at, register_font};

/// Colour levels of the map and its scale: a cell is drawn in the level its value falls
/// in, so that the scale beside the map is its legend exactly.
const LEVELS: usize = 50;

/// The colour of level `k` of [`LEVELS`]: white (0) to dark blue (1).
fn colour(k: usize) -> RGBColor {
    let v = k as f64 / (LEVELS - 1) as f64;
    RGBColor(
        (255.0 * (1.0 - 0.9 * v)) as u8,
        (255.0 * (1.0 - 0.7 * v)) as u8,
        (255.0 * (1.0 - 0.3 * v)) as u8,
    )
}

/// The level of `value` (clamped to `[0, 1]`).
fn level(value: f64) -> usize {
    ((value.clamp(0.0, 1.0) * (LEVELS - 1) as f64).round() as usize).min(LEVELS - 1)
}

/// Each row of the `n × n` matrix as runs of cells of one level: `(row, first column,
/// columns, level)`, the white level left out, as the background draws it. A matrix of
/// tight clusters is mostly white off its diagonal blocks, so the runs are far fewer than
/// the cells (about 22 000 rectangles for the peg's 451 signatures instead of 203 401).
fn runs(similarity: &[f64], n: usize) -> Vec<(usize, usize, usize, usize)> {
    let mut out = Vec::new();
    for i in 0..n {
        let row = &similarity[i * n..(i + 1) * n];
        let mut j = 0;
        while j < n {
            let k = level(row[j]);
            let start = j;
            while j < n && level(row[j]) == k {
                j += 1;
            }
            if k > 0 {
                out.push((i, start, j - start, k));
            }
        }
    }
    out
}

/// Most cells drawn along a side: about the map's width in pixels, beyond which cells
/// narrower than a pixel only add to the file.
const MAX_CELLS: usize = 512;

/// The `n × n` matrix in bins of `step × step` cells, each their mean (the last row and
/// column of bins over what remains), so that at most [`MAX_CELLS`] bins lie along a side:
/// `(bins, bins along a side, step)`; the matrix itself where `n` is no more than that.
fn binned(similarity: &[f64], n: usize) -> (Vec<f64>, usize, usize) {
    if n <= MAX_CELLS {
        return (similarity.to_vec(), n, 1);
    }
    let step = n.div_ceil(MAX_CELLS);
    let m = n.div_ceil(step);
    let mut sums = vec![0.0; m * m];
    let mut counts = vec![0usize; m * m];
    for i in 0..n {
        for j in 0..n {
            let b = (i / step) * m + j / step;
            sums[b] += similarity[i * n + j];
            counts[b] += 1;
        }
    }
    let means = sums
        .iter()
        .zip(&counts)
        .map(|(s, &c)| s / c as f64)
        .collect();
    (means, m, step)
}

/// The groups as `(first index, size)`, in the order given (`groups` sorted, one per row).
fn blocks(groups: &[usize]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (i, g) in groups.iter().enumerate() {
        match out.last_mut() {
            Some((start, size)) if groups[*start] == *g => *size += 1,
            _ => out.push((i, 1)),
        }
    }
    out
}

/// The SVG of the `n × n` matrix `similarity` (row-major, values in `[0, 1]`), its rows and
/// columns in the order given, each run of equal `groups` (one per row) outlined as a
/// block on the diagonal.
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
    if let Some(k) = similarity.iter().position(|v| !v.is_finite()) {
        return Err(ReportError::Data(format!(
            "similarity ({}, {}) is {}, not a number in [0, 1]",
            k / n,
            k % n,
            similarity[k]
        )));
    }
    let size = n as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 640)).into_drawing_area();
        root.fill(&WHITE)?;
        let (map, bar) = root.split_horizontally(620);
        let mut chart = ChartBuilder::on(&map)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..size, 0.0..size)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("training exploration, grouped by contact mode (index)")
            .y_desc("training exploration, grouped by contact mode (index)")
            .x_label_formatter(&|x| format!("{}", x.round()))
            .y_label_formatter(&|y| format!("{}", y.round()))
            .label_style(("sans-serif", 11))
            .draw()?;
        // Row i from y = i up, so that both axes count from the origin; a large matrix
        // in bins of `step` cells.
        let (bins, m, step) = binned(similarity, n);
        let at = |b: usize| ((b * step).min(n)) as f64;
        chart.draw_series(runs(&bins, m).into_iter().map(|(i, j, len, k)| {
            Rectangle::new(
                [(at(j), at(i)), (at(j + len), at(i + 1))],
                colour(k).filled(),
            )
        }))?;
        // Each mode's block on the diagonal.
        let outline = RGBColor(200, 30, 30);
        chart
            .draw_series(blocks(groups).into_iter().map(|(start, len)| {
                let (a, b) = (start as f64, (start + len) as f64);
                Rectangle::new([(a, a), (b, b)], outline.stroke_width(1))
            }))?
            .label("one contact mode (its signatures)")
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 10, y + 5)], outline.stroke_width(1))
            });
        draw_legend_at(&mut chart, SeriesLabelPosition::UpperLeft)?;
        // Colour scale, its labels on the right.
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(50)
            .margin_right(10)
            .set_label_area_size(LabelAreaPosition::Right, 30)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc("similarity (kernel, 0 to 1)")
            .label_style(("sans-serif", 10))
            .draw()?;
        let step = 1.0 / LEVELS as f64;
        scale.draw_series((0..LEVELS).map(|k| {
            let v = k as f64 * step;
            Rectangle::new([(0.0, v), (1.0, v + step)], colour(k).filled())
        }))?;
        scale.draw_series([Rectangle::new(
            [(0.0, 0.0), (1.0, 1.0)],
            BLACK.mix(0.3).stroke_width(1),
        )])?;
        root.present()?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_join_equal_levels_and_leave_out_white() {
        // Row 0: two dark cells then white; row 1: white, mid, mid.
        let s = [1.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0];
        let r = runs(&s, 3);
        assert_eq!(r, vec![(0, 0, 2, LEVELS - 1), (1, 1, 2, level(0.5))]);
    }

    #[test]
    fn a_large_matrix_is_drawn_in_bins_of_its_mean() {
        // Two modes of 700 signatures each, similar within and not across.
        let n = 1400;
        let groups: Vec<usize> = (0..n).map(|i| i / 700).collect();
        let s: Vec<f64> = (0..n * n)
            .map(|k| f64::from(u8::from(groups[k / n] == groups[k % n])))
            .collect();
        let (bins, m, step) = binned(&s, n);
        assert_eq!((m, step), (467, 3));
        // The bin across the boundary (rows and columns 699..702) holds 5 of 9 similar
        // pairs; the last bin is the last two rows and columns.
        assert!((bins[233 * m + 233] - 5.0 / 9.0).abs() < 1e-12);
        assert!((bins[m * m - 1] - 1.0).abs() < 1e-12);
        let svg = plot(&s, &groups, "two modes").expect("drawn");
        assert!(svg.len() < 200_000, "{} bytes", svg.len());
        assert_eq!(binned(&s[..4], 2), (s[..4].to_vec(), 2, 1));
    }

    #[test]
    fn blocks_are_the_runs_of_equal_groups() {
        assert_eq!(blocks(&[0, 0, 1, 2, 2, 2]), vec![(0, 2), (2, 1), (3, 3)]);
        assert_eq!(blocks(&[]), vec![]);
    }

    #[test]
    fn a_value_that_is_not_a_number_is_refused_by_its_cell() {
        match plot(&[1.0, f64::NAN, 0.0, 1.0], &[0, 1], "t") {
            Err(err) => assert!(err.to_string().contains("(0, 1)"), "{err}"),
            Ok(_) => panic!("a NaN similarity was drawn"),
        }
    }
}
