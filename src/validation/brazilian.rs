//! The Brazilian (splitting) test: a disc of concrete compressed across a diameter between two
//! narrow loading strips splits along that diameter at the load P with the splitting tensile
//! strength f_ct,sp = 2 P / (pi D L) (the elastic stress across the loaded diameter is a nearly
//! uniform tension of that size). fib Model Code 2010 (5.1.5.1) relates it to the uniaxial
//! tensile strength by f_ctm = alpha_sp f_ct,sp with alpha_sp = 1.0 (the CEB-FIP Model Code 1990
//! took 0.9), so the model's f_ct,sp should lie between f_t and f_t / 0.9.
//!
//! Set-up: a cylinder of diameter D and length L (`shape = "cylinder"`), its axis along z,
//! gravity off, loaded along x: the loading strips are the particles within D / 24 + d / 2 of
//! the x axis in y (a strip of about D / 12, as ASTM C496's bearing strips) and within 0.6 d of
//! the disc's extreme x, moving towards each other at v0 each. P: the force the disc pushes back
//! on one strip. Ends when P falls below 1 % of its peak after the peak (split) or at `t_end`.

use crate::engine::{advance_uninterrupted, build, Backend, Simulator, Until};
use crate::physics::bond::status;
use crate::physics::concrete::Material;

/// What a splitting test gives.
#[derive(Clone, Copy, Debug)]
pub struct SplittingResult {
    /// Particles of the disc.
    pub particles: usize,
    /// Peak load \[N\].
    pub peak_load: f64,
    /// When the peak was reached \[s\].
    pub peak_time: f64,
    /// Splitting tensile strength 2 P / (pi D L) \[Pa\].
    pub splitting_strength: f64,
    /// Whether the load fell below 1 % of its peak before `t_end`.
    pub split: bool,
    /// Bonds failed (any bit) at the end, of all bonds.
    pub failed_fraction: f64,
    /// The load \[N\] when a bond in the disc's centre (midpoint within D / 6 of the axis)
    /// first failed in tension: where the elastic solution puts the crack's start, at
    /// P = pi D L f_t / 2. `None` if none did.
    pub centre_crack_load: Option<f64>,
    /// The load \[N\] when a bond near a strip (midpoint within D / 6 of a loaded end) first
    /// failed (any bit): the crushing under the strips. `None` if none did.
    pub strip_failure_load: Option<f64>,
}

/// The strip width b / D of the standard-like test: with the particle diameter the strips add
/// (b / 2 + d / 2 each side of the axis), it gives strips about 0.18 D wide at D = 0.15 m and
/// d = 0.015 m, near ASTM C496's 25 mm on a 150 mm cylinder.
pub const ASTM_STRIP: f64 = 1.0 / 12.0;

/// Runs the test on a disc of diameter `diameter` and length `length` \[m\] of `material`,
/// particles of (mean) diameter `d` packed as `packing` ("random" or "fcc") from `seed`, the
/// strips moving at `v0` \[m/s\] each, until `t_end` \[s\], with strips of relative width
/// `strip` = b / D (the particles within b / 2 + d / 2 of the load axis; [`ASTM_STRIP`] for the
/// standard test). The splitting strength of concrete depends on b / D and on D / l_ch (Rocco,
/// Guinea, Planas and Elices 1999): it tends to f_t for narrow strips (b / D below 0.04) at
/// any practical size.
#[allow(clippy::too_many_arguments)]
pub fn splitting_test(
    material: &Material,
    diameter: f64,
    length: f64,
    d: f64,
    packing: &str,
    seed: u64,
    v0: f64,
    t_end: f64,
    strip: f64,
) -> Result<SplittingResult, String> {
    splitting_test_on(
        material,
        (diameter, length, d),
        (packing, seed),
        (v0, t_end, strip),
        Backend::Cpu,
    )
}

/// [`splitting_test`] on `backend`: the disc's (diameter, length, particle diameter), its
/// (packing, seed), the strips' (speed, end time, relative width).
pub fn splitting_test_on(
    material: &Material,
    (diameter, length, d): (f64, f64, f64),
    (packing, seed): (&str, u64),
    (v0, t_end, strip): (f64, f64, f64),
    backend: Backend,
) -> Result<SplittingResult, String> {
    if !(0.0..1.0).contains(&strip) {
        return Err(format!(
            "splitting test: the strip's relative width b / D must lie in [0, 1), got {strip}"
        ));
    }
    let text = format!(
        "title = \"splitting test\"\nseed = {seed}\n[resolution]\npacking = \"{packing}\"\n\
         [time]\nend = 1.0\n[effects]\ngravity = false\n[[bodies]]\nname = \"disc\"\n\
         shape = \"cylinder\"\nsize = [{diameter}, {diameter}, {length}]\ndiameter = {d}\n\
         position = [0.0, 0.0, 0.0]\n"
    );
    let mut model = super::specimen_model(&text, material, "splitting test")?;
    let half_strip = 0.5 * strip * diameter + 0.5 * d;
    let in_strip = |x: [f64; 3]| x[1].abs() < half_strip;
    let (x_lo, x_hi) = model
        .particles
        .iter()
        .filter(|p| in_strip(p.x))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.x[0]), b.max(p.x[0]))
        });
    let mut right = Vec::new();
    for (i, p) in model.particles.iter_mut().enumerate() {
        if !in_strip(p.x) {
            continue;
        }
        if p.x[0] > x_hi - 0.6 * d {
            p.fixed = true;
            p.v = [-v0, 0.0, 0.0];
            right.push(i);
        } else if p.x[0] < x_lo + 0.6 * d {
            p.fixed = true;
            p.v = [v0, 0.0, 0.0];
        }
    }
    if right.is_empty() {
        return Err("splitting test: no loading particles; use smaller particles".into());
    }
    let mut e = build::<f64>(&model, backend).map_err(|e| e.to_string())?;
    // Bonds by where their midpoint lies: the centre, near a strip (the other ones are watched
    // for nothing).
    let (centre, near_strip): (Vec<usize>, Vec<usize>) = {
        let mid = |k: usize| {
            let (i, j) = (model.bonds[k].0 as usize, model.bonds[k].1 as usize);
            let (a, b) = (model.particles[i].x, model.particles[j].x);
            [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
        };
        let r = diameter / 6.0;
        let c = (0..model.bonds.len())
            .filter(|&k| {
                let m = mid(k);
                m[0].hypot(m[1]) < r
            })
            .collect();
        let s = (0..model.bonds.len())
            .filter(|&k| {
                let m = mid(k);
                (m[0] - x_hi).hypot(m[1]) < r || (m[0] - x_lo).hypot(m[1]) < r
            })
            .collect();
        (c, s)
    };
    let (mut centre_crack_load, mut strip_failure_load) = (None, None);
    let (mut peak, mut t_peak) = (0.0_f64, 0.0);
    let mut split = false;
    let mut probe = |e: &dyn Simulator<f64>| -> bool {
        let st = e.state();
        // The disc pushes the right strip towards +x.
        let p_load = right.iter().map(|&i| st.force[i][0]).sum::<f64>();
        if centre_crack_load.is_none() || strip_failure_load.is_none() {
            let bits = |k: &usize| st.bond_state[*k].status;
            if centre_crack_load.is_none()
                && centre.iter().any(|k| bits(k) & status::FAILED_TENSION != 0)
            {
                centre_crack_load = Some(p_load);
            }
            if strip_failure_load.is_none()
                && near_strip.iter().any(|k| bits(k) & status::FAILED != 0)
            {
                strip_failure_load = Some(p_load);
            }
        }
        if p_load > peak {
            peak = p_load;
            t_peak = e.time();
        }
        if peak > 0.0 && e.time() > 2.0 * t_peak && p_load < 0.01 * peak {
            split = true;
            return false;
        }
        e.time() < t_end
    };
    if e.time() < t_end {
        advance_uninterrupted(&mut *e, Until::Observed, Some(&mut probe))
            .map_err(|e| e.to_string())?;
    }
    let (failed, _) = e.bond_counts();
    Ok(SplittingResult {
        particles: model.particles.len(),
        peak_load: peak,
        peak_time: t_peak,
        splitting_strength: 2.0 * peak / (std::f64::consts::PI * diameter * length),
        split,
        failed_fraction: failed as f64 / model.bonds.len().max(1) as f64,
        centre_crack_load,
        strip_failure_load,
    })
}
