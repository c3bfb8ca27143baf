//! Block shapes filled with particle lattices, and the bonds between lattice neighbours.
//!
//! Every body is a face-centred cubic (FCC) lattice of equal spheres of diameter d touching their
//! 12 nearest neighbours; a bond joins each pair of nearest neighbours. FCC is the densest packing
//! and the most isotropic of the simple lattices, and all its bonds have the same length d.
//! Or (`resolution.packing = "random"`) a random dense packing of polydisperse spheres
//! (`packing`), bonded to its neighbours in the radical tessellation (`laguerre`) with the
//! faces' areas: no preferred directions, no planes of bonds for cracks to follow.

pub mod cylinder;
pub mod fit;
pub mod laguerre;
pub mod lattice;
pub mod packing;
pub mod plate;
pub mod tetrapod;

pub use lattice::{fcc_fill, pairs_within, BodyGeometry};
