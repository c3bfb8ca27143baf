//! The small checks, one test binary: the laws (Hertz, the bond law, the concrete calibration,
//! lattice tension, crack modes, precision, conservation, rigid bodies), the scene's errors
//! and the load models, the Goda command and the co-simulation master, determinism, the random
//! packing and the wall collision. Each was its own binary; linking fifteen binaries of the
//! whole crate cost CI about two minutes for tests that run in seconds.

#[path = "../common/mod.rs"]
mod common;

mod bond_law;
mod concrete_tests;
mod conservation;
mod cosim_master;
mod crack_mode;
mod determinism;
mod goda_cli;
mod hertz;
mod lattice_tension;
mod load_models;
mod precision;
mod random_packing;
mod rigid;
mod scene_errors;
mod wall_collision;
