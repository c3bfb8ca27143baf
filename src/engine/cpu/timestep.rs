//! DetermineDt: the time step from the elastic stability limit and the tensile-displacement
//! accuracy limit (DESIGN.md section 2).
//!
//! Elastic limit: dt_e = safety * min_i sqrt(m_i / K_i), K_i the sum of the particle's spring
//! stiffnesses (normal + shear of intact bonds at their tangent maximum, eq 5 at q_n = 0, and
//! the tangent stiffness of its contacts). By Gershgorin's bound the highest lattice frequency is
//! below sqrt(2 K_i / m_i), and leapfrog is stable for omega dt < 2, so safety < sqrt(2) is
//! stable; damping lowers the limit by sqrt(1 + zeta^2) - zeta, applied to each spring's share.
//! Tensile limit: dt_t = fraction * min over intact bonds of q_t / |v_rel|, v_rel the relative
//! velocity of the two particles' material points at the bond's contact point (translation and
//! spin; zero for a rigid motion of the pair).
//!
//! Contact limit: dt_c = fraction * t_c, t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5) the duration of
//! a Hertz impact at closing speed v = 2 v_max, with the lightest effective mass, the smallest
//! radius and the stiffest law (the elastic limit alone would let a heavy clump or a fast
//! particle cross a contact whose stiffness is still near zero in one step).
//!
//! Both minima are reduced inside ForceParticles (which visits every bond and particle anyway),
//! from the positions x_n and velocities v_{n-1/2} of this step; DetermineDt combines them and
//! runs before MoveParticles, which takes the step it chose.

use super::super::model::{BondMode, DtControl};
use super::super::{DtLimit, Engine};
use super::forces::ForceReport;
use crate::real::Real;

/// The DetermineDt stage: this step's dt, what limits it, and whether a fixed dt exceeds the
/// elastic limit now.
pub fn determine_dt<T: Real>(e: &Engine<T>, r: &ForceReport) -> (f64, DtLimit, bool) {
    let elastic = r.min_mass_per_stiffness.sqrt();
    match e.dt_control {
        DtControl::Fixed(dt) => (dt, DtLimit::Fixed, dt > elastic),
        DtControl::Adaptive {
            elastic_safety,
            tensile_fraction,
            contact_fraction,
            dt_max,
        } => {
            let mut best = (dt_max, DtLimit::Maximum);
            if r.contact_possible && e.v_max > 0.0 && e.hertz_time.is_finite() {
                let dt_c = contact_fraction * e.hertz_time * (2.0 * e.v_max).powf(-0.2);
                if dt_c < best.0 {
                    best = (dt_c, DtLimit::Contact);
                }
            }
            let dt_e = elastic_safety * elastic;
            if dt_e < best.0 {
                best = (dt_e, DtLimit::Elastic);
            }
            if e.effects.bonds == BondMode::Fracture && r.max_tensile_rate > 0.0 {
                let dt_t = tensile_fraction / r.max_tensile_rate;
                if dt_t < best.0 {
                    best = (dt_t, DtLimit::Tensile);
                }
            }
            (best.0, best.1, false)
        }
    }
}
