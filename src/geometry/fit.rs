//! Best-fit rotation of a deformable block: the unit quaternion that best maps the particles'
//! initial offsets (from the initial centre of mass) onto their current offsets, in the
//! mass-weighted least-squares sense (Horn 1987, closed form via the largest eigenvector of a
//! symmetric 4x4 matrix). For a rigid motion it is exact; for a cracked or vibrating block it is
//! the block's mean orientation.

/// The quaternion [w, x, y, z] rotating offsets `a` onto offsets `b` (weights `m`).
#[allow(clippy::needless_range_loop)]
pub fn best_rotation(a: &[[f64; 3]], b: &[[f64; 3]], m: &[f64]) -> [f64; 4] {
    let mut s = [[0.0; 3]; 3];
    for k in 0..a.len() {
        for (r, row) in s.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                *x += m[k] * a[k][r] * b[k][c];
            }
        }
    }
    let (sxx, sxy, sxz) = (s[0][0], s[0][1], s[0][2]);
    let (syx, syy, syz) = (s[1][0], s[1][1], s[1][2]);
    let (szx, szy, szz) = (s[2][0], s[2][1], s[2][2]);
    let mut n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    // Cyclic Jacobi: V accumulates the rotations; the columns of V are the eigenvectors.
    let mut v = [[0.0; 4]; 4];
    for (k, row) in v.iter_mut().enumerate() {
        row[k] = 1.0;
    }
    for _sweep in 0..50 {
        let off: f64 = (0..4)
            .flat_map(|p| (0..4).filter(move |&q| q != p).map(move |q| (p, q)))
            .map(|(p, q)| n[p][q] * n[p][q])
            .sum();
        let scale: f64 = (0..4).map(|p| n[p][p] * n[p][p]).sum::<f64>().max(1e-300);
        if off <= 1e-30 * scale {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if n[p][q] == 0.0 {
                    continue;
                }
                let theta = (n[q][q] - n[p][p]) / (2.0 * n[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s_ = t * c;
                for k in 0..4 {
                    let (nkp, nkq) = (n[k][p], n[k][q]);
                    n[k][p] = c * nkp - s_ * nkq;
                    n[k][q] = s_ * nkp + c * nkq;
                }
                for k in 0..4 {
                    let (npk, nqk) = (n[p][k], n[q][k]);
                    n[p][k] = c * npk - s_ * nqk;
                    n[q][k] = s_ * npk + c * nqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s_ * vq;
                    row[q] = s_ * vp + c * vq;
                }
            }
        }
    }
    let best = (0..4)
        .max_by(|&i, &j| n[i][i].total_cmp(&n[j][j]))
        .expect("four eigenvalues");
    let mut q = [v[0][best], v[1][best], v[2][best], v[3][best]];
    let len = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    // The sign of a quaternion is free: keep w >= 0 so the series is continuous for |angle| < pi.
    let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
    for x in q.iter_mut() {
        *x *= sign / len;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::{mat_vec, rotation_matrix};

    #[test]
    fn recovers_a_known_rotation() {
        let a: Vec<[f64; 3]> = vec![
            [1.0, 0.2, -0.3],
            [-0.5, 1.1, 0.4],
            [0.3, -0.7, 1.2],
            [-0.8, -0.6, -0.9],
        ];
        let m = vec![1.0, 2.0, 1.5, 0.7];
        let (axis, angle) = ([0.3, -0.5, 0.8], 0.9_f64);
        let r = rotation_matrix(axis, angle);
        let b: Vec<[f64; 3]> = a.iter().map(|p| mat_vec(&r, *p)).collect();
        let q = best_rotation(&a, &b, &m);
        let n = (0.09f64 + 0.25 + 0.64).sqrt();
        let want = [
            (angle / 2.0).cos(),
            0.3 / n * (angle / 2.0).sin(),
            -0.5 / n * (angle / 2.0).sin(),
            0.8 / n * (angle / 2.0).sin(),
        ];
        for k in 0..4 {
            assert!((q[k] - want[k]).abs() < 1e-12, "{q:?} vs {want:?}");
        }
        // No rotation: the identity.
        let q = best_rotation(&a, &a, &m);
        assert!((q[0] - 1.0).abs() < 1e-12);
    }
}
