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
//! strength). Load: the top particles within 0.6 d of x = 0, moving down
//! at v0. Load P: the rollers' reaction; deflection: v0 t. The work of the loader (its force
//! times v0) until the beam has separated (P back below 1 % of its peak after the peak) or
//! `t_end`, over the ligament b (h - a0), is the work of fracture G_F.

use crate::engine::{Engine, Simulator};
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
    /// The load-deflection curve (deflection \[m\], load \[N\]), 400 samples over `t_end`.
    pub curve: Vec<(f64, f64)>,
}

impl BendingResult {
    /// Work of fracture per ligament area \[J/m^2\] (RILEM's G_F, without self-weight).
    pub fn work_of_fracture(&self) -> f64 {
        self.work / self.ligament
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
    let mut e = Engine::<f64>::new(&model).map_err(|e| e.to_string())?;
    let (mut peak, mut work, mut t_last) = ((0.0_f64, 0.0_f64), 0.0, 0.0);
    let mut separated = false;
    let mut curve = Vec::new();
    let mut t_sample = 0.0;
    let mut t_contact = None;
    while e.time() < t_end {
        e.step().map_err(|e| e.to_string())?;
        let st = e.state();
        // The beam pushes the loader up (+z) and the rollers down: the load is the rollers'
        // reaction (free of the beam's inertia before it reaches them); the work is the
        // loader's force times its speed.
        let p_load = -(n_beam..st.force.len())
            .map(|i| st.force[i][2])
            .sum::<f64>();
        let p_loader = loader.iter().map(|&i| st.force[i][2]).sum::<f64>();
        let t = e.time();
        work += p_loader * v0 * (t - t_last);
        t_last = t;
        if p_load > 0.0 && t_contact.is_none() {
            t_contact = Some(t);
        }
        if p_load > peak.0 {
            peak = (p_load, v0 * t);
        }
        if t >= t_sample {
            curve.push((v0 * t, p_load));
            t_sample += t_end / 400.0;
        }
        if let Some(tc) = t_contact {
            let (dl, dl_peak) = (v0 * (t - tc), peak.1 - v0 * tc);
            // (A bounce at the first touch also drops the load: a separation needs broken bonds.)
            if dl > 3.0 * dl_peak && p_load < 0.01 * peak.0 && e.bond_counts().1 > 0 {
                separated = true;
                break;
            }
        }
    }
    let ligament = b * (h - a0);
    let modes = e.failure_modes();
    Ok(BendingResult {
        modes,
        particles: n_beam,
        peak,
        work,
        ligament,
        separated,
        nominal_strength: 3.0 * peak.0 * span / (2.0 * b * (h - a0).powi(2)),
        curve,
    })
}
