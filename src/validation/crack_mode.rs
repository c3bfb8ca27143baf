//! Failure mode of a plate from its crack geometry (issue 12, point 8): bending, punching shear,
//! both, diffuse damage, or nothing, from the *broken* bonds (the cracks that opened), their
//! positions, normals and areas. It replaces counting failed bonds (`failure_mode`), which
//! cannot tell a diagonal band from a uniform damage field, since nearly every failed bond
//! carries the shear bit.
//!
//! Defined from the mechanics, tested on synthetic crack patterns (`tests/laws/crack_mode.rs`) and
//! committed before any plate run with the new concrete; not to be changed after.
//!
//! A crack is one broken bond: its contact point in plate coordinates (in-plane offset from the
//! impact point, depth below the loaded face, 0..t), the bond direction (the normal of the crack
//! plane it crossed) and its area. With t the thickness, a the loaded radius (the leg's tip
//! face), d the particle diameter, s the in-plane distance from the impact point, w the depth:
//!
//! - **Cone** region: s <= a + 2 w + d. Punching shear separates a plug along a cone from the
//!   loaded area's perimeter, inclined between the design codes' 26.6 degrees (Eurocode 2's
//!   control perimeter at 2 d_eff) and the vertical. A_cone is the crack area in it.
//! - **Line** bands: for each in-plane direction (1 degree steps), the band of half-width
//!   max(t/2, d) about the line through the impact point, outside the cone region. A flexural
//!   (bending) crack of a one-way slab runs across the span through the load and continues
//!   beyond the cone; a cone does not. A_line is the largest crack area in one band (ties to the
//!   band whose cracks lie closest to its line).
//! - **Bending**: A_line >= 0.3 A (A the total crack area); the band's cracks open from the
//!   tension side: some lie within 1.5 d of the back face, and they span at least half the
//!   thickness in depth, less d/2 (the positions are bond midpoints, within d/2 of the faces);
//!   and they open across the line: the area-weighted mean of (n . m)^2,
//!   m the line's in-plane normal, is at least 0.4 (1/3 for bonds in all directions, as in
//!   diffuse damage; 1/2 for the bonds of an FCC lattice crossing a plane across the span).
//!   A single bond's normal zig-zags about the crack plane's, so only this mean (a component of
//!   the crack tensor) reads the plane.
//! - **Punching shear**: A_cone >= 0.5 A, and the cone's cracks go all round and through: they
//!   reach at least 6 of 8 azimuthal sectors (a sector counts with at least 1/16 of A_cone) and
//!   3 of 4 depth quarters (each with at least 1/16 of A_cone).
//! - Verdict: none when A < 0.1 t b (a tenth of one through-crack across the plate's smaller
//!   in-plane size b); bending and punching when both hold; bending or punching when one holds;
//!   otherwise diffuse when neither region holds half the crack area (damage spread through the
//!   plate), mixed when one does without the shape of its mode.

use serde::Serialize;

/// One broken bond in plate coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crack {
    /// In-plane offset from the impact point \[m\] (two plate axes).
    pub offset: [f64; 2],
    /// Depth below the loaded face \[m\], 0..t.
    pub depth: f64,
    /// Unit bond direction in plate axes (the two in-plane axes, then the plate normal).
    pub normal: [f64; 3],
    /// Bond area \[m^2\].
    pub area: f64,
}

/// The plate geometry the classifier needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateGeometry {
    /// Thickness t \[m\].
    pub thickness: f64,
    /// Smaller in-plane size b \[m\].
    pub width: f64,
    /// Radius a of the loaded area \[m\].
    pub load_radius: f64,
    /// Particle diameter d \[m\].
    pub particle_diameter: f64,
}

/// The failure mode read from the cracks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackMode {
    /// Less crack area than a tenth of one through-crack.
    None,
    /// A flexural crack across the span through the load, open from the back face.
    Bending,
    /// A cone of cracks all round the load, through the thickness.
    PunchingShear,
    /// Both at once.
    BendingAndPunching,
    /// Cracks spread through the plate, in neither region.
    Diffuse,
    /// Concentrated in one region without its mode's shape.
    Mixed,
}

impl std::fmt::Display for CrackMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CrackMode::None => "none",
            CrackMode::Bending => "bending",
            CrackMode::PunchingShear => "punching shear",
            CrackMode::BendingAndPunching => "bending and punching shear",
            CrackMode::Diffuse => "diffuse",
            CrackMode::Mixed => "mixed",
        })
    }
}

/// The verdict with the numbers behind it.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct CrackClassification {
    /// The mode.
    pub mode: CrackMode,
    /// Total crack area A \[m^2\].
    pub area: f64,
    /// Fraction of A in the cone region.
    pub f_cone: f64,
    /// Fraction of A in the best line band outside the cone.
    pub f_line: f64,
    /// Direction of that band [degrees from the first plate axis].
    pub line_angle_deg: f64,
    /// Area-weighted mean of (n . m)^2 over the band's cracks, m the line's in-plane normal.
    pub line_opening: f64,
    /// Azimuthal sectors (of 8) and depth quarters (of 4) the cone's cracks reach.
    pub cone_sectors: usize,
    /// See `cone_sectors`.
    pub cone_quarters: usize,
    /// Whether the band's cracks reach the back face, and the depth range they span \[m\].
    pub line_at_back: bool,
    /// See `line_at_back`.
    pub line_depth_span: f64,
}

fn in_cone(c: &Crack, g: &PlateGeometry) -> bool {
    let s = c.offset[0].hypot(c.offset[1]);
    s <= g.load_radius + 2.0 * c.depth + g.particle_diameter
}

/// Classifies the cracks (see the module documentation).
pub fn classify_cracks(cracks: &[Crack], g: &PlateGeometry) -> CrackClassification {
    let (t, d) = (g.thickness, g.particle_diameter);
    let area: f64 = cracks.iter().map(|c| c.area).fold(0.0, |a, b| a + b);
    let cone: Vec<&Crack> = cracks.iter().filter(|c| in_cone(c, g)).collect();
    let a_cone: f64 = cone.iter().map(|c| c.area).sum();
    // Cone coverage: azimuthal sectors and depth quarters holding at least 1/16 of A_cone.
    let (mut sectors, mut quarters) = ([0.0; 8], [0.0; 4]);
    for c in &cone {
        let phi = c.offset[1]
            .atan2(c.offset[0])
            .rem_euclid(std::f64::consts::TAU);
        sectors[((phi / std::f64::consts::TAU * 8.0) as usize).min(7)] += c.area;
        quarters[((c.depth / t * 4.0).max(0.0) as usize).min(3)] += c.area;
    }
    let covered = |bins: &[f64]| {
        bins.iter()
            .filter(|&&a| a > 0.0 && a >= a_cone / 16.0)
            .count()
    };
    let (cone_sectors, cone_quarters) = (covered(&sectors), covered(&quarters));
    // The best line band outside the cone.
    let half = (0.5 * t).max(d);
    let outside: Vec<&Crack> = cracks.iter().filter(|c| !in_cone(c, g)).collect();
    // Ties (a short or straight crack lies in the bands of a range of directions) go to the
    // direction with the smallest area-weighted distance of its cracks from the line.
    let (mut a_line, mut best_moment, mut best_angle) = (0.0, f64::INFINITY, 0.0);
    for deg in 0..180 {
        let (sin, cos) = (deg as f64).to_radians().sin_cos();
        let (mut a, mut moment) = (0.0, 0.0);
        for c in &outside {
            let dist = (c.offset[1] * cos - c.offset[0] * sin).abs();
            if dist <= half {
                a += c.area;
                moment += c.area * dist;
            }
        }
        let tie = (a - a_line).abs() <= 1e-9 * area;
        if (a > a_line && !tie) || (tie && moment < best_moment) {
            (a_line, best_moment, best_angle) = (a, moment, deg as f64);
        }
    }
    let (sin, cos) = best_angle.to_radians().sin_cos();
    let (mut w_min, mut w_max, mut opening) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for c in outside
        .iter()
        .filter(|c| (c.offset[1] * cos - c.offset[0] * sin).abs() <= half)
    {
        w_min = w_min.min(c.depth);
        w_max = w_max.max(c.depth);
        let across = c.normal[1] * cos - c.normal[0] * sin;
        opening += c.area * across * across;
    }
    let line_opening = if a_line > 0.0 { opening / a_line } else { 0.0 };
    let line_at_back = w_max >= t - 1.5 * d;
    let line_depth_span = if w_max >= w_min { w_max - w_min } else { 0.0 };
    let frac = |a: f64| if area > 0.0 { a / area } else { 0.0 };
    let (f_cone, f_line) = (frac(a_cone), frac(a_line));
    let bending =
        f_line >= 0.3 && line_at_back && line_depth_span >= 0.5 * (t - d) && line_opening >= 0.4;
    let punching = f_cone >= 0.5 && cone_sectors >= 6 && cone_quarters >= 3;
    let mode = if area < 0.1 * t * g.width {
        CrackMode::None
    } else {
        match (bending, punching) {
            (true, true) => CrackMode::BendingAndPunching,
            (true, false) => CrackMode::Bending,
            (false, true) => CrackMode::PunchingShear,
            (false, false) if f_cone < 0.5 && f_line < 0.5 => CrackMode::Diffuse,
            (false, false) => CrackMode::Mixed,
        }
    };
    CrackClassification {
        mode,
        area,
        f_cone,
        f_line,
        line_angle_deg: best_angle,
        line_opening,
        cone_sectors,
        cone_quarters,
        line_at_back,
        line_depth_span,
    }
}
