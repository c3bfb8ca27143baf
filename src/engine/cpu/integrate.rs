//! MoveParticles: leapfrog kick-drift. v_{n+1/2} = v_{n-1/2} + a_n (dt_{n-1} + dt_n)/2,
//! x_{n+1} = x_n + v_{n+1/2} dt_n; the same for angular velocity (spheres need no orientation).
//! Fixed particles are kinematic: they move with their prescribed velocity, whatever the forces.
//! Members of rigid clumps are left to the clump's step (`rigid.rs`).

use super::super::state::{Clumps, Particles, NO_CLUMP};
use super::SUM_CHUNK;
use crate::real::{add, cross, dot, scale, sub, Real, V3};
use rayon::prelude::*;

/// What MoveParticles reports.
#[derive(Clone, Copy, Debug, Default)]
pub struct Moved<T> {
    /// Largest squared displacement since the neighbour list was built.
    pub max_disp2: T,
    /// Largest squared speed v_{n+1/2} of a free particle.
    pub max_speed2: f64,
    /// First particle with a non-finite position or velocity.
    pub non_finite: Option<usize>,
    /// Largest (|v_{n+1/2}| / r)^2 of a free particle and that particle (the step's
    /// displacement in radii is its root times dt, for `guard::step_too_long`).
    pub max_rate2: (f64, usize),
    /// Kinetic energy at t_n as (1/2) m v_{n-1/2} . v_{n+1/2} (when asked for).
    pub kinetic_sync: f64,
    /// Work of the applied external forces (plain forces and loads) over this step, f_app . v_{n+1/2} dt.
    pub external_work: f64,
}

#[derive(Clone, Copy)]
struct Partial {
    disp2: f64,
    speed2: f64,
    rate2: (f64, usize),
    bad: usize,
    ke: f64,
    work: f64,
}

/// The MoveParticles stage. `x_ref` are the positions at the last neighbour build (empty when
/// the model has no contacts).
pub fn move_particles<T: Real>(
    p: &mut Particles<T>,
    x_ref: &[V3<T>],
    kick: T,
    dt: T,
    want_energy: bool,
    external: bool,
) -> Moved<T> {
    let (force, torque, inv_mass, inv_inertia, mass, radius, f_app, clump) = (
        &p.force,
        &p.torque,
        &p.inv_mass,
        &p.inv_inertia,
        &p.mass,
        &p.radius,
        &p.f_app,
        &p.clump,
    );
    let parts: Vec<Partial> =
        p.x.par_chunks_mut(SUM_CHUNK)
            .zip(p.v.par_chunks_mut(SUM_CHUNK))
            .zip(p.w.par_chunks_mut(SUM_CHUNK))
            .enumerate()
            .map(|(c, ((xs, vs), ws))| {
                let mut acc = Partial {
                    disp2: 0.0,
                    speed2: 0.0,
                    rate2: (0.0, 0),
                    bad: usize::MAX,
                    ke: 0.0,
                    work: 0.0,
                };
                for k in 0..xs.len() {
                    let i = c * SUM_CHUNK + k;
                    if clump[i] != NO_CLUMP {
                        // A rigid clump's member: the clump's step (`rigid::move_clumps`)
                        // places it and counts its motion, kinetic energy and work once.
                        continue;
                    }
                    let im = inv_mass[i];
                    if im == T::zero() {
                        // Fixed (kinematic) particle: moves with its prescribed velocity.
                        xs[k] = add(xs[k], scale(vs[k], dt));
                        if !x_ref.is_empty() {
                            let d = sub(xs[k], x_ref[i]);
                            acc.disp2 = acc.disp2.max(dot(d, d).f64());
                        }
                        continue;
                    }
                    let v_old = vs[k];
                    let w_old = ws[k];
                    let v_new = add(v_old, scale(force[i], im * kick));
                    let w_new = add(w_old, scale(torque[i], inv_inertia[i] * kick));
                    let x_new = add(xs[k], scale(v_new, dt));
                    if !(x_new
                        .iter()
                        .chain(&v_new)
                        .chain(&w_new)
                        .all(|c| c.is_finite()))
                        && acc.bad == usize::MAX
                    {
                        acc.bad = i;
                    }
                    let s2 = dot(v_new, v_new).f64();
                    acc.speed2 = acc.speed2.max(s2);
                    let rate2 = s2 / (radius[i] * radius[i]).f64();
                    if rate2 > acc.rate2.0 {
                        acc.rate2 = (rate2, i);
                    }
                    if want_energy {
                        let inertia = T::c(0.4) * mass[i] * radius[i] * radius[i];
                        acc.ke +=
                            0.5 * (mass[i] * dot(v_old, v_new) + inertia * dot(w_old, w_new)).f64();
                    }
                    if external {
                        acc.work += (dot(f_app[i], v_new) * dt).f64();
                    }
                    if !x_ref.is_empty() {
                        let d = sub(x_new, x_ref[i]);
                        acc.disp2 = acc.disp2.max(dot(d, d).f64());
                    }
                    xs[k] = x_new;
                    vs[k] = v_new;
                    ws[k] = w_new;
                }
                acc
            })
            .collect();
    let mut m = Moved {
        max_disp2: T::zero(),
        max_speed2: 0.0,
        non_finite: None,
        max_rate2: (0.0, 0),
        kinetic_sync: 0.0,
        external_work: 0.0,
    };
    let mut disp2 = 0.0f64;
    for q in &parts {
        disp2 = disp2.max(q.disp2);
        m.max_speed2 = m.max_speed2.max(q.speed2);
        if q.rate2.0 > m.max_rate2.0 {
            m.max_rate2 = q.rate2;
        }
        if q.bad != usize::MAX && m.non_finite.is_none() {
            m.non_finite = Some(q.bad);
        }
        m.kinetic_sync += q.ke;
        m.external_work += q.work;
    }
    m.max_disp2 = T::c(disp2);
    m
}

/// Kinetic energy from the current half-step velocities (for progress reports).
pub fn kinetic_energy<T: Real>(p: &Particles<T>, c: &Clumps<T>) -> f64 {
    let mut ke = 0.0;
    for i in 0..p.len() {
        if p.inv_mass[i] == T::zero() || p.clump[i] != NO_CLUMP {
            continue;
        }
        let inertia = 0.4 * (p.mass[i] * p.radius[i] * p.radius[i]).f64();
        ke += 0.5 * p.mass[i].f64() * dot(p.v[i], p.v[i]).f64()
            + 0.5 * inertia * dot(p.w[i], p.w[i]).f64();
    }
    for k in (0..c.len()).filter(|&k| c.is_rigid(k)) {
        ke += 0.5 * (c.mass[k] * dot(c.v[k], c.v[k]) + dot(c.l[k], c.w[k])).f64();
    }
    ke
}

/// Linear and angular momentum (about the origin, spin included), summed in f64 in index order.
pub fn momentum<T: Real>(p: &Particles<T>, c: &Clumps<T>) -> ([f64; 3], [f64; 3]) {
    let mut lin = [0.0; 3];
    let mut ang = [0.0; 3];
    let f = |a: V3<T>| [a[0].f64(), a[1].f64(), a[2].f64()];
    for i in 0..p.len() {
        if p.inv_mass[i] == T::zero() || p.clump[i] != NO_CLUMP {
            continue;
        }
        let m = p.mass[i].f64();
        let (x, v, w) = (f(p.x[i]), f(p.v[i]), f(p.w[i]));
        let inertia = 0.4 * m * p.radius[i].f64() * p.radius[i].f64();
        let l = cross(x, scale(v, m));
        for k in 0..3 {
            lin[k] += m * v[k];
            ang[k] += l[k] + inertia * w[k];
        }
    }
    for k in (0..c.len()).filter(|&k| c.is_rigid(k)) {
        let m = c.mass[k].f64();
        let (x, v, l_own) = (f(c.x[k]), f(c.v[k]), f(c.l[k]));
        let l = cross(x, scale(v, m));
        for a in 0..3 {
            lin[a] += m * v[a];
            ang[a] += l[a] + l_own[a];
        }
    }
    (lin, ang)
}
