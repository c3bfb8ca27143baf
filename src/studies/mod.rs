//! The studies: many runs of a scene (or of a paper's case) through the one driver, each a
//! small module over the loop that says what it varies and what it records.
//!
//! - [`wall`]: the paper's Fig. 6, a block against a rigid wall at several speeds (the `sweep`
//!   command), with the Hertz estimate and a power-law fit;
//! - [`plate`]: the paper's Figs. 7-8, a block against a reinforced plate, its failure
//!   classified (the `plate` command; a mode map over impact speeds);
//! - [`pack`]: a breakwater's blocks settled as rigid clumps into a packed state (`pack`);
//! - [`breakwater`]: realisations of a `[breakwater]` scene under the wave load, with the
//!   paper's section 5 records (`run --realisations`);
//! - [`damage`]: the damage curve, those realisations over the wave height against the
//!   stability number (`damage-curve`);
//! - [`fidelity`]: rigid until loaded against deformable throughout, the differences and their
//!   tolerances.
//!
//! The concrete's calibration (uniaxial, splitting, bending, spin) is in `validation`.

pub mod breakwater;
pub mod damage;
pub mod fidelity;
pub mod pack;
pub mod plate;
pub mod wall;
