//! Physics laws as pure functions of numbers, numbered after the paper's equations.
//!
//! Nothing here knows about the engine's state: the CPU backend, the GPU kernels (which mirror
//! these formulas in WGSL) and the tests all check against these functions.

pub mod bond;
pub mod concrete;
pub mod contact;
pub mod goda;
pub mod lattice;
pub mod rate;
pub mod stream_function;
pub mod waves;
