//! Elasticity of the bonded FCC lattice that every body is built of: what a solid of bonds with
//! normal stiffness k_n and shear stiffness k_s carries, so that the bond law can be given the
//! stiffness that makes the lattice the concrete it is meant to be.

/// Cubic elastic constants (C11, C12, C44) \[Pa\] of an FCC lattice of nearest-neighbour distance
/// `d` with bonds of normal stiffness `k_n` and shear stiffness `k_s` \[N/m\], under homogeneous
/// strain (exact for a Bravais lattice with pair forces: every particle is a centre of symmetry,
/// so it neither moves off the affine field nor turns). Each bond carries
/// f = k_n (n.eps.n) L n + k_s L (eps n - (n.eps.n) n), and sigma = (1/2V) sum_bonds f (x) L n
/// over a particle's 12 bonds with V = d^3 / sqrt 2 per particle.
pub fn fcc_affine_constants(d: f64, k_n: f64, k_s: f64) -> (f64, f64, f64) {
    // The 12 bond directions: (+-1, +-1, 0) / sqrt 2 and permutations.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let mut dirs = Vec::new();
    for a in [-s, s] {
        for b in [-s, s] {
            dirs.push([a, b, 0.0]);
            dirs.push([a, 0.0, b]);
            dirs.push([0.0, a, b]);
        }
    }
    let v = d * d * d / std::f64::consts::SQRT_2;
    // sigma_ij for a strain eps: (L^2 / 2V) sum [k_n (n.eps.n) n_i n_j + k_s ((eps n)_i n_j -
    // (n.eps.n) n_i n_j)], L = d.
    let sigma = |eps: [[f64; 3]; 3], i: usize, j: usize| {
        let mut acc = 0.0;
        for n in &dirs {
            let en: Vec<f64> = (0..3)
                .map(|r| (0..3).map(|c| eps[r][c] * n[c]).sum())
                .collect();
            let nen: f64 = (0..3).map(|r| n[r] * en[r]).sum();
            let sym = 0.5 * (en[i] * n[j] + en[j] * n[i]);
            acc += k_n * nen * n[i] * n[j] + k_s * (sym - nen * n[i] * n[j]);
        }
        acc * d * d / (2.0 * v)
    };
    let mut e11 = [[0.0; 3]; 3];
    e11[0][0] = 1.0;
    let mut e12 = [[0.0; 3]; 3];
    e12[0][1] = 0.5;
    e12[1][0] = 0.5;
    // A shear strain gamma = 2 eps_01 = 1 gives sigma_01 = C44.
    (sigma(e11, 0, 0), sigma(e11, 1, 1), sigma(e12, 0, 1))
}

/// Young's modulus of a cubic crystal along a cube axis \[100\]: (C11 - C12)(C11 + 2 C12) /
/// (C11 + C12).
pub fn young_100(c11: f64, c12: f64) -> f64 {
    (c11 - c12) * (c11 + 2.0 * c12) / (c11 + c12)
}

/// Young's modulus of a cubic crystal along a face diagonal \[110\]:
/// 1/E = S11 - (S11 - S12 - S44/2) / 2 with the compliances S of (C11, C12, C44).
pub fn young_110(c11: f64, c12: f64, c44: f64) -> f64 {
    let det = (c11 - c12) * (c11 + 2.0 * c12);
    let (s11, s12, s44) = ((c11 + c12) / det, -c12 / det, 1.0 / c44);
    1.0 / (s11 - 0.5 * (s11 - s12 - 0.5 * s44))
}

/// Poisson's ratio of a cubic crystal for a pull along \[100\]: C12 / (C11 + C12).
pub fn poisson_100(c11: f64, c12: f64) -> f64 {
    c12 / (c11 + c12)
}

/// The lattice's Young's modulus along a cube axis over the bonds' modulus E, for bonds of area
/// d^2 with k_n = E d^2 / d and k_s = k_n / (2 (1 + nu)) (eq 2's ratio): a pure number that
/// depends only on nu (1.863 for nu = 0.2; 4 / (3 sqrt 2) = 0.943 without shear springs).
pub fn young_100_per_bond_modulus(nu: f64) -> f64 {
    // Any d and E: the ratio is scale-free.
    let (d, e) = (1.0, 1.0);
    let k_n = e * d * d / d;
    let (c11, c12, _) = fcc_affine_constants(d, k_n, k_n / (2.0 * (1.0 + nu)));
    young_100(c11, c12) / e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn central_springs_give_the_textbook_fcc_constants() {
        // Nearest-neighbour central springs k on FCC of cube side a: C11 = 2k/a, C12 = C44 = k/a.
        let (d, k) = (0.05, 1e9);
        let a = std::f64::consts::SQRT_2 * d;
        let (c11, c12, c44) = fcc_affine_constants(d, k, 0.0);
        assert!((c11 / (2.0 * k / a) - 1.0).abs() < 1e-12, "{c11}");
        assert!((c12 / (k / a) - 1.0).abs() < 1e-12, "{c12}");
        assert!((c44 / (k / a) - 1.0).abs() < 1e-12, "{c44}");
        // The Cauchy relation C12 = C44 of central forces; E_100 = 4/(3 sqrt 2) k/d.
        let e = young_100(c11, c12);
        assert!((e / (4.0 / (3.0 * std::f64::consts::SQRT_2) * k / d) - 1.0).abs() < 1e-12);
        // Isotropic check of the [110] formula: C44 = (C11 - C12)/2 makes E the same both ways.
        let (c11, c12) = (3.0, 1.0);
        assert!((young_110(c11, c12, 1.0) / young_100(c11, c12) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn shear_springs_add_to_the_central_force_constants() {
        // By hand for one bond direction set: with k_s, C11 = (2 k_n + 2 k_s)/a,
        // C12 = (k_n - k_s)/a, C44 = (k_n + k_s)/a  (sum over the 12 <110> bonds).
        let (d, k_n, k_s) = (0.05, 1e9, 4e8);
        let a = std::f64::consts::SQRT_2 * d;
        let (c11, c12, c44) = fcc_affine_constants(d, k_n, k_s);
        assert!(
            (c11 / ((2.0 * k_n + 2.0 * k_s) / a) - 1.0).abs() < 1e-12,
            "{c11}"
        );
        assert!((c12 / ((k_n - k_s) / a) - 1.0).abs() < 1e-12, "{c12}");
        assert!((c44 / ((k_n + k_s) / a) - 1.0).abs() < 1e-12, "{c44}");
        assert!((young_100_per_bond_modulus(0.2) - 1.863).abs() < 5e-4);
    }
}
