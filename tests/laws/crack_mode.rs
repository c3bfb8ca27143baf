//! The crack-geometry failure-mode classifier (`validation::crack_mode`) on synthetic crack
//! patterns in the plate of the paper's case (2 x 2 x 0.2 m, FCC lattice of 0.05 m particles,
//! bond area 0.537 d^2, loaded radius 0.1 m at the centre): each must read as what it is. The
//! cracks are the lattice's own bonds that cross a surface, so their normals zig-zag as a
//! lattice crack's do.
use breakwater::validation::crack_mode::{classify_cracks, Crack, CrackMode, PlateGeometry};

const D: f64 = 0.05;
const T: f64 = 0.2;
const HALF: f64 = 1.0;

const GEOMETRY: PlateGeometry = PlateGeometry {
    thickness: T,
    width: 2.0 * HALF,
    load_radius: 0.1,
    particle_diameter: D,
};

/// Every bond of an FCC lattice (nearest neighbours d apart) filling the plate: its two ends in
/// plate coordinates (x, y in the plane, the impact point at 0; z the depth below the loaded face).
fn lattice_bonds() -> Vec<([f64; 3], [f64; 3])> {
    let a = D * 2f64.sqrt();
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let mut pts = vec![];
    let n = |l: f64| (l / a).ceil() as i64;
    for i in -n(HALF)..=n(HALF) {
        for j in -n(HALF)..=n(HALF) {
            for k in 0..=n(T) {
                for b in basis {
                    let p = [
                        (i as f64 + b[0]) * a + 0.013,
                        (j as f64 + b[1]) * a + 0.007,
                        (k as f64 + b[2]) * a + 0.5 * D,
                    ];
                    if p[0].abs() <= HALF && p[1].abs() <= HALF && p[2] <= T - 0.5 * D + 1e-9 {
                        pts.push(p);
                    }
                }
            }
        }
    }
    let dirs = [
        [1.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
        [0.0, 1.0, 1.0],
        [0.0, 1.0, -1.0],
    ];
    let key = |p: [f64; 3]| {
        (
            (p[0] / a * 2.0).round() as i64,
            (p[1] / a * 2.0).round() as i64,
            (p[2] / a * 2.0).round() as i64,
        )
    };
    let set: std::collections::HashMap<_, [f64; 3]> = pts.iter().map(|&p| (key(p), p)).collect();
    let mut bonds = vec![];
    for &p in &pts {
        for dir in dirs {
            let q = [
                p[0] + dir[0] * a / 2.0,
                p[1] + dir[1] * a / 2.0,
                p[2] + dir[2] * a / 2.0,
            ];
            if let Some(&q) = set.get(&key(q)) {
                bonds.push((p, q));
            }
        }
    }
    bonds
}

fn crack(p: [f64; 3], q: [f64; 3]) -> Crack {
    let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    Crack {
        offset: [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])],
        depth: 0.5 * (p[2] + q[2]),
        normal: [d[0] / l, d[1] / l, d[2] / l],
        area: 0.5369 * D * D,
    }
}

/// The bonds whose ends lie on opposite sides of a surface given by its signed function.
fn crossing(
    bonds: &[([f64; 3], [f64; 3])],
    side: impl Fn([f64; 3]) -> f64,
    keep: impl Fn([f64; 3]) -> bool,
) -> Vec<Crack> {
    bonds
        .iter()
        .filter(|(p, q)| side(*p) * side(*q) < 0.0)
        .map(|&(p, q)| crack(p, q))
        .filter(|c| keep([c.offset[0], c.offset[1], c.depth]))
        .collect()
}

/// A midspan bending crack: the vertical plane across the span (x = 0) through the load, open
/// from the back face to 0.3 t below the front.
fn bending(bonds: &[([f64; 3], [f64; 3])]) -> Vec<Crack> {
    crossing(bonds, |p| p[0], |m| m[2] >= 0.3 * T)
}

/// A punching cone from the loaded perimeter at 35 degrees to the plate through the thickness.
fn punching(bonds: &[([f64; 3], [f64; 3])]) -> Vec<Crack> {
    let cot = 1.0 / 35f64.to_radians().tan();
    crossing(bonds, |p| p[0].hypot(p[1]) - (0.1 + cot * p[2]), |_| true)
}

#[test]
fn synthetic_patterns_read_right() {
    let bonds = lattice_bonds();
    assert!(bonds.len() > 30_000, "{}", bonds.len());
    let read = |cracks: &[Crack], what: &str| {
        let c = classify_cracks(cracks, &GEOMETRY);
        eprintln!("{what}: {} cracks, {c:?}", cracks.len());
        c
    };
    // Nothing, and a handful of cracks at the load: none.
    assert_eq!(read(&[], "nothing").mode, CrackMode::None);
    let few: Vec<Crack> = punching(&bonds).into_iter().take(10).collect();
    assert_eq!(read(&few, "a few").mode, CrackMode::None);
    // The midspan bending crack.
    let b = read(&bending(&bonds), "bending");
    assert_eq!(b.mode, CrackMode::Bending);
    assert!((b.line_angle_deg - 90.0).abs() <= 2.0, "{b:?}");
    // The same plane cracked only on the loaded half (the compression side): not bending.
    let front = crossing(&bonds, |p| p[0], |m| m[2] <= 0.5 * T);
    let f = read(&front, "front-half crack");
    assert!(!f.line_at_back && f.mode != CrackMode::Bending, "{f:?}");
    // The punching cone.
    assert_eq!(
        read(&punching(&bonds), "punching").mode,
        CrackMode::PunchingShear
    );
    // Uniform damage: one bond in five, anywhere (a fixed linear congruential sequence).
    let mut state = 12345u64;
    let uniform: Vec<Crack> = bonds
        .iter()
        .filter(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33).is_multiple_of(5)
        })
        .map(|&(p, q)| crack(p, q))
        .collect();
    assert_eq!(read(&uniform, "uniform").mode, CrackMode::Diffuse);
    // Scabbing: a plane parallel to the back face under the load is neither mode.
    let scab = crossing(&bonds, |p| p[2] - 0.15, |m| m[0].hypot(m[1]) < 0.5);
    assert_eq!(read(&scab, "scabbing").mode, CrackMode::Mixed);
    // A bending crack turned by 30 degrees in the plane still reads as bending, along 120.
    let (s, c) = 30f64.to_radians().sin_cos();
    let turned = crossing(&bonds, |p| c * p[0] + s * p[1], |m| m[2] >= 0.3 * T);
    let t = read(&turned, "turned bending");
    assert_eq!(t.mode, CrackMode::Bending);
    assert!((t.line_angle_deg - 120.0).abs() <= 2.0, "{t:?}");
}
