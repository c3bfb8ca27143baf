//! MoveParticles for clumps: each rigid body sums its members' forces and torques (in member
//! order, so the result does not depend on threads), takes a leapfrog step of its centre of mass
//! and angular momentum, turns its orientation by the half-step angular velocity, and places its
//! members.
//!
//! Rotation: L_{n+1/2} = L_{n-1/2} + T_n kick; omega_{n+1/2} = R I_b^-1 R^T L_{n+1/2} evaluated
//! with R at mid-step (one predictor turn from R_n); q_{n+1} = exp(omega dt) q_n. The angular
//! momentum update is exact for torque-free motion, so L is conserved to rounding.

use super::super::state::{Clumps, Particles};
use crate::real::{
    add, cross, dot, m3_vec, m3t_vec, quat_from_rotation_vector, quat_matrix, quat_mul,
    quat_normalize, scale, sub, Quat, Real, M3, V3,
};
use rayon::prelude::*;

/// What the clump update reports (like [`super::integrate::Moved`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct ClumpsMoved {
    /// Largest squared member displacement since the neighbour build.
    pub max_disp2: f64,
    /// Largest squared member speed.
    pub max_speed2: f64,
    /// A clump whose state became non-finite (its first particle).
    pub non_finite: Option<usize>,
    /// Largest (|v| / r)^2 of a member and that member (see `integrate::Moved::max_rate2`).
    pub max_rate2: (f64, usize),
    /// Kinetic energy at t_n, (1/2) M v_- . v_+ + (1/2) L_- . omega_+.
    pub kinetic_sync: f64,
    /// External work over the step.
    pub external_work: f64,
}

fn omega<T: Real>(r: &M3<T>, inv_i: &M3<T>, l: V3<T>) -> V3<T> {
    m3_vec(r, m3_vec(inv_i, m3t_vec(r, l)))
}

/// The clump part of MoveParticles.
pub fn move_clumps<T: Real>(
    p: &mut Particles<T>,
    c: &mut Clumps<T>,
    x_ref: &[V3<T>],
    kick: T,
    dt: T,
    want_energy: bool,
) -> ClumpsMoved {
    if c.is_empty() {
        return ClumpsMoved::default();
    }
    // Per clump: sum forces and torques, integrate. Clumps are few and large: parallel over
    // clumps, sequential over members.
    let (force, torque, f_app) = (&p.force, &p.torque, &p.f_app);
    let x_old: &[V3<T>] = &p.x;
    let stepped: Vec<Stepped<T>> = (0..c.len())
        .into_par_iter()
        .map(|k| {
            if !c.is_rigid(k) {
                // Turned deformable: its particles move on their own.
                return Stepped {
                    x: c.x[k],
                    v: c.v[k],
                    q: c.q[k],
                    l: c.l[k],
                    w: c.w[k],
                    kinetic: 0.0,
                };
            }
            let first = c.first[k] as usize;
            let end = first + c.count[k] as usize;
            let xc = c.x[k];
            let mut f = [T::zero(); 3];
            let mut t = [T::zero(); 3];
            for i in first..end {
                f = add(f, force[i]);
                t = add(t, add(cross(sub(x_old[i], xc), force[i]), torque[i]));
            }
            let (v_old, l_old) = (c.v[k], c.l[k]);
            let v = add(v_old, scale(f, kick / c.mass[k]));
            let l = add(l_old, scale(t, kick));
            let w_pred = omega(&quat_matrix(c.q[k]), &c.inv_inertia[k], l);
            let q_mid = quat_normalize(quat_mul(
                quat_from_rotation_vector(scale(w_pred, T::c(0.5) * dt)),
                c.q[k],
            ));
            let w = omega(&quat_matrix(q_mid), &c.inv_inertia[k], l);
            let q = quat_normalize(quat_mul(quat_from_rotation_vector(scale(w, dt)), c.q[k]));
            let kinetic = if want_energy {
                0.5 * (c.mass[k] * dot(v_old, v) + dot(l_old, w)).f64()
            } else {
                0.0
            };
            Stepped {
                x: add(xc, scale(v, dt)),
                v,
                q,
                l,
                w,
                kinetic,
            }
        })
        .collect();
    let mut out = ClumpsMoved::default();
    for (k, st) in stepped.into_iter().enumerate() {
        let finite =
            st.x.iter()
                .chain(&st.v)
                .chain(&st.l)
                .chain(&st.q)
                .all(|a| a.is_finite());
        c.x[k] = st.x;
        c.v[k] = st.v;
        c.q[k] = st.q;
        c.l[k] = st.l;
        c.w[k] = st.w;
        out.kinetic_sync += st.kinetic;
        if !finite && out.non_finite.is_none() {
            out.non_finite = Some(c.first[k] as usize);
        }
    }
    // Place the members: x = X + R r_b, v = V + omega x (R r_b), w = omega.
    let clump_of = &p.clump;
    let (cx, cv, cw) = (&c.x, &c.v, &c.w);
    let rot: Vec<M3<T>> = c.q.iter().map(|q| quat_matrix(*q)).collect();
    let r_body = &c.r_body;
    let radius = &p.radius;
    let parts: Vec<(f64, f64, f64, f64)> =
        p.x.par_iter_mut()
            .zip(p.v.par_iter_mut())
            .zip(p.w.par_iter_mut())
            .enumerate()
            .with_min_len(512)
            .map(|(i, ((x, v), w))| {
                let k = clump_of[i];
                if k == super::super::state::NO_CLUMP {
                    return (0.0, 0.0, 0.0, 0.0);
                }
                let k = k as usize;
                let arm = m3_vec(&rot[k], r_body[i]);
                *x = add(cx[k], arm);
                *v = add(cv[k], cross(cw[k], arm));
                *w = cw[k];
                let work = (dot(f_app[i], *v) * dt).f64();
                let disp2 = if x_ref.is_empty() {
                    0.0
                } else {
                    let d = sub(*x, x_ref[i]);
                    dot(d, d).f64()
                };
                let s2 = dot(*v, *v).f64();
                (disp2, work, s2, s2 / (radius[i] * radius[i]).f64())
            })
            .collect();
    for (i, (d2, wk, s2, rate2)) in parts.into_iter().enumerate() {
        out.max_disp2 = out.max_disp2.max(d2);
        out.max_speed2 = out.max_speed2.max(s2);
        if rate2 > out.max_rate2.0 {
            out.max_rate2 = (rate2, i);
        }
        out.external_work += wk;
    }
    out
}

/// One clump after its step.
struct Stepped<T> {
    x: V3<T>,
    v: V3<T>,
    q: Quat<T>,
    l: V3<T>,
    w: V3<T>,
    kinetic: f64,
}
