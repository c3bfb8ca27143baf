//! Tetrapod: four truncated-cone legs whose axes leave the centre along tetrahedral directions.
//!
//! Dimensions follow the paper's table (mm): type, d, S, h, 2r1 (tip diameter), 2r2 (leg diameter
//! at the centre). The leg length L (centre to tip face) is taken from the standing height h:
//! standing on three legs with the fourth vertical, the top face is at L above the centre and the
//! lowest edge of a lower tip face at L/3 + r1 sin(theta) below it (cos theta = 1/3), so
//! h = 4L/3 + r1 sqrt(8)/3. The body frame has the upright leg along +z and the block standing,
//! so the identity orientation is the standing block; its origin is the centre of the legs.
//!
//! Mass: the three sizes are geometrically similar and one frustum model cannot give all three
//! nominal masses. We keep the paper's dimensions and the 2.30 t/m^3 density and report the
//! geometric mass beside the nominal one (`TetrapodDims::nominal_mass`, in the body report); a
//! scene may override the density if it wants the nominal mass.

use super::lattice::{grid_volume, BodyGeometry};
use super::packing::Fill;

/// Tetrapod dimensions in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TetrapodDims {
    /// Table value d \[m\] (kept for reference).
    pub d: f64,
    /// Table value S \[m\] (kept for reference).
    pub s: f64,
    /// Standing height h \[m\].
    pub h: f64,
    /// Tip radius r1 \[m\].
    pub r1: f64,
    /// Leg radius at the centre r2 \[m\].
    pub r2: f64,
    /// Nominal mass \[kg\] of the type, if it is a catalogue type.
    pub nominal_mass: Option<f64>,
}

/// The paper's block types.
pub const TYPES: [&str; 3] = ["0.5t", "5t", "80t"];

impl TetrapodDims {
    /// The paper's table for a type name ("0.5t", "5t", "80t").
    pub fn of_type(name: &str) -> Option<Self> {
        let (row, mass) = match name {
            "0.5t" => ([967.0, 1075.0, 900.0, 270.0, 540.0], 500.0),
            "5t" => ([2074.0, 2306.0, 1930.0, 580.0, 1160.0], 5000.0),
            "80t" => ([5375.0, 5975.0, 5000.0, 1500.0, 3000.0], 80000.0),
            _ => return None,
        };
        let mut t = Self::from_mm(row);
        t.nominal_mass = Some(mass);
        Some(t)
    }

    /// Custom dimensions from a table row [d, S, h, 2r1, 2r2] in mm.
    pub fn from_mm(row: [f64; 5]) -> Self {
        TetrapodDims {
            d: row[0] / 1e3,
            s: row[1] / 1e3,
            h: row[2] / 1e3,
            r1: row[3] / 2e3,
            r2: row[4] / 2e3,
            nominal_mass: None,
        }
    }

    /// Leg length L, centre to tip face, from h = 4L/3 + r1 sqrt(8)/3.
    pub fn leg_length(&self) -> f64 {
        0.75 * (self.h - self.r1 * 8f64.sqrt() / 3.0)
    }

    /// The force across a leg at its tip that cracks it in bending \[N\], for a concrete of
    /// tensile strength `f_t` \[Pa\]: the leg as a frustum cantilever from the centre (radius r2)
    /// to the tip (r1, length L), [`crate::physics::concrete::frustum_cantilever_crack_force`].
    pub fn leg_crack_force(&self, f_t: f64) -> f64 {
        crate::physics::concrete::frustum_cantilever_crack_force(
            self.r1,
            self.r2,
            self.leg_length(),
            f_t,
        )
    }

    /// Unit leg axes in the body frame: +z, and three at cos(theta) = -1/3 below.
    pub fn axes() -> [[f64; 3]; 4] {
        let s = 8f64.sqrt() / 3.0;
        let mut a = [[0.0, 0.0, 1.0]; 4];
        for (k, ax) in a.iter_mut().enumerate().skip(1) {
            let phi = (k - 1) as f64 * 2.0 * std::f64::consts::PI / 3.0;
            *ax = [s * phi.cos(), s * phi.sin(), -1.0 / 3.0];
        }
        a
    }

    /// Whether a point (body frame) is inside the union of the four frustums.
    pub fn inside(&self, p: [f64; 3]) -> bool {
        let l = self.leg_length();
        let r2p = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        Self::axes().iter().any(|a| {
            let t = p[0] * a[0] + p[1] * a[1] + p[2] * a[2];
            if !(0.0..=l).contains(&t) {
                return false;
            }
            let r = self.r2 + (self.r1 - self.r2) * t / l;
            r2p - t * t <= r * r
        })
    }

    /// Bounding box of the body frame.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let e = self.leg_length() + self.r2;
        ([-e; 3], [e; 3])
    }

    /// Volume of the four-frustum union [m^3], by a 160^3 midpoint grid (about 0.3 % accurate).
    pub fn volume(&self) -> f64 {
        let (lo, hi) = self.bounds();
        grid_volume(&|p| self.inside(p), lo, hi, 160)
    }

    /// Lattice fill at spacing `d`, or at the spacing giving about `target` particles.
    pub fn geometry(&self, d: Option<f64>, target: usize) -> BodyGeometry {
        self.geometry_with(d, target, Fill::Fcc)
    }

    /// The block filled as `fill` asks (see [`BodyGeometry::fill_with`]).
    pub fn geometry_with(&self, d: Option<f64>, target: usize, fill: Fill) -> BodyGeometry {
        let (lo, hi) = self.bounds();
        let vol = self.volume();
        let inside = |p: [f64; 3]| self.inside(p);
        BodyGeometry::fill_with(&inside, lo, hi, d, target, vol, fill)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_height_is_the_table_h() {
        let t = TetrapodDims::of_type("80t").unwrap();
        let (lo, _) = t.bounds();
        // Lowest point of the standing block, sampled on a fine grid, against h - L.
        let mut zmin = f64::MAX;
        let n = 200;
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = [
                        lo[0] + 2.0 * -lo[0] * i as f64 / n as f64,
                        lo[1] + 2.0 * -lo[1] * j as f64 / n as f64,
                        lo[2] + 2.0 * -lo[2] * k as f64 / n as f64,
                    ];
                    if t.inside(p) {
                        zmin = zmin.min(p[2]);
                    }
                }
            }
        }
        let expect = t.h - t.leg_length();
        assert!((-zmin - expect).abs() < 0.06, "{zmin} vs {expect}");
    }

    #[test]
    fn default_80t_fill_is_about_700_particles() {
        let t = TetrapodDims::of_type("80t").unwrap();
        let g = t.geometry(None, 700);
        let n = g.positions.len();
        assert!((650..=750).contains(&n), "{n}");
        // Geometric mass against the nominal 80 t: DESIGN.md expects about +14 %; the frustum
        // model gives 90.94 t (+13.7 %). Checked independently: the volume as a count of grid
        // points inside the shape (a 160^3 grid over the bounding box) within 0.5 %.
        let m = g.shape_volume * 2300.0;
        assert!((m / 80e3 - 1.137).abs() < 0.001, "{m}");
        let reach = t.leg_length() + t.r2;
        let n_grid = 160;
        let h = 2.0 * reach / n_grid as f64;
        let mut inside = 0usize;
        for i in 0..n_grid {
            for j in 0..n_grid {
                for k in 0..n_grid {
                    let c = |q: usize| -reach + (q as f64 + 0.5) * h;
                    if t.inside([c(i), c(j), c(k)]) {
                        inside += 1;
                    }
                }
            }
        }
        let v_grid = inside as f64 * h * h * h;
        assert!(
            (v_grid / g.shape_volume - 1.0).abs() < 5e-3,
            "grid volume {v_grid} against {}",
            g.shape_volume
        );
    }

    #[test]
    fn the_80t_leg_cracks_where_s_over_d_cubed_peaks() {
        // The frustum cantilever of `physics::concrete::frustum_cantilever_crack_force` on the
        // 80t tetrapod's leg (r1 0.75, r2 1.5, L 3.219670 m): s* = L / 2 = 1.609835 m,
        // d(s*) = 2.25 m, P = 3e6 pi 2.25^3 / (32 s*) = 2,083,950.26 N by hand.
        let t = TetrapodDims::of_type("80t").unwrap();
        let p = t.leg_crack_force(3e6);
        assert!((p / 2_083_950.263_599_094_7 - 1.0).abs() < 1e-12, "{p}");
        // Any other section of that leg is weaker in load: P(s) = f_t pi d(s)^3 / (32 s).
        for s in [0.5, 1.0, 1.5, 1.7, 2.5, 3.2] {
            let d: f64 = 1.5 + 1.5 * s / t.leg_length();
            assert!(3e6 * std::f64::consts::PI * d.powi(3) / (32.0 * s) >= p);
        }
    }
}
