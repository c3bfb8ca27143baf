//! The CPU backend: the four stages on all cores with rayon.
//!
//! Every stage writes each output element from exactly one task and every reduction is either
//! a max (exact in any order) or a sum over fixed chunks added in order, so results are bitwise
//! identical for any number of threads.

mod engine;
pub mod forces;
pub mod grid;
pub mod integrate;
pub mod loads;
pub mod release;
pub use engine::Engine;
pub mod rigid;
mod snapshot;
pub mod timestep;

/// Chunk length of deterministic parallel sums.
pub(crate) const SUM_CHUNK: usize = 1024;
