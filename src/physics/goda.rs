//! Goda's wave pressure: the formulas live in the `breakwater-goda` crate (`crates/goda`),
//! shared with the `goda_wave` FMU in `fmus/`, so both evaluate the same code.

pub use breakwater_goda::*;
