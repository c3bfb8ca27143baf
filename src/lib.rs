//! breakwater: Distinct Element Method simulation of concrete wave-dissipating blocks
//! (tetrapods) and caisson walls on a breakwater, after the JSCE 2012 paper reproduced here.
//!
//! Layers, in the one direction of dependency: [`scene`] (the scene file) -> [`geometry`]
//! (block shapes and particle lattices) -> [`physics`] (contact and bond laws as pure
//! functions) -> [`engine`] (state, the four step stages, time step control) -> [`output`]
//! -> the CLI.

pub mod bench;
pub mod driver;
pub mod engine;
pub mod geometry;
pub mod loads;
pub mod output;
pub mod physics;
pub mod real;
pub mod scene;
pub mod validation;
