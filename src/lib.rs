//! breakwater: Distinct Element Method simulation of concrete wave-dissipating blocks
//! (tetrapods) and caisson walls on a breakwater, after the JSCE 2012 paper reproduced here.
//!
//! Layers, each using only those below it:
//! - [`real`], [`physics`] (contact and bond laws as pure functions), [`geometry`] (block shapes,
//!   particle lattices, fits), [`loads`] (load tables, schedules, exposure);
//! - [`engine`]: the [`engine::Simulator`] interface and its two backends, built from a
//!   [`engine::Model`];
//! - [`scene`]: the scene file as data (it uses the engine's plain enums as value types);
//!   [`setup`]: scene -> geometry -> [`engine::Model`];
//! - [`output`] (NetCDF, VTK, CSV, plots) and [`driver`], the one run loop over a simulator;
//! - [`cosim`]: the co-simulation master over partners that exchange signals per window;
//! - [`validation`] and [`mod@bench`]: the paper's cases and the performance case;
//! - [`cli`]: the sub-commands' work; `main.rs` only parses the command line and dispatches.

pub mod bench;
pub mod cli;
pub mod cosim;
pub mod driver;
pub mod engine;
pub mod geometry;
pub mod loads;
pub mod output;
pub mod physics;
pub mod real;
pub mod scene;
pub mod setup;
pub mod studies;
pub mod validation;
