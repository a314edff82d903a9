//! A simulated robot for manigraph: an impedance-controlled arm with a two-finger hand and
//! BioTac-like tactile fingertips, a quasi-static contact simulation, tasks as scene files,
//! and a scripted teacher that demonstrates them.
//!
//! The simulator implements [`manigraph::robot::Robot`], the interface a real robot driver
//! implements; nothing downstream knows which one it talks to.

pub mod biotac;
pub mod evaluate;
pub mod execution;
pub mod output;
pub mod robot;
pub mod scene;
pub mod teacher;
pub mod terrain;
pub mod training;
pub mod world;
