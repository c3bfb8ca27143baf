//! The paper's validation cases (section 4): block against a rigid wall (Fig. 6), block against
//! a concrete plate (Figs. 7-8).

pub mod failure_mode;
pub mod plate;
pub mod wall;
