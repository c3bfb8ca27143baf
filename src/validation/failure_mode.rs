//! Failure-mode classifier for a plate hit by a block (the paper's section 4(2), Fig. 8):
//! bending or punching shear, from where the plate's bonds failed.
//!
//! Defined from the mechanics before the plate runs were looked at, and kept:
//!
//! - Coordinates: for each failed bond of the plate (any failure bit of eqs 5-13; the
//!   reinforcement never fails), its midpoint in the initial configuration, as depth `w` below
//!   the loaded (front) face, 0..t, and in-plane distance `s` from the impact point (the block's
//!   centre projected onto the front face along the plate normal).
//! - Punching shear separates a plug under the load along a cone through the thickness. The
//!   design codes' cone (e.g. ACI 318, Eurocode 2 take the critical section at about one
//!   effective depth from the loaded area) spreads at about 45 degrees: the cone region is
//!   `s <= a + w + d_p`, with `a` the radius of the loaded area (the leg's tip face) and `d_p`
//!   one particle diameter (the resolution of a failure's position).
//! - Bending opens cracks on the tension side, the back half (`w > t/2`), away from the load,
//!   along yield lines through the centre (a one-way slab: one line across the span).
//! - `f_cone` is the fraction of failed bonds in the cone, `f_bending` the fraction in the back
//!   half outside the cone, and `line_fraction` the fraction of those back-half failures within a
//!   band of half-width t about the straight in-plane line through the impact point that holds
//!   the most of them (searched over directions in 1 degree steps; ties go to the line closest to the points).
//! - Mode: fewer failed bonds than 0.5 % of the plate's bonds: none. Else punching shear if
//!   `f_cone >= 1/2`; bending if `f_bending >= 1/2` and `line_fraction >= 1/2` (the back-half
//!   failures lie along a line, not scattered); otherwise mixed.

use serde::Serialize;

/// One failed bond in plate coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FailurePoint {
    /// Depth below the front (loaded) face \[m\], 0..t.
    pub depth: f64,
    /// In-plane offset from the impact point \[m\] (two plate axes).
    pub offset: [f64; 2],
}

/// The plate and load geometry the classifier needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlateLoad {
    /// Plate thickness t \[m\].
    pub thickness: f64,
    /// Radius of the loaded area a \[m\] (the tip face of the leg that hits).
    pub load_radius: f64,
    /// Particle diameter of the plate \[m\].
    pub particle_diameter: f64,
    /// Number of bonds in the plate that can fail.
    pub plate_bonds: usize,
}

/// The failure mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureMode {
    /// (Almost) nothing failed.
    None,
    /// Cracks on the back face along a line through the centre.
    Bending,
    /// Failures concentrated in the cone under the load.
    PunchingShear,
    /// Neither criterion holds.
    Mixed,
}

impl std::fmt::Display for FailureMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FailureMode::None => "none",
            FailureMode::Bending => "bending",
            FailureMode::PunchingShear => "punching shear",
            FailureMode::Mixed => "mixed",
        })
    }
}

/// The classifier's verdict with the numbers behind it.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Classification {
    /// The mode.
    pub mode: FailureMode,
    /// Failed bonds in the plate.
    pub failed: usize,
    /// Fraction of them in the punching cone.
    pub f_cone: f64,
    /// Fraction of them in the back half outside the cone.
    pub f_bending: f64,
    /// Fraction of the back-half failures outside the cone along the best line through the
    /// impact point.
    pub line_fraction: f64,
    /// Direction of that line in the plate's plane [degrees from the first plate axis].
    pub line_angle_deg: f64,
    /// Fraction of the failed bonds in the back half (w > t/2), in the cone or not: the tension
    /// side of a plate bending under the load. A diagnostic; the verdict does not use it.
    pub f_back_half: f64,
}

/// Whether a failure lies in the punching cone `s <= a + w + d_p`.
pub fn in_cone(p: &FailurePoint, load: &PlateLoad) -> bool {
    let s = (p.offset[0] * p.offset[0] + p.offset[1] * p.offset[1]).sqrt();
    s <= load.load_radius + p.depth + load.particle_diameter
}

/// Classifies the failures (see the module documentation for the definition).
pub fn classify(points: &[FailurePoint], load: &PlateLoad) -> Classification {
    let n = points.len();
    let cone = points.iter().filter(|p| in_cone(p, load)).count();
    let back: Vec<&FailurePoint> = points
        .iter()
        .filter(|p| !in_cone(p, load) && p.depth > 0.5 * load.thickness)
        .collect();
    // Ties (a short crack lies within the band of a range of directions) go to the direction
    // with the smallest summed distance of the points on it.
    let (mut best, mut best_sum, mut best_angle) = (0usize, f64::INFINITY, 0.0);
    for deg in 0..180 {
        let (sin, cos) = (deg as f64).to_radians().sin_cos();
        let (mut on, mut sum) = (0usize, 0.0);
        for p in &back {
            // Distance from the line through the impact point along (cos, sin).
            let dist = (p.offset[1] * cos - p.offset[0] * sin).abs();
            if dist <= load.thickness {
                on += 1;
                sum += dist;
            }
        }
        if on > best || (on == best && sum < best_sum) {
            (best, best_sum, best_angle) = (on, sum, deg as f64);
        }
    }
    let frac = |k: usize, of: usize| if of == 0 { 0.0 } else { k as f64 / of as f64 };
    let (f_cone, f_bending) = (frac(cone, n), frac(back.len(), n));
    let back_half = points
        .iter()
        .filter(|p| p.depth > 0.5 * load.thickness)
        .count();
    let line_fraction = frac(best, back.len());
    let mode = if (n as f64) < 0.005 * load.plate_bonds as f64 {
        FailureMode::None
    } else if f_cone >= 0.5 {
        FailureMode::PunchingShear
    } else if f_bending >= 0.5 && line_fraction >= 0.5 {
        FailureMode::Bending
    } else {
        FailureMode::Mixed
    };
    Classification {
        mode,
        failed: n,
        f_cone,
        f_bending,
        line_fraction,
        line_angle_deg: best_angle,
        f_back_half: frac(back_half, n),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOAD: PlateLoad = PlateLoad {
        thickness: 0.2,
        load_radius: 0.3,
        particle_diameter: 0.05,
        plate_bonds: 1000,
    };

    fn pt(depth: f64, x: f64, y: f64) -> FailurePoint {
        FailurePoint {
            depth,
            offset: [x, y],
        }
    }

    #[test]
    fn cone_widens_with_depth() {
        assert!(in_cone(&pt(0.0, 0.34, 0.0), &LOAD));
        assert!(!in_cone(&pt(0.0, 0.36, 0.0), &LOAD));
        assert!(in_cone(&pt(0.2, 0.0, 0.54), &LOAD));
        assert!(!in_cone(&pt(0.2, 0.0, 0.56), &LOAD));
    }

    #[test]
    fn a_plug_is_punching_a_crack_line_is_bending() {
        // A plug: failures on the cone's surface through the thickness.
        let plug: Vec<_> = (0..100)
            .map(|k| {
                let (w, th) = (0.2 * (k % 10) as f64 / 9.0, k as f64);
                let r = 0.3 + w;
                pt(w, r * th.cos(), r * th.sin())
            })
            .collect();
        assert_eq!(classify(&plug, &LOAD).mode, FailureMode::PunchingShear);
        // A vertical crack on the back face through the centre, away from the cone.
        let crack: Vec<_> = (0..100)
            .map(|k| pt(0.18, 0.02 * (k % 3) as f64, 0.6 + 0.004 * k as f64))
            .collect();
        let c = classify(&crack, &LOAD);
        assert_eq!(c.mode, FailureMode::Bending);
        assert!(
            (c.line_angle_deg - 90.0).abs() <= 3.0,
            "{}",
            c.line_angle_deg
        );
        // The same count scattered over the back face is not a line.
        let scattered: Vec<_> = (0..100)
            .map(|k| {
                let th = k as f64 * 2.39996; // golden angle
                pt(0.18, 0.9 * th.cos(), 0.9 * th.sin())
            })
            .collect();
        assert_eq!(classify(&scattered, &LOAD).mode, FailureMode::Mixed);
        // Too few failures: none.
        assert_eq!(classify(&crack[..4], &LOAD).mode, FailureMode::None);
    }

    /// What the classifier can see on the plate of the cases (2 m span, t = 0.2 m, a = 0.29 m,
    /// d_p = 0.05 m): the cone's trace on the back face has a radius of 0.54 m, more than half
    /// the half-span, so a one-way slab's midspan crack is half inside it.
    #[test]
    fn a_midspan_crack_on_the_case_plate_is_half_in_the_cone() {
        let load = PlateLoad {
            thickness: 0.2,
            load_radius: 0.29,
            particle_diameter: 0.05,
            plate_bonds: 10_000,
        };
        // Failures evenly along the vertical midline over the full height (y = -1..1), at
        // depths from `w0` to the back face.
        let crack = |w0: f64| -> Vec<FailurePoint> {
            let mut v = Vec::new();
            for i in 0..=40 {
                for j in 0..=200 {
                    let w = w0 + (0.2 - w0) * i as f64 / 40.0;
                    v.push(pt(w, 0.0, -1.0 + 0.01 * j as f64));
                }
            }
            v
        };
        // In the back half only (a crack up to the neutral axis): bending, only just.
        let back = classify(&crack(0.1001), &load);
        assert_eq!(back.mode, FailureMode::Bending);
        assert_eq!(back.f_back_half, 1.0);
        assert!((back.f_cone - 0.49).abs() < 0.01, "{}", back.f_cone);
        assert!((back.line_angle_deg - 90.0).abs() < 0.5);
        // Through the whole thickness: 44 % in the cone, 25 % in the back half outside it: mixed.
        let through = classify(&crack(0.0), &load);
        assert_eq!(through.mode, FailureMode::Mixed);
        assert!((through.f_cone - 0.44).abs() < 0.01, "{}", through.f_cone);
        assert!(
            (through.f_bending - 0.25).abs() < 0.01,
            "{}",
            through.f_bending
        );
    }
}
