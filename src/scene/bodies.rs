//! The scene's bodies and planes: shapes, their particle resolution, reinforcement and
//! supports (the `[[bodies]]`, `[[planes]]` and `[resolution]` tables).

use serde::{Deserialize, Serialize};

/// Particle resolution of the bodies (a body may override it).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Resolution {
    /// Target particle count per block; the lattice spacing is chosen to come closest.
    /// Default 700, the paper's 80t block.
    pub particles_per_block: usize,
    /// Particle diameter \[m\]; when given it overrides `particles_per_block`.
    pub diameter: Option<f64>,
    /// Neighbour-list skin as a fraction of the largest diameter. Default 0.25 (below the
    /// FCC next-nearest gap of 0.41 d, so intact lattices have no candidate pairs).
    pub skin: f64,
    /// How bodies are filled: "fcc" (default: the face-centred cubic lattice of equal spheres,
    /// 12 bonds each) or "random" (a random dense packing of polydisperse spheres from the
    /// scene's `seed`, bonded to its Laguerre neighbours with the faces' areas; see
    /// `geometry::packing`). Plates with `rebar` need "fcc" (the bars follow lattice chains).
    pub packing: PackingKind,
    /// Largest over smallest particle radius of a random packing (>= 1). Default 1.5.
    pub size_ratio: f64,
}

/// How bodies are filled with particles.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PackingKind {
    /// The FCC lattice (the default).
    #[default]
    Fcc,
    /// A random dense packing with Laguerre bond areas.
    Random,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            particles_per_block: 700,
            diameter: None,
            skin: 0.25,
            packing: PackingKind::Fcc,
            size_ratio: 1.5,
        }
    }
}

/// Body shapes.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// A tetrapod of a catalogue `type` or custom `dimensions_mm`.
    Tetrapod,
    /// A rectangular plate (box) of `size`.
    Plate,
    /// A circular cylinder of `size = [D, D, L]`: diameter D across body x and y, length L
    /// along body z (a splitting-test specimen).
    Cylinder,
}

/// A body.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Name for reports. Default "body`<k>`".
    #[serde(default)]
    pub name: Option<String>,
    /// Shape.
    pub shape: Shape,
    /// Tetrapod type: "0.5t", "5t" or "80t".
    #[serde(default, rename = "type")]
    pub block_type: Option<String>,
    /// Custom tetrapod dimensions [d, S, h, 2r1, 2r2] in mm (the paper's table columns).
    #[serde(default)]
    pub dimensions_mm: Option<[f64; 5]>,
    /// Plate size \[m\] (x, y, z); a cylinder's [D, D, L].
    #[serde(default)]
    pub size: Option<[f64; 3]>,
    /// Position of the body's reference point (tetrapod: the centre of the legs; plate: its
    /// centre) \[m\].
    #[serde(default)]
    pub position: [f64; 3],
    /// Places the body at the height where its lowest particle's surface is at this z \[m\],
    /// replacing `position`'s z. (The particle lattice fills the shape from inside, so the
    /// lowest particle surface lies above the shape's lowest point, by up to one particle
    /// radius: placing the shape itself misses a gap to the floor by that much.)
    #[serde(default)]
    pub lowest_surface: Option<f64>,
    /// Rotation axis (body frame to world). Default +z.
    #[serde(default = "default_axis")]
    pub axis: [f64; 3],
    /// Rotation angle about `axis` \[degrees\]. Default 0 (tetrapod standing, one leg up).
    #[serde(default)]
    pub angle_deg: f64,
    /// Initial velocity [m/s].
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Initial angular velocity about the reference point [rad/s].
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Material name. Default "concrete".
    #[serde(default = "default_material")]
    pub material: String,
    /// Kinematic: unaffected by forces, moving with its given `velocity` (default zero: held in
    /// place, a support). Default false.
    #[serde(default)]
    pub fixed: bool,
    /// A rigid block (clump): its particles move as one rigid body, carry no bonds and allow a
    /// far larger time step (for packing computations). Default false.
    #[serde(default)]
    pub rigid: bool,
    /// Rigid until loaded (tetrapods only): the block is a rigid clump until the contact and
    /// load forces on it exceed this fraction of the force that cracks one of its legs
    /// ([`crate::geometry::tetrapod::TetrapodDims::leg_crack_force`]), and bonded concrete that
    /// can crack from then on. Default: absent (deformable throughout, or rigid with `rigid`).
    #[serde(default)]
    pub deform_at: Option<f64>,
    /// Particle diameter override \[m\].
    #[serde(default)]
    pub diameter: Option<f64>,
    /// Particle count override.
    #[serde(default)]
    pub particles: Option<usize>,
    /// A plate's reinforcement (plates only).
    #[serde(default)]
    pub rebar: Option<RebarSpec>,
    /// Turn of a plate's FCC lattice about its normal (body z) \[degrees\] (plates only). Default
    /// 0: the in-plane bonds of each layer run along the plate's diagonals; 45: along its edges.
    /// With rebar only 0 or 45 (the bars follow lattice bond chains).
    #[serde(default)]
    pub lattice_angle_deg: f64,
    /// A plate's edge supports (plates only).
    #[serde(default)]
    pub supports: Option<SupportSpec>,
}

/// Reinforcement of a plate: a grid of bars along body x and body y, one through the centre and
/// the others `spacing` apart, in the mid-thickness lattice layer (the paper) or, with `cover`,
/// in the two lattice layers nearest to `cover` below each face (a plate reinforced as built).
/// The bonds along a bar (both particles in the layer, the bond's midpoint within 0.1 d of the
/// bar line, which picks one zigzag chain of the FCC layer) are linear elastic with the
/// concrete's initial stiffness and never fail. The paper treats the bars as rigid "to
/// accelerate computation"; a rigid body would also forbid the plate's bending, so we keep the
/// reinforcement's defining property (it holds the plate together through cracks) and the
/// concrete's time step.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RebarSpec {
    /// Bar spacing \[m\].
    pub spacing: f64,
    /// Depth of the bars below each face \[m\]; absent: one layer at mid-thickness.
    #[serde(default)]
    pub cover: Option<f64>,
}

/// Which pair of a plate's edges is supported.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SupportedEdges {
    /// The two edges at body x = +-size\[0\]/2 (a one-way slab spanning along x).
    X,
    /// The two edges at body y = +-size\[1\]/2.
    Y,
    /// All four edges.
    Xy,
}

/// Edge supports of a plate: its back-face particles (body -z layer, the side away from the
/// load) within `width` of the supported edges are held fixed. A line support on the back face,
/// so the plate can bend over it; it holds in both directions, and the bonds to it may fail.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Supported edges: "x", "y" or "xy".
    pub edges: SupportedEdges,
    /// Width of the support strip from the edge \[m\].
    pub width: f64,
}

impl BodySpec {
    /// A free tetrapod of a catalogue type at `position`, standing, at rest, of concrete.
    pub fn tetrapod(name: &str, block_type: &str, position: [f64; 3]) -> Self {
        BodySpec {
            name: Some(name.to_string()),
            shape: Shape::Tetrapod,
            block_type: Some(block_type.to_string()),
            dimensions_mm: None,
            size: None,
            position,
            lowest_surface: None,
            axis: default_axis(),
            angle_deg: 0.0,
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            material: default_material(),
            fixed: false,
            rigid: false,
            deform_at: None,
            diameter: None,
            particles: None,
            rebar: None,
            lattice_angle_deg: 0.0,
            supports: None,
        }
    }
}

fn default_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}
fn default_material() -> String {
    "concrete".to_string()
}

/// An infinite plane.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    /// Name for reports.
    #[serde(default)]
    pub name: Option<String>,
    /// A point on the plane \[m\].
    pub point: [f64; 3],
    /// Normal pointing into the domain (normalised on load).
    pub normal: [f64; 3],
    /// How the plane deforms in a contact: "same_material" (default: an elastic half-space of
    /// each particle's own E and nu, eq 1 with d_j -> infinity), "rigid" (only the particle
    /// deforms), or "elastic" with `young` and `poisson`.
    #[serde(default = "default_plane_contact")]
    pub contact: String,
    /// Young's modulus of an "elastic" plane \[Pa\].
    #[serde(default)]
    pub young: Option<f64>,
    /// Poisson ratio of an "elastic" plane.
    #[serde(default)]
    pub poisson: Option<f64>,
}

fn default_plane_contact() -> String {
    "same_material".to_string()
}

impl PlaneSpec {
    /// A plane of the default contact (the particles' own material).
    pub fn new(name: Option<&str>, point: [f64; 3], normal: [f64; 3]) -> Self {
        PlaneSpec {
            name: name.map(str::to_string),
            point,
            normal,
            contact: default_plane_contact(),
            young: None,
            poisson: None,
        }
    }
}
