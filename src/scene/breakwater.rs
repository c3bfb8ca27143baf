//! The `[breakwater]` table: a slice of a caisson breakwater covered with tetrapods, expanded
//! into ordinary bodies and planes before validation (so every body is checked like any other).
//!
//! Cross-section (x seaward to landward, z up, the still water level at z = 0, the wave
//! running along +x):
//! - the rubble mound: a rigid horizontal plane at z = -h' (Goda's caisson base depth), the
//!   caisson and the blocks standing on it. The mound is not a packed layer and has no slope;
//!   the sea bed below it (z = -h) enters only through Goda's profile;
//! - the caisson's seaward wall: a bonded concrete slab from z = -h' to the crest +h_c, its
//!   seaward face at x = 0, `wall_thickness` thick, as wide as the slice, supported along its
//!   four edges on its landward face (where the caisson's partition walls, bottom slab and cap
//!   hold it) and backed by the caisson's rigid body (its filled cells): a rigid plane touching
//!   the wall particles' back surface (`caisson_body`; the force on it is the caisson's
//!   reaction). The wall can crack under impacts and the wave, but not bend into the caisson;
//! - the armour: standing tetrapods in `tiers`, the top tier `crown_columns` blocks deep from
//!   the wall (the two layers at the crown) and each tier below one column deeper (a slope of
//!   about one block per tier; odd tiers over the gaps of the tier below), `rows` blocks along
//!   the slice, placed with gaps in the air above the mound, then pushed against the caisson
//!   and dropped to settle (`breakwater pack`, see studies::pack);
//! - side walls: two frictional rigid planes bound the slice at y = +-width/2. A periodic slice
//!   would let blocks interlock across its ends; the engine has no periodic boundaries, so the
//!   side walls are a documented stiffening of the layer along the axis.
//!
//! Realisations: every block's position (x and y) and yaw are perturbed from the scene seed
//! (SplitMix64), by up to `perturbation` leg lengths and +-60 degrees of yaw (a standing
//! tetrapod repeats every 120 degrees about the vertical, so this covers every yaw).

use super::bodies::{BodySpec, PlaneSpec, Shape, SupportSpec, SupportedEdges};
use crate::geometry::packing::SplitMix64;
use crate::geometry::tetrapod::TetrapodDims;
use serde::{Deserialize, Serialize};

/// The `[breakwater]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BreakwaterSpec {
    /// Tetrapod type. Default "80t" (the paper).
    pub block_type: String,
    /// Particles per block. Default: the scene's `resolution.particles_per_block`.
    pub block_particles: Option<usize>,
    /// Slice width along the breakwater's axis \[m\]. Default 12.
    pub width: f64,
    /// Tiers of blocks. Default 3.
    pub tiers: usize,
    /// Blocks from the wall in the top tier. Default 2 (two layers at the crown).
    pub crown_columns: usize,
    /// Blocks along the slice per column. Default: as many as fit in the width.
    pub rows: Option<usize>,
    /// Gap between placed blocks before the drop \[m\]. Default 0.3.
    pub gap: f64,
    /// Depth of the mound's top (the caisson's base) below the SWL \[m\]. Default: the wave's
    /// h', else 10.
    pub mound_depth: Option<f64>,
    /// Crest height above the SWL \[m\]. Default: the wave's h_c, else 5.
    pub crest: Option<f64>,
    /// Thickness of the caisson's seaward wall \[m\]. Default 0.8.
    pub wall_thickness: f64,
    /// Particle diameter in the wall \[m\]. Default 0.4.
    pub wall_diameter: f64,
    /// Width of the wall's edge supports \[m\]. Default 0.6.
    pub support_width: f64,
    /// The caisson's width B, from its seaward face to its landward heel \[m\]: the lever
    /// arm of the wall's vertical forces in the overturning moment about the heel (the
    /// caisson behind the wall is a rigid plane, not modelled further). Default: the wave's
    /// B, else 20 (Goda's default).
    pub caisson_width: Option<f64>,
    /// Largest random offset of a block's x and y, in leg lengths. Default 0.5 (the paper).
    pub perturbation: f64,
    /// A packed state (`breakwater pack` writes it), relative to the scene file: the blocks
    /// start where it put them.
    pub packed: Option<String>,
    /// Blocks are rigid clumps throughout (no cracking; for packing). Default false.
    pub rigid_blocks: bool,
    /// Rigid until loaded: each block is a rigid clump until the contact and wave forces on it
    /// exceed this fraction of the force that cracks one of its legs, then bonded concrete (the
    /// bodies' `deform_at`). Default: absent (deformable throughout). Not with `rigid_blocks`.
    pub deform_at: Option<f64>,
}

impl Default for BreakwaterSpec {
    fn default() -> Self {
        BreakwaterSpec {
            block_type: "80t".into(),
            block_particles: None,
            width: 12.0,
            tiers: 3,
            crown_columns: 2,
            rows: None,
            gap: 0.3,
            mound_depth: None,
            crest: None,
            wall_thickness: 0.8,
            wall_diameter: 0.4,
            support_width: 0.6,
            caisson_width: None,
            perturbation: 0.5,
            packed: None,
            rigid_blocks: false,
            deform_at: None,
        }
    }
}

/// Names of the generated parts.
pub const WALL: &str = "caisson_wall";
/// The mound plane's name.
pub const MOUND: &str = "mound";
/// The plane of the caisson's rigid body behind its wall.
pub const CAISSON_BODY: &str = "caisson_body";
/// The names of the generated planes.
pub const PLANES: [&str; 4] = [MOUND, CAISSON_BODY, "side_south", "side_north"];

/// One block's pose in a packed state: the rotation and translation that map the block's
/// placed particles (as the scene builds them without a packed state) onto its packed ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlockPose {
    /// Body name.
    pub name: String,
    /// Rotation (row-major).
    pub rotation: [[f64; 3]; 3],
    /// Translation \[m\].
    pub translation: [f64; 3],
}

/// A packed state: the settled poses of every block, with what it was packed from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackedState {
    /// The scene's seed.
    pub seed: u64,
    /// Simulated packing time \[s\].
    pub time: f64,
    /// Kinetic energy at the end \[J\].
    pub kinetic: f64,
    /// Poses.
    pub blocks: Vec<BlockPose>,
}

impl BreakwaterSpec {
    /// Checks the values; errors are (key under `breakwater`, message).
    pub fn check(&self) -> Result<(), (String, String)> {
        if TetrapodDims::of_type(&self.block_type).is_none() {
            return Err((
                "block_type".into(),
                format!(
                    "unknown type \"{}\"; allowed: {}",
                    self.block_type,
                    crate::geometry::tetrapod::TYPES.join(", ")
                ),
            ));
        }
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((k.to_string(), format!("must be a positive number, got {v}")))
            }
        };
        pos("width", self.width)?;
        pos("gap", self.gap)?;
        pos("wall_thickness", self.wall_thickness)?;
        pos("wall_diameter", self.wall_diameter)?;
        pos("support_width", self.support_width)?;
        if let Some(b) = self.caisson_width {
            pos("caisson_width", b)?;
        }
        if let Some(m) = self.mound_depth {
            pos("mound_depth", m)?;
        }
        if let Some(c) = self.crest {
            pos("crest", c)?;
        }
        if !(self.perturbation.is_finite() && (0.0..=1.0).contains(&self.perturbation)) {
            return Err((
                "perturbation".into(),
                format!("must lie in [0, 1] leg lengths, got {}", self.perturbation),
            ));
        }
        if let Some(f) = self.deform_at {
            if !(f.is_finite() && f > 0.0 && f <= 10.0) {
                return Err((
                    "deform_at".into(),
                    format!("must be a fraction of the leg's cracking force in (0, 10], got {f}"),
                ));
            }
            if self.rigid_blocks {
                return Err((
                    "deform_at".into(),
                    "blocks that are rigid throughout (rigid_blocks) cannot turn deformable".into(),
                ));
            }
        }
        if self.tiers == 0 || self.tiers > 20 {
            return Err(("tiers".into(), "must be 1 to 20".into()));
        }
        if self.crown_columns == 0 || self.crown_columns > 20 {
            return Err(("crown_columns".into(), "must be 1 to 20".into()));
        }
        if self.rows == Some(0) || self.rows.is_some_and(|r| r > 50) {
            return Err(("rows".into(), "must be 1 to 50".into()));
        }
        // The slice must hold a block across: its width (two reaches of a lower leg, the
        // gaps at both side walls).
        let reach = self.reach();
        let least = 2.0 * reach + 2.0 * self.gap;
        if self.width < least {
            return Err((
                "width".into(),
                format!(
                    "the slice ({} m) must hold one {} block across: at least {least:.3} m (the block's width {:.3} m and the gap {} m at each side wall)",
                    self.width,
                    self.block_type,
                    2.0 * reach,
                    self.gap
                ),
            ));
        }
        let along = (self.width - self.gap) / self.spacing().0;
        if self.rows.is_none() && along > 50.0 {
            return Err((
                "width".into(),
                format!(
                    "the slice ({} m) holds {along:.3e} blocks along it, more than the 50 a slice takes (`rows` 1 to 50); give a narrower width or rows",
                    self.width
                ),
            ));
        }
        if 2.0 * self.wall_diameter > self.wall_thickness {
            return Err((
                "wall_diameter".into(),
                format!(
                    "the wall needs at least two particles through its thickness: {} m particles in a {} m wall",
                    self.wall_diameter, self.wall_thickness
                ),
            ));
        }
        Ok(())
    }

    fn dims(&self) -> TetrapodDims {
        TetrapodDims::of_type(&self.block_type).expect("checked")
    }

    /// The horizontal reach of a lower leg from the block's axis \[m\] (half the block's width).
    fn reach(&self) -> f64 {
        let t = self.dims();
        let s8 = 8f64.sqrt() / 3.0; // sin of the lower legs' angle to the vertical
        s8 * t.leg_length() + t.r1
    }

    /// Block spacing in the placing grid \[m\]: across, the block's width (two horizontal
    /// reaches of a lower leg) plus the gap plus twice the largest perturbation, so that
    /// perturbed neighbours never overlap; up, its height plus the gap between tiers.
    fn spacing(&self) -> (f64, f64) {
        let t = self.dims();
        (
            2.0 * self.reach() + self.gap + 2.0 * self.perturbation * t.leg_length(),
            t.h + self.gap,
        )
    }

    /// Blocks per column along the slice.
    pub fn rows(&self) -> usize {
        let (s, _) = self.spacing();
        self.rows
            .unwrap_or_else(|| ((self.width - self.gap) / s).floor().max(1.0) as usize)
    }

    /// The bodies and planes of the slice (blocks perturbed from `seed`), the wall first.
    pub fn expand(&self, seed: u64, mound: f64, crest: f64) -> (Vec<BodySpec>, Vec<PlaneSpec>) {
        let t = self.dims();
        let (s, s_z) = self.spacing();
        let rows = self.rows();
        let height = mound + crest;
        let mut bodies = vec![BodySpec {
            name: Some(WALL.into()),
            shape: Shape::Plate,
            // Body x along world +z (height), y along y (width), z (thickness) along -x.
            size: Some([height, self.width - 2.0 * self.gap, self.wall_thickness]),
            position: [0.5 * self.wall_thickness, 0.0, 0.5 * (crest - mound)],
            axis: [0.0, 1.0, 0.0],
            angle_deg: -90.0,
            diameter: Some(self.wall_diameter),
            lowest_surface: Some(-mound + 0.002),
            supports: Some(SupportSpec {
                edges: SupportedEdges::Xy,
                width: self.support_width,
            }),
            ..BodySpec::tetrapod(WALL, &self.block_type, [0.0; 3])
        }];
        bodies[0].block_type = None;
        let mut rng = SplitMix64::new(seed ^ 0xB4EA_C0A7);
        let leg = t.leg_length();
        for tier in 0..self.tiers {
            let columns = self.crown_columns + (self.tiers - 1 - tier);
            for c in 0..columns {
                for r in 0..rows {
                    let y = (r as f64 - 0.5 * (rows as f64 - 1.0)) * s;
                    // Odd tiers stand over the gaps of the tier below.
                    let stagger = 0.5 * (tier % 2) as f64;
                    let x = -(self.gap + (c as f64 + 0.5 + stagger) * s);
                    let mut off = |scale: f64| (2.0 * rng.uniform() - 1.0) * scale;
                    let (dx, dy) = (off(self.perturbation * leg), off(self.perturbation * leg));
                    let yaw = off(60.0);
                    // Keep the perturbed block inside the slice and off the wall.
                    let half = 0.5 * (s - self.gap) - self.perturbation * leg;
                    let y = (y + dy).clamp(-0.5 * self.width + half, 0.5 * self.width - half);
                    let x = (x + dx).min(-(self.gap + half));
                    // The lowest particle surface `gap` above the mound (tier 0) or the tiers
                    // below; `lowest_surface` places the lattice itself, not the shape.
                    let z = -mound + self.gap + tier as f64 * s_z;
                    let name = format!("block_t{tier}_c{c}_r{r}");
                    bodies.push(BodySpec {
                        angle_deg: yaw,
                        particles: self.block_particles,
                        rigid: self.rigid_blocks,
                        deform_at: self.deform_at,
                        lowest_surface: Some(z),
                        ..BodySpec::tetrapod(&name, &self.block_type, [x, y, 0.0])
                    });
                }
            }
        }
        let planes = vec![
            PlaneSpec::new(Some(MOUND), [0.0, 0.0, -mound], [0.0, 0.0, 1.0]),
            // The caisson's rigid body (its filled cells) behind the wall; setup moves it onto
            // the wall particles' back surface.
            PlaneSpec::new(
                Some(CAISSON_BODY),
                [self.wall_thickness, 0.0, 0.0],
                [-1.0, 0.0, 0.0],
            ),
            PlaneSpec::new(
                Some("side_south"),
                [0.0, -0.5 * self.width, 0.0],
                [0.0, 1.0, 0.0],
            ),
            PlaneSpec::new(
                Some("side_north"),
                [0.0, 0.5 * self.width, 0.0],
                [0.0, -1.0, 0.0],
            ),
        ];
        (bodies, planes)
    }
}
