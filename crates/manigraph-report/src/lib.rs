//! Figures as SVG, drawn with plotters and a bundled font (DejaVu Sans, its licence in
//! `assets/`), so that no system library or font is needed.
//!
//! [`recording::plot`] draws every modality of a recording over time with the true
//! primitives and contact events, when known.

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
