//! The model concrete's own stiffness and strength: a uniaxial tension test of a lattice bar, and
//! the affine (homogeneous strain) elasticity of the bonded FCC lattice to check it against.
//!
//! The bond law is given material values (E, f_t, ...) through a bond area (see
//! `physics::concrete::Material::bond_params`), but what a block or a plate of the lattice
//! carries is a property of the lattice and its normal and shear springs together; this module
//! measures it.

use super::regression::line_fit;
use crate::engine::Engine;
use crate::scene;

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

/// What a tension test gives.
#[derive(Clone, Copy, Debug)]
pub struct TensionResult {
    /// Particles of the bar.
    pub particles: usize,
    /// Modulus \[Pa\]: the slope of stress against strain, fitted over strains 1e-5 to 5e-5 before
    /// the first bond failed.
    pub modulus: f64,
    /// Stress and strain at the first failed bond (any failure bit), if one failed.
    pub first_failure: Option<(f64, f64)>,
    /// Largest stress \[Pa\] and the strain there.
    pub peak: (f64, f64),
    /// Bonds by failure bit (tension, compression, shear, broken) at the peak.
    pub modes_at_peak: [usize; 4],
}

/// Pulls a bar of the default concrete, `size` \[m\] along x, of particles `d` \[m\] with the lattice
/// turned by `lattice_angle_deg` about z, by its end layers (particles within 0.6 d of either end,
/// kinematic, `v0` [m/s] each way) until `t_end` \[s\]. Stress: the force on one grip over the bar's
/// cross-section. Strain: the slope of the x displacement against x of the particles at least
/// 2 d from the grips.
pub fn tension_test(
    size: [f64; 3],
    d: f64,
    lattice_angle_deg: f64,
    v0: f64,
    t_end: f64,
) -> Result<TensionResult, String> {
    let text = format!(
        "title = \"tension bar\"\n[time]\nend = 1.0\n[effects]\ngravity = false\n[[bodies]]\n\
         name = \"bar\"\nshape = \"plate\"\nsize = [{}, {}, {}]\ndiameter = {d}\n\
         position = [0.0, 0.0, 0.0]\nlattice_angle_deg = {lattice_angle_deg}\n",
        size[0], size[1], size[2]
    );
    let s = scene::parse(&text, "tension bar").map_err(|e| e.to_string())?;
    let mut model = scene::build(&s, "tension bar")
        .map_err(|e| e.to_string())?
        .model;
    let xs: Vec<f64> = model.particles.iter().map(|p| p.x[0]).collect();
    let (x_lo, x_hi) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let mut right = Vec::new();
    for (i, p) in model.particles.iter_mut().enumerate() {
        if p.x[0] < x_lo + 0.6 * d {
            p.fixed = true;
            p.v = [-v0, 0.0, 0.0];
        } else if p.x[0] > x_hi - 0.6 * d {
            p.fixed = true;
            p.v = [v0, 0.0, 0.0];
            right.push(i);
        }
    }
    let gauge: Vec<usize> = (0..xs.len())
        .filter(|&i| xs[i] > x_lo + 2.0 * d && xs[i] < x_hi - 2.0 * d)
        .collect();
    let area = size[1] * size[2];
    let mut e = Engine::<f64>::new(&model).map_err(|e| e.to_string())?;
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let (mut peak, mut modes_at_peak) = ((0.0, 0.0), [0usize; 4]);
    let mut first_failure = None;
    let mut t_next = 0.0;
    while e.time() < t_end {
        e.step().map_err(|e| e.to_string())?;
        if e.time() < t_next {
            continue;
        }
        t_next += 2e-5;
        let st = e.state();
        // The bar pulls the right grip back: the grip's force is minus the bar's tension.
        let stress = -right.iter().map(|&i| st.force[i][0]).sum::<f64>() / area;
        let strain = line_fit(gauge.iter().map(|&i| (xs[i], st.x[i][0] - xs[i]))).1;
        let modes = e.failure_modes();
        if first_failure.is_none() && modes.iter().take(3).any(|&k| k > 0) {
            first_failure = Some((stress, strain));
        }
        // The modulus from the loading before any bond failed (after it, the bar unloads).
        if first_failure.is_none() {
            samples.push((strain, stress));
        }
        if stress > peak.0 {
            peak = (stress, strain);
            modes_at_peak = modes;
        }
    }
    // Least-squares slope of stress on strain over the elastic window.
    let window: Vec<&(f64, f64)> = samples
        .iter()
        .filter(|(eps, _)| (1e-5..=5e-5).contains(eps))
        .collect();
    if window.len() < 5 {
        return Err(format!(
            "tension test: only {} samples between strains 1e-5 and 5e-5; pull longer",
            window.len()
        ));
    }
    Ok(TensionResult {
        particles: model.particles.len(),
        modulus: line_fit(window.into_iter().copied()).1,
        first_failure,
        peak,
        modes_at_peak,
    })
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
    }
}
