//! A recording over time: one panel per modality, the true primitives shaded, the true
//! contact events and the detected changepoints marked (the paper's Fig. 6 A–C, for one
//! demonstration).

use plotters::prelude::*;

use manigraph::signals::{Recording, Stream, StreamKind};

use crate::{PALETTE, ReportError, register_font};

/// Ground truth to draw over a recording.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Annotations {
    /// Primitives: name, start, end (s).
    pub primitives: Vec<(String, f64, f64)>,
    /// Contact events: time (s), pair, onset (`true`) or release.
    pub events: Vec<(f64, String, bool)>,
    /// Changepoints a segmenter detected (s), drawn as black lines.
    pub detected: Vec<f64>,
}

const WIDTH: u32 = 1200;
const PANEL_HEIGHT: u32 = 190;

/// Colours cycled through for a panel's lines (the first of [`PALETTE`]).
const LINE_COLOURS: usize = 8;

struct Panel {
    title: String,
    unit: String,
    lines: Vec<(String, Vec<(f64, f64)>)>,
}

fn column(stream: &Stream, j: usize, scale: f64, offset: f64) -> Vec<(f64, f64)> {
    stream
        .times
        .iter()
        .enumerate()
        .map(|(i, &t)| (t, (stream.values[i * stream.dim() + j] - offset) * scale))
        .collect()
}

/// Mean of channel `j` over the first half second: the tare.
fn tare(stream: &Stream, j: usize) -> f64 {
    let t0 = stream.times.first().copied().unwrap_or(0.0);
    let values: Vec<f64> = stream
        .times
        .iter()
        .enumerate()
        .take_while(|(_, t)| **t < t0 + 0.5)
        .map(|(i, _)| stream.values[i * stream.dim() + j])
        .collect();
    if values.is_empty() {
        0.0
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// At most `2 × columns` points of a dense line: the minimum and maximum of each pixel
/// column, so that a 2200 Hz signal keeps its envelope.
fn envelope(points: &[(f64, f64)], t0: f64, t1: f64, columns: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * columns {
        return points.to_vec();
    }
    let width = (t1 - t0) / columns as f64;
    let mut out = Vec::with_capacity(2 * columns);
    let mut i = 0;
    for c in 0..columns {
        let end = t0 + (c + 1) as f64 * width;
        let mut lo: Option<(f64, f64)> = None;
        let mut hi: Option<(f64, f64)> = None;
        while i < points.len() && points[i].0 < end {
            let p = points[i];
            if lo.is_none_or(|l| p.1 < l.1) {
                lo = Some(p);
            }
            if hi.is_none_or(|h| p.1 > h.1) {
                hi = Some(p);
            }
            i += 1;
        }
        if let (Some(a), Some(b)) = (lo, hi) {
            let (first, second) = if a.0 <= b.0 { (a, b) } else { (b, a) };
            out.push(first);
            out.push(second);
        }
    }
    out
}

fn panels(recording: &Recording) -> Vec<Panel> {
    let mut panels = Vec::new();
    if let Some(pose) = recording.stream(StreamKind::Pose) {
        let lines = ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(j, c)| (format!("tool {c}"), column(pose, j, 1000.0, tare(pose, j))))
            .collect();
        panels.push(Panel {
            title: format!("{}: position from the start", pose.name),
            unit: "mm".into(),
            lines,
        });
    }
    if let Some(wrench) = recording.stream(StreamKind::Wrench) {
        let lines = ["Fx", "Fy", "Fz"]
            .iter()
            .enumerate()
            .map(|(j, c)| ((*c).to_owned(), column(wrench, j, 1.0, 0.0)))
            .collect();
        panels.push(Panel {
            title: format!("{}: force (tool frame)", wrench.name),
            unit: "N".into(),
            lines,
        });
        let lines = ["Mx", "My", "Mz"]
            .iter()
            .enumerate()
            .map(|(j, c)| ((*c).to_owned(), column(wrench, j + 3, 1.0, 0.0)))
            .collect();
        panels.push(Panel {
            title: format!("{}: torque (tool frame)", wrench.name),
            unit: "N·m".into(),
            lines,
        });
    }
    for stream in recording
        .streams
        .iter()
        .filter(|s| s.kind == StreamKind::Other)
    {
        // The hand's aperture (m), as the skills read it, in mm; its rate beside it in the
        // same stream is left out, a line on another scale.
        if let Some(j) = stream.channels.iter().position(|c| c == "aperture") {
            panels.push(Panel {
                title: format!("{}: aperture", stream.name),
                unit: "mm".into(),
                lines: vec![("aperture".into(), column(stream, j, 1000.0, 0.0))],
            });
            continue;
        }
        let lines = (0..stream.dim().min(4))
            .map(|j| (stream.channels[j].clone(), column(stream, j, 1.0, 0.0)))
            .collect();
        panels.push(Panel {
            title: stream.name.clone(),
            unit: "as recorded".into(),
            lines,
        });
    }
    if let Some(e) = recording.stream(StreamKind::Electrodes) {
        let lines = (0..e.dim())
            .map(|j| (e.channels[j].clone(), column(e, j, 1.0, tare(e, j))))
            .collect();
        panels.push(Panel {
            title: format!("{}: change from rest", e.name),
            unit: "counts".into(),
            lines,
        });
    }
    let pressures: Vec<&Stream> = recording
        .streams
        .iter()
        .filter(|s| s.kind == StreamKind::Pressure)
        .collect();
    if !pressures.is_empty() {
        let lines = pressures
            .iter()
            .map(|s| (s.name.clone(), column(s, 0, 1.0, tare(s, 0))))
            .collect();
        panels.push(Panel {
            title: "DC pressure: change from rest".into(),
            unit: "counts".into(),
            lines,
        });
    }
    if let Some(v) = recording.stream(StreamKind::Vibration) {
        panels.push(Panel {
            title: format!("{}: AC pressure, 2200 Hz (min/max per pixel)", v.name),
            unit: "counts − 2048".into(),
            lines: vec![(v.name.clone(), column(v, 0, 1.0, 2048.0))],
        });
    }
    panels
}

/// The SVG of `recording`, one panel per modality, with `annotations` drawn over it.
pub fn plot(
    recording: &Recording,
    annotations: &Annotations,
    title: &str,
) -> Result<String, ReportError> {
    register_font();
    let panels = panels(recording);
    if panels.is_empty() {
        return Err(ReportError::Data(
            "the recording has no stream to plot".into(),
        ));
    }
    let t0 = recording
        .streams
        .iter()
        .filter_map(|s| s.times.first())
        .fold(f64::INFINITY, |a, &b| a.min(b));
    let t1 = recording
        .streams
        .iter()
        .filter_map(|s| s.times.last())
        .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        return Err(ReportError::Data("the recording spans no time".into()));
    }
    let mut svg = String::new();
    {
        let height = 40 + PANEL_HEIGHT * panels.len() as u32;
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 20))?;
        let areas = root.split_evenly((panels.len(), 1));
        for (k, (area, panel)) in areas.iter().zip(&panels).enumerate() {
            let (lo, hi) = panel
                .lines
                .iter()
                .flat_map(|(_, pts)| pts.iter().map(|p| p.1))
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo - 1.0, lo + 1.0)
            };
            let pad = 0.08 * (hi - lo);
            let last = k + 1 == panels.len();
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 14))
                .margin_right(150)
                .x_label_area_size(if last { 35 } else { 20 })
                .y_label_area_size(60)
                .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(&panel.unit).label_style(("sans-serif", 11));
            if last {
                mesh.x_desc("time (s)");
            }
            mesh.draw()?;
            // Primitives: alternating bands, named in the first panel.
            for (i, (name, start, end)) in annotations.primitives.iter().enumerate() {
                let shade = if i % 2 == 0 {
                    RGBColor(235, 235, 235)
                } else {
                    RGBColor(250, 250, 250)
                };
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(*start, lo - pad), (*end, hi + pad)],
                    shade.filled(),
                )))?;
                if k == 0 {
                    chart.draw_series(std::iter::once(Text::new(
                        name.clone(),
                        (*start + 0.02 * (t1 - t0).min(end - start), hi + 0.2 * pad),
                        ("sans-serif", 11),
                    )))?;
                }
            }
            let many = panel.lines.len() > LINE_COLOURS;
            for (i, (name, points)) in panel.lines.iter().enumerate() {
                let colour = PALETTE[i % LINE_COLOURS];
                let points = envelope(points, t0, t1, WIDTH as usize);
                let series = chart.draw_series(LineSeries::new(points, colour.stroke_width(1)))?;
                if !many || i < 3 {
                    series
                        .label(if many && i == 2 {
                            format!("{name} … (all {})", panel.lines.len())
                        } else {
                            name.clone()
                        })
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour));
                }
            }
            // Contact events: solid at onset, thin at release.
            let mut pairs: Vec<&String> = annotations.events.iter().map(|e| &e.1).collect();
            pairs.sort();
            pairs.dedup();
            for (p, pair) in pairs.iter().enumerate() {
                let colour = PALETTE[(p + 3) % LINE_COLOURS].mix(0.8);
                let mut labelled = false;
                for (t, _, onset) in annotations.events.iter().filter(|e| &e.1 == *pair) {
                    let style = if *onset {
                        colour.stroke_width(2)
                    } else {
                        colour.stroke_width(1)
                    };
                    let series = chart.draw_series(std::iter::once(PathElement::new(
                        vec![(*t, lo - pad), (*t, hi + pad)],
                        style,
                    )))?;
                    if !labelled && k == 0 {
                        series
                            .label(format!("contact {pair} (thick: onset)"))
                            .legend(move |(x, y)| {
                                PathElement::new(
                                    vec![(x + 8, y - 6), (x + 8, y + 6)],
                                    colour.stroke_width(2),
                                )
                            });
                        labelled = true;
                    }
                }
            }
            for (i, t) in annotations.detected.iter().enumerate() {
                let series = chart.draw_series(std::iter::once(PathElement::new(
                    vec![(*t, lo - pad), (*t, hi + pad)],
                    BLACK.stroke_width(1),
                )))?;
                if i == 0 && k == 0 {
                    series.label("detected changepoint").legend(|(x, y)| {
                        PathElement::new(
                            vec![(x + 8, y - 6), (x + 8, y + 6)],
                            BLACK.stroke_width(1),
                        )
                    });
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .margin(2)
                .label_font(("sans-serif", 10))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .draw()?;
        }
        root.present()?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stream(name: &str, kind: StreamKind, channels: &[&str], values: Vec<f64>) -> Stream {
        let dim = channels.len();
        Stream {
            name: name.into(),
            kind,
            channels: channels.iter().map(|c| (*c).to_owned()).collect(),
            times: (0..values.len() / dim).map(|i| i as f64 * 0.01).collect(),
            values,
        }
    }

    #[test]
    fn the_hands_aperture_is_drawn_in_mm_and_other_streams_as_recorded() {
        let recording = Recording {
            streams: vec![
                stream(
                    "hand/joints",
                    StreamKind::Other,
                    &["aperture", "velocity"],
                    vec![0.1, 0.0, 0.09, -1.0],
                ),
                stream(
                    "gripper/effort",
                    StreamKind::Other,
                    &["effort"],
                    vec![3.0, 4.0],
                ),
            ],
        };
        let p = panels(&recording);
        assert_eq!(p.len(), 2);
        assert_eq!((p[0].unit.as_str(), p[0].lines.len()), ("mm", 1));
        assert!((p[0].lines[0].1[1].1 - 90.0).abs() < 1e-9);
        assert_eq!(p[1].unit, "as recorded");
        assert_eq!(p[1].lines[0].1[1].1, 4.0);
    }
}
