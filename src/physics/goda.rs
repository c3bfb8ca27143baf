//! Goda's wave pressure: the formulas live in the `breakwater-goda` crate (`crates/goda`),
//! shared with the `goda_wave` FMU in `fmus/`, so both evaluate the same code.

pub use breakwater_goda::*;

/// The profile as a load table over z relative to the SWL (exact: the profile is piecewise
/// linear between its corners).
pub fn profile_table(p: &GodaPressure) -> crate::loads::Table {
    let (x, y) = p.profile_points();
    crate::loads::Table {
        x: x.to_vec(),
        y: y.to_vec(),
    }
}
