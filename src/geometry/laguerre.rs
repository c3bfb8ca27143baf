//! Radical (Laguerre, power) tessellation of a sphere packing: the faces between neighbouring
//! cells and their areas, the bond areas of a random packing.
//!
//! The Laguerre cell of sphere i is the set of points x whose power |x - x_i|^2 - r_i^2 is below
//! that of every other sphere; the face between i and j lies on the radical plane
//! 2 x.(x_j - x_i) = |x_j - x_i|^2 + r_i^2 - r_j^2 (relative to x_i), which passes through the
//! contact point of two touching spheres whatever their radii. Unlike the Voronoi tessellation of
//! the centres it keeps a large sphere's cell large, so face areas follow the particles' sizes.
//!
//! Each cell is built alone, as Voro++ does (Rycroft 2009): start from a cube around the
//! particle and cut it by the radical plane of each neighbour, nearest plane first, until the
//! next plane lies beyond the cell's farthest vertex. The cube (half-width `bound` times the
//! radius) stands for the body's surface: cells of surface particles end there, and a face
//! that survives from it has no neighbour. The cut is a plain convex-polyhedron clip (each face
//! polygon clipped by the half-space, the cut points closing the new face); cells have some 15
//! faces, so this is fast enough for packings of 1e5 particles.

use super::lattice::pairs_within;
use crate::real::{cross, dot, sub};
use rayon::prelude::*;

/// A convex polyhedron: faces as (neighbour id, vertices in order around the face); ids below
/// zero are the bounding cube's faces.
struct Cell {
    faces: Vec<(i64, Vec<[f64; 3]>)>,
}

/// Area of a planar convex polygon whose vertices are in order around it.
pub fn polygon_area(v: &[[f64; 3]]) -> f64 {
    let mut s = [0.0; 3];
    for k in 1..v.len().saturating_sub(1) {
        let c = cross(sub(v[k], v[0]), sub(v[k + 1], v[0]));
        s = [s[0] + c[0], s[1] + c[1], s[2] + c[2]];
    }
    0.5 * dot(s, s).sqrt()
}

impl Cell {
    /// The cube [-h, h]^3.
    fn cube(h: f64) -> Self {
        let c = |x: f64, y: f64, z: f64| [x * h, y * h, z * h];
        let faces = vec![
            (
                -1,
                vec![
                    c(-1., -1., -1.),
                    c(-1., 1., -1.),
                    c(-1., 1., 1.),
                    c(-1., -1., 1.),
                ],
            ),
            (
                -2,
                vec![
                    c(1., -1., -1.),
                    c(1., -1., 1.),
                    c(1., 1., 1.),
                    c(1., 1., -1.),
                ],
            ),
            (
                -3,
                vec![
                    c(-1., -1., -1.),
                    c(-1., -1., 1.),
                    c(1., -1., 1.),
                    c(1., -1., -1.),
                ],
            ),
            (
                -4,
                vec![
                    c(-1., 1., -1.),
                    c(1., 1., -1.),
                    c(1., 1., 1.),
                    c(-1., 1., 1.),
                ],
            ),
            (
                -5,
                vec![
                    c(-1., -1., -1.),
                    c(1., -1., -1.),
                    c(1., 1., -1.),
                    c(-1., 1., -1.),
                ],
            ),
            (
                -6,
                vec![
                    c(-1., -1., 1.),
                    c(-1., 1., 1.),
                    c(1., 1., 1.),
                    c(1., -1., 1.),
                ],
            ),
        ];
        Cell { faces }
    }

    /// Largest vertex distance from the origin (the particle's centre).
    fn reach(&self) -> f64 {
        self.faces
            .iter()
            .flat_map(|(_, f)| f.iter())
            .map(|v| dot(*v, *v))
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// Keeps the half-space n.x <= c (n a unit vector); the cut face gets the id `id`.
    fn clip(&mut self, n: [f64; 3], c: f64, id: i64) {
        let eps = 1e-12 * c.abs().max(1e-300);
        let mut cut: Vec<[f64; 3]> = Vec::new();
        let mut faces = Vec::with_capacity(self.faces.len() + 1);
        for (fid, poly) in self.faces.drain(..) {
            let s: Vec<f64> = poly.iter().map(|v| dot(n, *v) - c).collect();
            if s.iter().all(|&x| x <= eps) {
                faces.push((fid, poly));
                continue;
            }
            let mut out = Vec::with_capacity(poly.len() + 1);
            for k in 0..poly.len() {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                let (sa, sb) = (s[k], s[(k + 1) % poly.len()]);
                if sa <= eps {
                    out.push(a);
                }
                if (sa <= eps) != (sb <= eps) {
                    let t = sa / (sa - sb);
                    let p = [
                        a[0] + t * (b[0] - a[0]),
                        a[1] + t * (b[1] - a[1]),
                        a[2] + t * (b[2] - a[2]),
                    ];
                    out.push(p);
                    cut.push(p);
                }
            }
            if out.len() >= 3 {
                faces.push((fid, out));
            }
        }
        if cut.len() >= 3 {
            // The new face: the cut points in order of angle about their centroid.
            let m = cut.len() as f64;
            let g = cut.iter().fold([0.0; 3], |s, p| {
                [s[0] + p[0] / m, s[1] + p[1] / m, s[2] + p[2] / m]
            });
            let a = if n[0].abs() < 0.9 {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            let u = cross(n, a);
            let w = cross(n, u);
            let mut keyed: Vec<(f64, [f64; 3])> = cut
                .into_iter()
                .map(|p| {
                    let d = sub(p, g);
                    (dot(d, w).atan2(dot(d, u)), p)
                })
                .collect();
            keyed.sort_by(|x, y| x.0.total_cmp(&y.0));
            faces.push((id, keyed.into_iter().map(|(_, p)| p).collect()));
        }
        self.faces = faces;
    }
}

/// The Laguerre faces of a packing: for every pair (i < j) whose cells share a face, the face's
/// area \[m^2\] (the smaller of the two cells' values, which differ only where a bounding cube cut
/// one of them), sorted by pair. Cells are bounded by a cube of half-width `bound` r_i.
pub fn laguerre_faces(points: &[[f64; 3]], radii: &[f64], bound: f64) -> Vec<(u32, u32, f64)> {
    let r_max = radii.iter().fold(0.0, |a: f64, &b| a.max(b));
    // A plane at distance c cuts a cube of half-width h only if c < sqrt(3) h; c ~ d / 2.
    let cutoff = 2.0 * 3f64.sqrt() * bound * r_max + 2.0 * r_max;
    let pairs = pairs_within(points, cutoff);
    let mut near: Vec<Vec<u32>> = vec![Vec::new(); points.len()];
    for &(i, j) in &pairs {
        near[i as usize].push(j);
        near[j as usize].push(i);
    }
    let per_cell: Vec<Vec<(u32, f64)>> = (0..points.len())
        .into_par_iter()
        .map(|i| {
            let (xi, ri) = (points[i], radii[i]);
            let mut planes: Vec<(f64, [f64; 3], u32)> = near[i]
                .iter()
                .map(|&j| {
                    let dvec = sub(points[j as usize], xi);
                    let d = dot(dvec, dvec).sqrt();
                    let rj = radii[j as usize];
                    let c = (d * d + ri * ri - rj * rj) / (2.0 * d);
                    (c, [dvec[0] / d, dvec[1] / d, dvec[2] / d], j)
                })
                .collect();
            planes.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
            let mut cell = Cell::cube(bound * ri);
            let mut reach = cell.reach();
            for (c, n, j) in planes {
                if c >= reach {
                    break;
                }
                cell.clip(n, c, j as i64);
                reach = cell.reach();
            }
            cell.faces
                .iter()
                .filter(|(id, _)| *id >= 0)
                .map(|(id, f)| (*id as u32, polygon_area(f)))
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for (i, faces) in per_cell.iter().enumerate() {
        for &(j, a) in faces {
            if (j as usize) <= i {
                continue;
            }
            if let Some(&(_, b)) = per_cell[j as usize].iter().find(|(k, _)| *k as usize == i) {
                out.push((i as u32, j, a.min(b)));
            }
        }
    }
    out.sort_by_key(|a| (a.0, a.1));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::lattice::fcc_fill;

    #[test]
    fn a_simple_cubic_lattice_has_square_faces_of_the_spacing() {
        // Equal spheres on a cubic grid of spacing a: every interior cell is the cube of side a,
        // six faces of area a^2 (the radical plane of equal spheres is the bisector).
        let a = 0.1;
        let mut pts = Vec::new();
        for k in 0..5 {
            for j in 0..5 {
                for i in 0..5 {
                    pts.push([i as f64 * a, j as f64 * a, k as f64 * a]);
                }
            }
        }
        let r = vec![0.5 * a; pts.len()];
        let faces = laguerre_faces(&pts, &r, 1.5);
        let centre = 2 + 5 * 2 + 25 * 2;
        let own: Vec<f64> = faces
            .iter()
            .filter(|f| f.0 as usize == centre || f.1 as usize == centre)
            .map(|f| f.2)
            .collect();
        assert_eq!(own.len(), 6);
        for area in own {
            assert!((area / (a * a) - 1.0).abs() < 1e-12, "{area}");
        }
    }

    #[test]
    fn an_fcc_cell_is_the_rhombic_dodecahedron() {
        // FCC of nearest-neighbour distance d: the cell is a rhombic dodecahedron of volume
        // d^3 / sqrt(2), 12 pyramids of height d / 2 on its faces, so each face (a rhombus)
        // has the area A with 12 (d / 2) A / 3 = d^3 / sqrt(2): A = d^2 / (2 sqrt(2)).
        let d = 0.1;
        let inside = |p: [f64; 3]| p.iter().all(|c| c.abs() <= 0.25);
        let pts = fcc_fill(&inside, [-0.3; 3], [0.3; 3], d);
        let r = vec![0.5 * d; pts.len()];
        let faces = laguerre_faces(&pts, &r, 1.5);
        let centre = pts
            .iter()
            .position(|p| p.iter().all(|c| c.abs() < 1e-12))
            .unwrap();
        let own: Vec<f64> = faces
            .iter()
            .filter(|f| f.0 as usize == centre || f.1 as usize == centre)
            .map(|f| f.2)
            .collect();
        assert_eq!(own.len(), 12);
        let face = d * d / (2.0 * 2f64.sqrt());
        for a in &own {
            assert!((a / face - 1.0).abs() < 1e-12, "{a} vs {face}");
        }
    }

    #[test]
    fn the_radical_plane_follows_the_radii() {
        // Two spheres of radii 0.2 and 0.1 at distance 0.3 touch; their face lies at the contact
        // point, 0.2 from the first centre: within cubes of half-width 1.5 r each, the face is
        // the square of the smaller cube's cross-section there (side 2 * 0.15).
        let pts = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]];
        let faces = laguerre_faces(&pts, &[0.2, 0.1], 1.5);
        assert_eq!(faces.len(), 1);
        assert!((faces[0].2 - 0.09).abs() < 1e-12, "{:?}", faces);
    }
}
