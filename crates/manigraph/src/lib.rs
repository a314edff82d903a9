//! manigraph: learning manipulation graphs from demonstrations with multimodal sensory
//! signals (after Su, Kroemer, Loeb, Sukhatme & Schaal, ICRA 2018).
//!
//! The modules follow the pipeline: [`io`] reads recordings into [`signals`], [`segment`]
//! finds changepoints in them, [`score`] measures segmentations against labels.

pub mod cluster;
pub mod explore;
pub mod io;
pub mod manipulation;
pub mod modes;
pub mod replay;
pub mod robot;
pub mod score;
pub mod segment;
pub mod signals;
pub mod skills;
mod stats;
