//! Figures as SVG, drawn with plotters and a bundled font (DejaVu Sans, its licence in
//! `assets/`), so that no system library or font is needed.
//!
//! [`recording::plot`] draws every modality of a recording over time with the true
//! primitives and contact events, when known.

pub mod graph;
pub mod heatmap;
pub mod rates;
pub mod recording;
pub mod timeline;

use std::sync::Once;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The drawing backend failed.
    #[error("drawing: {0}")]
    Draw(String),
    /// The data lacks what the figure needs.
    #[error("{0}")]
    Data(String),
}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for ReportError
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        ReportError::Draw(e.to_string())
    }
}

/// Line and fill colours, distinguishable on white (the Tableau 10 and two more).
pub(crate) const PALETTE: [plotters::style::RGBColor; 12] = {
    use plotters::style::RGBColor;
    [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(0, 0, 128),
        RGBColor(128, 64, 0),
    ]
};

/// Draws the legend of `chart` in its upper right corner, on a translucent white box.
pub(crate) fn draw_legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
) -> Result<(), ReportError>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    draw_legend_at(chart, plotters::chart::SeriesLabelPosition::UpperRight)
}

/// Draws the legend of `chart` at `position`, on a translucent white box.
pub(crate) fn draw_legend_at<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    position: plotters::chart::SeriesLabelPosition,
) -> Result<(), ReportError>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::prelude::*;
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", 11))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()?;
    Ok(())
}

static FONT: Once = Once::new();

/// Registers the bundled font as `sans-serif` (once per process).
pub(crate) fn register_font() {
    FONT.call_once(|| {
        // The bundled file is a valid TrueType font; a failure leaves text undrawn,
        // which the drawing calls then report.
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            include_bytes!("../assets/DejaVuSans.ttf"),
        );
    });
}
