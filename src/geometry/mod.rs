//! Block shapes filled with particle lattices, and the bonds between lattice neighbours.
//!
//! Every body is a face-centred cubic (FCC) lattice of equal spheres of diameter d touching their
//! 12 nearest neighbours; a bond joins each pair of nearest neighbours. FCC is the densest packing
//! and the most isotropic of the simple lattices, and all its bonds have the same length d.

pub mod fit;
pub mod lattice;
pub mod plate;
pub mod tetrapod;

pub use lattice::{fcc_fill, pairs_within, BodyGeometry};
