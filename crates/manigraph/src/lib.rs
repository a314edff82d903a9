//! manigraph: learning manipulation graphs from demonstrations with multimodal sensory
//! signals (after Su, Kroemer, Loeb, Sukhatme & Schaal, ICRA 2018).
//!
//! The modules follow the pipeline: [`io`] reads recordings into [`signals`], [`segment`]
//! finds changepoints in them, [`skills`] clusters the segments' goals into a skill graph
//! ([`cluster`]), [`replay`] executes skills on a [`robot::Robot`] with the exploratory
//! movements of [`explore`], [`modes`] clusters the tactile responses into contact modes,
//! and [`manipulation`] builds the manipulation graph and monitors executions; [`score`]
//! measures segmentations against labels.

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
