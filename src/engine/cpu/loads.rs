//! The loads' share of ForceParticles: the applied external force per particle, f_ext plus
//! every load at the particle's current height and the step's time (see `crate::loads`).

use super::super::state::Particles;
use crate::loads::SurfaceLoad;
use crate::real::{add, Real};
use rayon::prelude::*;

/// Sets `p.f_app` to the plain external forces plus the loads at time `t`.
pub fn apply_loads<T: Real>(p: &mut Particles<T>, loads: &[SurfaceLoad], t: f64) {
    let (x, f_ext) = (&p.x, &p.f_ext);
    // The time factors once per step, not per particle.
    let factors: Vec<f64> = loads.iter().map(|l| l.schedule.eval(t)).collect();
    p.f_app
        .par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, f)| {
            let mut s = f_ext[i];
            for (l, &factor) in loads.iter().zip(&factors) {
                let a = l.area[i];
                if a > 0.0 {
                    let mag = factor * l.profile.eval(x[i][2].f64()) * a;
                    s = add(s, l.direction.map(|d| T::c(d * mag)));
                }
            }
            *f = s;
        });
}
