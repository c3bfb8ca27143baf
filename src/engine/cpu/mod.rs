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
pub use engine::reached;
pub use engine::Engine;
pub mod rigid;
pub mod timestep;

/// Chunk length of deterministic parallel sums.
pub(crate) const SUM_CHUNK: usize = 1024;

/// Checks a wall move: the index exists and the point is finite (both backends).
pub(crate) fn check_wall_point(
    index: usize,
    walls: usize,
    point: [f64; 3],
) -> Result<(), crate::engine::error::EngineError> {
    if index >= walls {
        return Err(crate::engine::error::EngineError::Load(format!(
            "wall {index} does not exist (the model has {walls} walls)"
        )));
    }
    if point.iter().any(|c| !c.is_finite()) {
        return Err(crate::engine::error::EngineError::Load(format!(
            "wall {index}'s new point {point:?} is not finite"
        )));
    }
    Ok(())
}
