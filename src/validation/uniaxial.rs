//! The model concrete's own stiffness and strength: a uniaxial tension or compression test of a
//! lattice bar, to check against the affine elasticity of the bonded FCC lattice
//! (`physics::lattice`) and the strengths the concrete was given.
//!
//! The bond law is given material values (E, f_t, ...) through a bond area and two strength
//! factors (see `physics::concrete::Material::bond_params`), but what a block or a plate of the
//! lattice carries is a property of the lattice and its normal and shear springs together; this
//! module measures it.

use super::regression::line_fit;
use crate::engine::{advance_uninterrupted, build, Backend, Simulator, Until};
use crate::physics::concrete::Material;

/// What a uniaxial test gives. Stresses and strains are signed, positive in tension.
#[derive(Clone, Copy, Debug)]
pub struct UniaxialResult {
    /// Particles of the bar.
    pub particles: usize,
    /// Modulus \[Pa\]: the slope of stress against strain, fitted over strain magnitudes 1e-5 to
    /// 5e-5 before the first bond failed.
    pub modulus: f64,
    /// Stress and strain at the first failed bond (any failure bit), if one failed.
    pub first_failure: Option<(f64, f64)>,
    /// The stress of largest magnitude \[Pa\] and the strain there.
    pub peak: (f64, f64),
    /// Bonds by failure bit (tension, compression, shear, broken) at the peak.
    pub modes_at_peak: [usize; 4],
    /// Work done by the grips over the whole test per unit section area \[J/m^2\]: once a pulled
    /// bar has separated (`final_stress` near zero) it is the fracture energy G_f of the crack
    /// (of each crack, if there is one; the stored elastic energy is released by then).
    pub work_per_area: f64,
    /// Stress \[Pa\] at the end of the test.
    pub final_stress: f64,
    /// Elastic energy the bar held at its peak (bonds and contacts) per section area \[J/m^2\].
    /// Once the crack snaps, the kinematic grips cannot take it back: it goes into vibration and
    /// the dash-pots, where a quasi-static test (a stable machine) would return it.
    pub elastic_at_peak_per_area: f64,
}

impl UniaxialResult {
    /// The fracture energy of the crack(s) of a separated tension bar \[J/m^2\]: the grips' work
    /// per section area less the elastic energy held at the peak (the work-of-fracture a
    /// quasi-static test would measure).
    pub fn fracture_energy(&self) -> f64 {
        self.work_per_area - self.elastic_at_peak_per_area
    }
}

/// Pulls (`v0` > 0) or pushes (`v0` < 0) a bar of `material`, `size` \[m\] along x, of
/// particles `d` \[m\] with the lattice turned by `lattice_angle_deg` about z, by its end layers
/// (particles within 0.6 d of either end, kinematic, moving at |`v0`| \[m/s\] each way) until
/// `t_end` \[s\]. Stress: the force on one grip over the bar's cross-section. Strain: the slope of
/// the x displacement against x of the particles at least 2 d from the grips. The grips hold
/// their particles' lateral positions, as a test machine's platens do.
pub fn uniaxial_test(
    material: &Material,
    size: [f64; 3],
    d: f64,
    lattice_angle_deg: f64,
    v0: f64,
    t_end: f64,
) -> Result<UniaxialResult, String> {
    uniaxial_test_with(
        material,
        size,
        d,
        Bar::Lattice(lattice_angle_deg),
        v0,
        t_end,
    )
}

/// What a test bar is filled with.
#[derive(Clone, Copy, Debug)]
pub enum Bar {
    /// The FCC lattice turned by this angle about z \[degrees\].
    Lattice(f64),
    /// A random packing (`resolution.packing = "random"`) from `seed`, generated with the bar's
    /// long side along the packing's axis `axis` (0, 1, 2) and turned so that it lies along x:
    /// the same generator loaded along each of its axes.
    Random {
        /// The packing's axis the bar is loaded along.
        axis: usize,
        /// Seed.
        seed: u64,
    },
}

/// [`uniaxial_test`] of a bar filled as `bar` says (`d` is the mean diameter of a random packing).
pub fn uniaxial_test_with(
    material: &Material,
    size: [f64; 3],
    d: f64,
    bar: Bar,
    v0: f64,
    t_end: f64,
) -> Result<UniaxialResult, String> {
    uniaxial_test_on(material, size, d, bar, v0, t_end, Backend::Cpu)
}

/// [`uniaxial_test_with`] on `backend` (the calibration runs on the GPU as on the CPU).
pub fn uniaxial_test_on(
    material: &Material,
    size: [f64; 3],
    d: f64,
    bar: Bar,
    v0: f64,
    t_end: f64,
    backend: Backend,
) -> Result<UniaxialResult, String> {
    let (angle, packing, axis) = match bar {
        Bar::Lattice(a) => (a, String::new(), 0),
        Bar::Random { axis, seed } => (
            0.0,
            format!("seed = {seed}\n[resolution]\npacking = \"random\"\n"),
            axis,
        ),
    };
    // The body's size with the bar's long side along `axis` (x -> axis, cyclically).
    let mut placed = [0.0; 3];
    for k in 0..3 {
        placed[(k + axis) % 3] = size[k];
    }
    let text = format!(
        "title = \"tension bar\"\n{packing}[time]\nend = 1.0\n[effects]\ngravity = false\n[[bodies]]\n\
         name = \"bar\"\nshape = \"plate\"\nsize = [{}, {}, {}]\ndiameter = {d}\n\
         position = [0.0, 0.0, 0.0]\nlattice_angle_deg = {angle}\n",
        placed[0], placed[1], placed[2]
    );
    let mut model = super::specimen_model(&text, material, "tension bar")?;
    // Turn the bar back so that its long side lies along x.
    for p in &mut model.particles {
        let x = p.x;
        p.x = [x[axis], x[(axis + 1) % 3], x[(axis + 2) % 3]];
    }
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
    let mut e = build::<f64>(&model, backend).map_err(|e| e.to_string())?;
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let (mut peak, mut modes_at_peak) = ((0.0_f64, 0.0_f64), [0usize; 4]);
    let mut elastic_at_peak = 0.0;
    let mut first_failure = None;
    let mut t_next = 0.0;
    let (mut work, mut final_stress, mut t_last) = (0.0, 0.0, 0.0);
    let sample = 2e-5;
    let mut failure = None;
    // A sample every `sample` seconds of the steps DetermineDt chooses, to the first step at or
    // past t_end.
    let mut probe = |e: &dyn Simulator<f64>| -> bool {
        if e.time() < t_next {
            return e.time() < t_end;
        }
        t_next += sample;
        let st = e.state();
        // The bar pulls the right grip back: the grip's force is minus the bar's tension.
        let stress = -right.iter().map(|&i| st.force[i][0]).sum::<f64>() / area;
        // The grips move apart (or together) at 2 |v0|: work = force x elongation.
        work += stress * area * 2.0 * v0 * (e.time() - t_last);
        t_last = e.time();
        final_stress = stress;
        let strain = line_fit(gauge.iter().map(|&i| (xs[i], st.x[i][0] - xs[i]))).1;
        let modes = e.failure_modes();
        if first_failure.is_none() && modes.iter().take(3).any(|&k| k > 0) {
            first_failure = Some((stress, strain));
        }
        // The modulus from the loading before any bond failed (after it, the bar unloads).
        if first_failure.is_none() {
            samples.push((strain, stress));
        }
        if stress.abs() > peak.0.abs() {
            peak = (stress, strain);
            modes_at_peak = modes;
            match e.energy() {
                Ok(en) => elastic_at_peak = en.bond_elastic + en.contact_elastic,
                Err(err) => {
                    failure = Some(err.to_string());
                    return false;
                }
            }
        }
        e.time() < t_end
    };
    if e.time() < t_end {
        advance_uninterrupted(&mut *e, Until::Observed, Some(&mut probe))
            .map_err(|e| e.to_string())?;
    }
    if let Some(err) = failure {
        return Err(err);
    }
    // Least-squares slope of stress on strain over the elastic window.
    let window: Vec<&(f64, f64)> = samples
        .iter()
        .filter(|(eps, _)| (1e-5..=5e-5).contains(&eps.abs()))
        .collect();
    if window.len() < 5 {
        return Err(format!(
            "uniaxial test: only {} samples between strains 1e-5 and 5e-5; run longer",
            window.len()
        ));
    }
    Ok(UniaxialResult {
        particles: model.particles.len(),
        modulus: line_fit(window.into_iter().copied()).1,
        first_failure,
        peak,
        modes_at_peak,
        work_per_area: work / area,
        final_stress,
        elastic_at_peak_per_area: elastic_at_peak / area,
    })
}
