//! The paper's validation cases (section 4): block against a rigid wall (Fig. 6), block against
//! a concrete plate (Figs. 7-8); and the model concrete's own stiffness and strength (uniaxial tests
//! of the lattice).

pub mod bending;
pub mod brazilian;
pub mod crack_mode;
pub mod failure_mode;
pub mod plate;
pub mod regression;
pub mod spin;
pub mod uniaxial;
pub mod wall;
