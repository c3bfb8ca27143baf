//! The loads' share of ForceParticles: the applied external force per particle, f_ext plus
//! every load at the particle's current position (and, for a flow load, velocity) and the
//! step's time (see `crate::loads`).

use super::super::state::Particles;
use crate::loads::SurfaceLoad;
use crate::real::{add, Real, V3};
use rayon::prelude::*;

/// The time factor of every load at time `t` (once per step, not per particle).
pub fn factors(loads: &[SurfaceLoad], t: f64) -> Vec<f64> {
    loads.iter().map(|l| l.schedule.eval(t)).collect()
}

/// The applied external force on particle `i` at `x` moving at `v` at time `t`: `f_ext` plus
/// every load (a pressure load reads the height, a flow load the position and velocity).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn applied<T: Real>(
    loads: &[SurfaceLoad],
    factors: &[f64],
    i: usize,
    x: V3<T>,
    v: V3<T>,
    t: f64,
    f_ext: V3<T>,
) -> V3<T> {
    let mut s = f_ext;
    for (l, &factor) in loads.iter().zip(factors) {
        let a = l.area[i];
        match &l.flow {
            None => {
                if a > 0.0 {
                    let mag = factor * l.profile.eval(x[2].f64()) * a;
                    s = add(s, l.direction.map(|d| T::c(d * mag)));
                }
            }
            Some(flow) => {
                if a > 0.0 || flow.volume[i] > 0.0 {
                    let f = flow.force(
                        l.direction,
                        factor,
                        a,
                        i,
                        x.map(|c| c.f64()),
                        v.map(|c| c.f64()),
                        l.schedule.local_time(t),
                    );
                    s = add(s, f.map(T::c));
                }
            }
        }
    }
    s
}

/// Sets `p.f_app` to the plain external forces plus the loads at time `t`.
pub fn apply_loads<T: Real>(p: &mut Particles<T>, loads: &[SurfaceLoad], t: f64) {
    let (x, v, f_ext) = (&p.x, &p.v, &p.f_ext);
    let factors = factors(loads, t);
    p.f_app
        .par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, f)| *f = applied(loads, &factors, i, x[i], v[i], t, f_ext[i]));
}
