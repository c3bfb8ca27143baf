//! Instability detection: the checks that stop a run going numerically wrong before it explodes
//! silently, shared by both backends and the run driver.
//!
//! 1. A non-finite position or velocity (MoveParticles, every step).
//! 2. A step whose displacement exceeds its limit: a free particle that moves more than
//!    [`STEP_DISPLACEMENT_LIMIT`] of its own radius in one step while it interacts (bonds on, or
//!    a contact near). A resolved step moves a particle a fraction of a contact's overlap (the
//!    contact limit gives at least 50 steps per impact) or of a bond's micrometre tensile range;
//!    half a radius is the whole range of any interaction, which only a diverging step reaches.
//!    Free flight without bonds and without a contact near is not checked: there a step of
//!    `dt_max` may carry a small sphere far, and nothing is missed by it.
//! 3. Energy created: at each record the balance E_0 + W_ext - E (the dissipated remainder) must
//!    not fall below -[`ENERGY_CREATED_LIMIT`] of the energy in play. Leapfrog is symplectic and
//!    every dash-pot, slip and fracture dissipates, so the remainder of a stable run grows; an
//!    unstable step creates energy, geometrically, step after step (a run's own rounding and
//!    the leapfrog's O(dt^2) wobble are below 1e-3 of it in the suite, `tests/stability.rs`).
//!
//! Each check names the particle, the time and the likely cause ([`likely_cause`]).

use super::{DtControl, DtLimit, Energy};

/// The largest displacement of a free, interacting particle in one step, as a fraction of its
/// radius.
pub const STEP_DISPLACEMENT_LIMIT: f64 = 0.5;

/// The largest energy a run may create, as a fraction of the energy in play ([`energy_scale`]).
pub const ENERGY_CREATED_LIMIT: f64 = 0.1;

/// A step's displacement of a particle as a fraction of its radius: |v_{n+1/2}| dt / r.
pub fn step_displacement_ratio(speed: f64, dt: f64, radius: f64) -> f64 {
    speed * dt / radius
}

/// Whether a step's largest displacement ratio is beyond [`STEP_DISPLACEMENT_LIMIT`] where it
/// counts: with bonds on or a contact near (`interacting`).
pub fn step_too_long(ratio: f64, interacting: bool) -> bool {
    interacting && ratio > STEP_DISPLACEMENT_LIMIT
}

/// The likely cause of an instability, in words, from the step control, the last step, what
/// limited it and the elastic limit sqrt(m/K) of the stiffest particle at that step \[s\].
pub fn likely_cause(control: &DtControl, dt: f64, limit: DtLimit, elastic_limit: f64) -> String {
    let elastic_known = elastic_limit.is_finite() && elastic_limit > 0.0;
    match control {
        DtControl::Fixed(fixed) if elastic_known && *fixed > elastic_limit => format!(
            "fixed_dt {fixed:.3e} s is {:.1}x the elastic limit {elastic_limit:.3e} s (sqrt(m/K) of the stiffest particle at that step, its contacts included): lower time.fixed_dt or leave it out for the adaptive step",
            fixed / elastic_limit
        ),
        DtControl::Fixed(fixed) => format!(
            "fixed_dt {fixed:.3e} s was within the elastic limit{}: a contact, a load or a speed that the fixed step does not resolve (leave time.fixed_dt out: the adaptive step follows the contacts and the tensile rate)",
            if elastic_known { format!(" {elastic_limit:.3e} s") } else { String::new() }
        ),
        DtControl::Adaptive { .. } => format!(
            "the adaptive step ({dt:.3e} s, set by the {} limit) was within every stability limit: a load, a speed or a material constant out of the range the laws hold for (check the scene's loads, velocities and materials)",
            format!("{limit:?}").to_lowercase()
        ),
    }
}

/// The energy in play at a record: the kinetic and elastic energy now and at the start, the
/// external work done and the gravity released, each counted positive, plus the rounding of
/// the gravity sum in precision `eps` (Σ m g·x is a large sum of which differences are taken).
pub fn energy_scale(e0: &Energy, e: &Energy, eps: f64) -> f64 {
    let held = |e: &Energy| e.kinetic.abs() + e.bond_elastic.abs() + e.contact_elastic.abs();
    held(e0)
        + held(e)
        + e.external_work.abs()
        + (e.gravity - e0.gravity).abs()
        + 1e4 * eps * (e0.gravity.abs() + e.gravity.abs())
}

/// Energy created beyond the bound: `Some((created, scale))` \[J\] when the dissipated
/// remainder E_0 + W_ext - E is below -[`ENERGY_CREATED_LIMIT`] of [`energy_scale`].
pub fn energy_created(e0: &Energy, e: &Energy, eps: f64) -> Option<(f64, f64)> {
    let created = e.total() - e0.total() - e.external_work;
    let scale = energy_scale(e0, e, eps);
    // (A NaN total is the non-finite check's.)
    (created > ENERGY_CREATED_LIMIT * scale).then_some((created, scale))
}

/// Whether an error's text is one of this module's instabilities (a co-simulation partner
/// reports its errors as text).
pub fn is_instability_message(m: &str) -> bool {
    m.contains("numerical instability") || m.contains("numerical blow-up")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn energy(kinetic: f64, gravity: f64, work: f64) -> Energy {
        Energy {
            kinetic,
            gravity,
            external_work: work,
            ..Default::default()
        }
    }

    #[test]
    fn the_cause_of_a_fixed_step_past_the_limit_names_both_steps_and_their_ratio() {
        let c = likely_cause(&DtControl::Fixed(1e-4), 1e-4, DtLimit::Fixed, 2.5e-6);
        assert!(
            c.starts_with("fixed_dt 1.000e-4 s is 40.0x the elastic limit 2.500e-6 s"),
            "{c}"
        );
        let c = likely_cause(&DtControl::Fixed(1e-6), 1e-6, DtLimit::Fixed, 2.5e-6);
        assert!(c.contains("within the elastic limit 2.500e-6 s"), "{c}");
    }

    #[test]
    fn energy_is_created_only_beyond_a_tenth_of_what_is_in_play() {
        // A fall: gravity 100 J released into kinetic energy, nothing created.
        let e0 = energy(0.0, 0.0, 0.0);
        assert_eq!(
            energy_created(&e0, &energy(100.0, -100.0, 0.0), 1e-16),
            None
        );
        // Work done by a load becomes kinetic energy: nothing created.
        assert_eq!(energy_created(&e0, &energy(50.0, 0.0, 50.0), 1e-16), None);
        // 5 J of 100 created: the leapfrog's wobble at a coarse step, let through.
        assert_eq!(
            energy_created(&e0, &energy(105.0, -100.0, 0.0), 1e-16),
            None
        );
        // An explosion: 1e6 J out of a 100 J fall.
        let (created, scale) = energy_created(&e0, &energy(1e6, -100.0, 0.0), 1e-16).unwrap();
        assert!(
            (created - (1e6 - 100.0)).abs() < 1e-6 && scale > 1e6,
            "{created} {scale}"
        );
    }

    #[test]
    fn a_long_step_counts_only_where_the_particle_interacts() {
        let r = step_displacement_ratio(30.0, 1e-3, 0.01);
        assert!((r - 3.0).abs() < 1e-12);
        assert!(step_too_long(r, true));
        assert!(!step_too_long(r, false));
        assert!(!step_too_long(0.4, true));
    }
}
