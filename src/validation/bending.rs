//! A notched beam in three-point bending (RILEM TC-50 FMC, the work-of-fracture test): the peak
//! load and the energy dissipated per ligament area, the model's fracture energy measured the
//! way a laboratory measures concrete's.
//!
//! Set-up: a beam of depth h, width b = h / 2 and length 4 h (span S = 3 h), gravity off,
//! filled as the scene asks (random packing by default). The notch, of depth a0 = h / 3 at
//! midspan from the bottom face, is cut as a plane without bonds: every bond crossing x = 0 with
//! both particles below z = -h/2 + a0 is removed (a notch of zero width; its faces still touch
//! through the contact law). Supports: rollers, a row of fixed spheres of diameter 2 d under
//! each support line x = +-S/2, touching the beam through frictionless contacts (supports that
//! held the beam's bottom particles would carry the load as an arch, 10-20 times the bending
//! strength). Load: the top particles within 0.6 d of x = 0, moving down at v0 (and, if asked,
//! faster once past the peak: [`BeamLoading`]). Load P: the rollers' reaction; deflection: the
//! loader's travel. The work of the loader (its force times its speed) until the beam has
//! separated (P back below 1 % of its peak after the peak) or the end deflection, over the
//! ligament b (h - a0), is the work of fracture G_F.

use crate::engine::{advance_uninterrupted, build, Backend, Simulator, Until};
use crate::physics::concrete::Material;

/// What a beam test gives.
#[derive(Clone, Debug)]
pub struct BendingResult {
    /// Particles of the beam.
    pub particles: usize,
    /// Peak load \[N\] and the deflection there \[m\].
    pub peak: (f64, f64),
    /// Work of the load \[J\] until separation (or `t_end`).
    pub work: f64,
    /// Ligament area b (h - a0) \[m^2\].
    pub ligament: f64,
    /// Whether the load fell below 1 % of its peak (the beam separated) before `t_end`.
    pub separated: bool,
    /// Nominal flexural strength of the ligament, 3 P S / (2 b (h - a0)^2) \[Pa\].
    pub nominal_strength: f64,
    /// Bonds by failure bit (tension, compression, shear, broken) at the end.
    pub modes: [usize; 4],
    /// The load-deflection curve (deflection \[m\], load \[N\]), 400 samples over the end
    /// deflection.
    pub curve: Vec<(f64, f64)>,
    /// Area \[m^2\] of the bonds failed or broken once the load has fallen to 95 % of its peak
    /// after it, by where they are: the ligament (within h / 4 of the notch plane, below the top
    /// quarter), under the loader (the same band, top quarter), over the supports (within h / 4
    /// of a support line) and elsewhere. A test that measures the concrete fails in the first.
    pub damage_after_peak: [f64; 4],
    /// Particles of the loader.
    pub loaders: usize,
    /// Deflection \[m\] and load \[N\] at the end of the test.
    pub end: (f64, f64),
    /// The cracks and the energy at the end of the test.
    pub at_end: BeamEnd,
}

/// Where a beam's cracks are at the end of its test and how much of the load's work is still
/// stored: the loader's work splits into this and what the bonds' softening and the dash-pots
/// dissipated, and the crack areas say whether a work of fracture above G_f is a rougher or a
/// second crack or energy that did not go into cracking.
#[derive(Clone, Copy, Debug, Default)]
pub struct BeamEnd {
    /// Area \[m^2\] of the failed or broken bonds by region (as
    /// [`BendingResult::damage_after_peak`]).
    pub failed: [f64; 4],
    /// Area \[m^2\] of the broken bonds by region.
    pub broken: [f64; 4],
    /// The broken bonds of the notch's band (the ligament and loader regions) projected on the
    /// notch plane, sum A |n_x| \[m^2\]: one flat crack through the ligament gives about the
    /// ligament's area; a crack that wanders or branches gives more.
    pub broken_band_projected: f64,
    /// Kinetic energy at the end \[J\].
    pub kinetic: f64,
    /// Elastic energy (bonds and contacts) at the end \[J\].
    pub elastic: f64,
}

impl BendingResult {
    /// Work of fracture per ligament area \[J/m^2\] (RILEM's G_F, without self-weight).
    pub fn work_of_fracture(&self) -> f64 {
        self.work / self.ligament
    }

    /// The load's work less what is still stored at the end (kinetic and elastic), per ligament
    /// area \[J/m^2\]: the energy the beam has dissipated, in its bonds and dash-pots.
    pub fn dissipated_per_ligament(&self) -> f64 {
        (self.work - self.at_end.kinetic - self.at_end.elastic) / self.ligament
    }

    /// The work of fracture with the tail beyond the end of the test added \[J/m^2\], for a beam
    /// that has not separated: far from the peak the load of a notched beam falls as A / u^2
    /// with the deflection u (Elices, Guinea and Planas, Cem. Concr. Res. 22, 1992), so the
    /// tail from the end (u_e, P_e) on is P_e u_e. Zero tail for a separated beam.
    pub fn work_of_fracture_with_tail(&self) -> f64 {
        let tail = if self.separated {
            0.0
        } else {
            self.end.0 * self.end.1.max(0.0)
        };
        (self.work + tail) / self.ligament
    }
}

/// Runs the test on a beam of depth `h` \[m\] of `material`, particles of (mean) diameter `d`,
/// filled with `packing` ("random" or "fcc") from `seed`, loaded at `v0` \[m/s\] until `t_end`.
pub fn notched_beam(
    material: &Material,
    h: f64,
    d: f64,
    packing: &str,
    seed: u64,
    v0: f64,
    t_end: f64,
) -> Result<BendingResult, String> {
    let loading = BeamLoading {
        v0,
        v_post: v0,
        deflection_end: v0 * t_end,
    };
    notched_beam_with(material, h, d, packing, seed, loading)
}

/// How the loader moves.
#[derive(Clone, Copy, Debug)]
pub struct BeamLoading {
    /// Loader speed up to and through the peak \[m/s\].
    pub v0: f64,
    /// Loader speed once the load has fallen below 80 % of its peak after it \[m/s\]. The
    /// softening tail is long (the RILEM work of fracture needs the beam separated) and carries
    /// no inertia worth the name: at 0.02 m/s the beam's kinetic energy is about 1e-3 of the
    /// fracture work, and a bond's strain rate stays far below its own period's.
    pub v_post: f64,
    /// The test ends at this deflection \[m\] (or when the beam has separated).
    pub deflection_end: f64,
}

/// [`notched_beam`] with the loader's speed raised after the peak.
pub fn notched_beam_with(
    material: &Material,
    h: f64,
    d: f64,
    packing: &str,
    seed: u64,
    loading: BeamLoading,
) -> Result<BendingResult, String> {
    notched_beam_on(material, h, d, (packing, seed), loading, Backend::Cpu)
}

/// [`notched_beam_with`] on `backend`, the beam filled as (packing, seed).
pub fn notched_beam_on(
    material: &Material,
    h: f64,
    d: f64,
    (packing, seed): (&str, u64),
    loading: BeamLoading,
    backend: Backend,
) -> Result<BendingResult, String> {
    let BeamLoading {
        v0,
        v_post,
        deflection_end,
    } = loading;
    let (b, l, span, a0) = (0.5 * h, 4.0 * h, 3.0 * h, h / 3.0);
    let text = format!(
        "title = \"notched beam\"\nseed = {seed}\n[resolution]\npacking = \"{packing}\"\n\
         [time]\nend = 1.0\n[effects]\ngravity = false\n[[bodies]]\nname = \"beam\"\n\
         shape = \"plate\"\nsize = [{l}, {b}, {h}]\ndiameter = {d}\nposition = [0.0, 0.0, 0.0]\n"
    );
    // Rollers: the supports must not hold the beam's ends apart (held supports would carry the
    // load by arching, not bending). The contacts are made frictionless for that.
    let material = Material {
        friction: 0.0,
        ..material.clone()
    };
    let mut model = super::specimen_model(&text, &material, "notched beam")?;
    let x: Vec<[f64; 3]> = model.particles.iter().map(|p| p.x).collect();
    let z_notch = -0.5 * h + a0;
    model.bonds.retain(|&(i, j, _)| {
        let (p, q) = (x[i as usize], x[j as usize]);
        !((p[0] < 0.0) != (q[0] < 0.0) && p[2] < z_notch && q[2] < z_notch)
    });
    let z_hi = x.iter().map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max);
    let mut loader = Vec::new();
    // The rollers: a row of fixed spheres of diameter 2 d across the width under each support
    // line, each raised until it touches the beam's lowest particle above it.
    let rows = (b / (2.0 * d)).ceil() as usize;
    let template = model.particles[0];
    let beam = model.particles.clone();
    for x0 in [-0.5 * span, 0.5 * span] {
        for k in 0..rows {
            let y = -0.5 * b + (k as f64 + 0.5) * b / rows as f64;
            let z = beam
                .iter()
                .filter_map(|p| {
                    let rho2 = (p.x[0] - x0).powi(2) + (p.x[1] - y).powi(2);
                    let reach2 = (p.radius + d).powi(2);
                    (rho2 < reach2).then(|| p.x[2] - (reach2 - rho2).sqrt())
                })
                .fold(f64::INFINITY, f64::min);
            model.particles.push(crate::engine::ParticleInit {
                x: [x0, y, z - 1e-9],
                v: [0.0; 3],
                w: [0.0; 3],
                radius: d,
                body: 1,
                fixed: true,
                ..template
            });
        }
    }
    for (i, p) in model.particles.iter_mut().enumerate() {
        if p.fixed {
            continue;
        }
        let near = |x0: f64| (p.x[0] - x0).abs() < 0.6 * d;
        if p.x[2] > z_hi - 0.6 * d && near(0.0) {
            p.fixed = true;
            p.v = [0.0, 0.0, -v0];
            loader.push(i);
        }
    }
    if loader.is_empty() {
        return Err("notched beam: no loading particles; use smaller particles".into());
    }
    let n_beam = model.particles.len() - 2 * rows;
    let mut e = build::<f64>(&model, backend).map_err(|e| e.to_string())?;
    let (mut peak, mut work, mut t_last) = ((0.0_f64, 0.0_f64), 0.0, 0.0);
    let mut separated = false;
    let mut curve = Vec::new();
    let mut next_sample = 0.0;
    let mut touch = None;
    let mut damage_after_peak = None;
    let region = |p: [f64; 3]| {
        if p[0].abs() < 0.25 * h {
            if p[2] < 0.25 * h {
                0
            } else {
                1
            }
        } else if (p[0].abs() - 0.5 * span).abs() < 0.25 * h {
            2
        } else {
            3
        }
    };
    let (mut v, mut deflection, mut p_end) = (v0, 0.0, 0.0);
    // The loader's speed changes between two advances (the observer ends one to ask for it).
    let mut going = deflection < deflection_end;
    while going {
        let mut switch_speed = false;
        let mut probe = |e: &dyn Simulator<f64>| -> bool {
            let t = e.time();
            deflection += v * (t - t_last);
            let st = e.state();
            // The beam pushes the loader up (+z) and the rollers down: the load is the rollers'
            // reaction (free of the beam's inertia before it reaches them); the work is the
            // loader's force times its speed.
            let p_load = -(n_beam..st.force.len())
                .map(|i| st.force[i][2])
                .sum::<f64>();
            let p_loader = loader.iter().map(|&i| st.force[i][2]).sum::<f64>();
            p_end = p_load;
            work += p_loader * v * (t - t_last);
            t_last = t;
            if p_load > 0.0 && touch.is_none() {
                touch = Some(deflection);
            }
            if p_load > peak.0 {
                peak = (p_load, deflection);
            }
            if deflection >= next_sample {
                curve.push((deflection, p_load));
                next_sample += deflection_end / 400.0;
            }
            if damage_after_peak.is_none() && p_load < 0.95 * peak.0 && e.bond_counts().0 > 0 {
                let mut a = [0.0; 4];
                for c in crate::engine::cracks::bond_cracks(&st, &model) {
                    a[region(c.position)] += c.area;
                }
                damage_after_peak = Some(a);
            }
            if v != v_post && p_load < 0.8 * peak.0 && e.bond_counts().0 > 0 {
                v = v_post;
                switch_speed = true;
            }
            if let Some(tc) = touch {
                let (dl, dl_peak) = (deflection - tc, peak.1 - tc);
                // (A bounce at the first touch also drops the load: a separation needs broken bonds.)
                if dl > 3.0 * dl_peak && p_load < 0.01 * peak.0 && e.bond_counts().1 > 0 {
                    separated = true;
                    return false;
                }
            }
            !switch_speed && deflection < deflection_end
        };
        advance_uninterrupted(&mut *e, Until::Observed, Some(&mut probe))
            .map_err(|e| e.to_string())?;
        going = false;
        if switch_speed {
            // The new speed from the next step on, then on as before.
            e.set_velocities(&loader, [0.0, 0.0, -v])
                .map_err(|e| e.to_string())?;
            going = !separated && deflection < deflection_end;
        }
    }
    let ligament = b * (h - a0);
    let modes = e.failure_modes();
    let mut at_end = BeamEnd::default();
    for c in crate::engine::cracks::bond_cracks(&e.state(), &model) {
        let k = region(c.position);
        at_end.failed[k] += c.area;
        if c.broken() {
            at_end.broken[k] += c.area;
            if k <= 1 {
                at_end.broken_band_projected += c.area * c.normal[0].abs();
            }
        }
    }
    let en = e.energy().map_err(|e| e.to_string())?;
    at_end.kinetic = en.kinetic;
    at_end.elastic = en.bond_elastic + en.contact_elastic;
    Ok(BendingResult {
        modes,
        particles: n_beam,
        peak,
        work,
        ligament,
        separated,
        nominal_strength: 3.0 * peak.0 * span / (2.0 * b * (h - a0).powi(2)),
        curve,
        damage_after_peak: damage_after_peak.unwrap_or([0.0; 4]),
        loaders: loader.len(),
        end: (deflection, p_end),
        at_end,
    })
}

/// The peak nominal strength 3 P S / (2 b h_l^2) of a notched beam of ligament depth `h_l` \[m\]
/// over `f_t`, by Olesen's nonlinear hinge model (J. Eng. Mech. 127(3), 2001) with a linear
/// softening of the crack opening w, sigma = f_t (1 - w / w_c), w_c = 2 G_f / f_t: a reference
/// for the lattice beam from the continuum's cohesive crack, independent of any particle.
///
/// The hinge is a band of width s = h_l / 2 (Olesen's choice) of independent layers across the
/// ligament; a layer's strain is elastic up to f_t / E and then adds the opening w / s. For each
/// hinge curvature the axial force is zero (the section's neutral strain found on the branch
/// continuous with the elastic one) and the moment gives P; the peak over the curvatures is
/// returned. Compression stays elastic. The limits: 1 for a brittle material (G_f -> 0: the peak
/// is the first crack), 3 for a plastic one in tension (G_f -> infinity).
pub fn hinge_nominal_strength(young: f64, f_t: f64, g_f: f64, h_l: f64) -> f64 {
    const LAYERS: usize = 800;
    let s = 0.5 * h_l;
    let w_c = 2.0 * g_f / f_t;
    let eps_t = f_t / young;
    // The cracked layer: sigma = f_t (1 - s (eps - sigma / E) / w_c), solved for sigma.
    let soft = 1.0 - f_t * s / (young * w_c);
    let sigma = |eps: f64| {
        if eps <= eps_t {
            young * eps
        } else if soft <= 0.0 {
            0.0
        } else {
            (f_t * (1.0 - s * eps / w_c) / soft).clamp(0.0, f_t)
        }
    };
    let y = |k: usize| h_l * ((k as f64 + 0.5) / LAYERS as f64 - 0.5);
    let dy = h_l / LAYERS as f64;
    let axial =
        |eps0: f64, kappa: f64| (0..LAYERS).map(|k| sigma(eps0 + kappa * y(k))).sum::<f64>() * dy;
    let mut best = 0.0_f64;
    for i in 0..=240 {
        let kappa = 0.1 * eps_t / h_l * 10f64.powf(i as f64 / 60.0);
        // Scan up from all-compression to the first zero of the axial force, then bisect.
        let steps = 200;
        let (mut lo, mut hi) = (-0.5 * kappa * h_l, f64::NAN);
        for j in 1..=steps {
            let e0 = -0.5 * kappa * h_l + kappa * h_l * j as f64 / steps as f64;
            if axial(e0, kappa) > 0.0 {
                hi = e0;
                break;
            }
            lo = e0;
        }
        if hi.is_nan() {
            continue;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if axial(mid, kappa) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let eps0 = 0.5 * (lo + hi);
        let moment = (0..LAYERS)
            .map(|k| sigma(eps0 + kappa * y(k)) * y(k))
            .sum::<f64>()
            * dy;
        best = best.max(6.0 * moment / (h_l * h_l * f_t));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::{hinge_nominal_strength, BendingResult};

    #[test]
    fn the_tail_is_added_only_to_a_beam_that_has_not_separated() {
        // A load falling as A / u^2 from (2 mm, 100 N): the tail integral is 100 * 0.002 J.
        let mut r = BendingResult {
            particles: 1,
            peak: (1e4, 2e-4),
            work: 1.0,
            ligament: 0.5,
            separated: false,
            nominal_strength: 1.0,
            modes: [0; 4],
            curve: Vec::new(),
            damage_after_peak: [0.0; 4],
            loaders: 1,
            end: (2e-3, 100.0),
            at_end: Default::default(),
        };
        assert!((r.work_of_fracture_with_tail() - 1.2 / 0.5).abs() < 1e-12);
        // What is still moving or stored at the end was not dissipated.
        r.at_end.kinetic = 0.25;
        r.at_end.elastic = 0.15;
        assert!((r.dissipated_per_ligament() - 0.6 / 0.5).abs() < 1e-12);
        r.separated = true;
        assert_eq!(r.work_of_fracture_with_tail(), r.work_of_fracture());
    }

    #[test]
    fn the_hinge_model_spans_brittle_to_plastic() {
        // The default concrete (E 25 GPa, f_t 1.905 MPa, G_f 129.3 J/m^2) in the RILEM beam of
        // h 0.4 m (ligament 0.267 m): 1.70 f_t, as a numpy evaluation of the same model gave
        // (1.702 with 2000 layers). The brittle limit within 2 %; more G_f, more strength.
        let (e, f_t, h_l) = (25e9, 1.905e6, 0.4 * 2.0 / 3.0);
        let mid = hinge_nominal_strength(e, f_t, 129.3, h_l);
        assert!((mid - 1.702).abs() < 0.01, "{mid}");
        let brittle = hinge_nominal_strength(e, f_t, 1e-3, h_l);
        assert!((brittle - 1.0).abs() < 0.02, "{brittle}");
        let plastic = hinge_nominal_strength(e, f_t, 1e7, h_l);
        // (Elastic compression needs an unbounded curvature to reach 3: 2.91 at the largest.)
        assert!(plastic > 2.85 && plastic <= 3.0, "{plastic}");
        assert!(hinge_nominal_strength(e, f_t, 64.6, h_l) < mid);
        assert!(hinge_nominal_strength(e, f_t, 258.6, h_l) > mid);
    }
}
