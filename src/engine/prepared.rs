//! A [`Model`] prepared for a backend in precision `T`: the particle and bond arrays and every
//! constant derived from the model (bond classes, pair laws, damping factors, the Hertz time
//! constant, the bonds' stiffness per particle). Both backends start from it, so they run
//! the same numbers: the CPU engine keeps it as its state, the GPU engine uploads it.

use super::dt;
use super::model::{self, BondMode, DtControl, Effects, Model, Wall};
use super::state::{Bonds, Clumps, Particles, NO_CLUMP};
use super::EngineError;
use crate::physics::bond::{status, BondParams};
use crate::physics::contact::ContactLaw;
use crate::real::{conv, Real, V3};

/// The model's arrays and derived constants in precision `T`.
#[derive(Clone)]
pub struct Prepared<T: Real> {
    /// Particle state and properties.
    pub p: Particles<T>,
    /// Bonds.
    pub bonds: Bonds<T>,
    /// Bond parameter classes.
    pub classes: Vec<BondParams<T>>,
    /// Rigid clumps.
    pub clumps: Clumps<T>,
    /// k_n0 + k_s of each bond class (a particle's bond stiffness for DetermineDt).
    pub class_stiffness: Vec<T>,
    /// Walls.
    pub walls: Vec<Wall<T>>,
    /// Contact law of each material pair (row-major, `n_materials` squared).
    pub laws: Vec<ContactLaw<T>>,
    /// Contact law of each (wall, material) pair (row-major, walls times `n_materials`).
    pub wall_laws: Vec<ContactLaw<T>>,
    /// Number of materials.
    pub n_materials: usize,
    /// The effects the step is built from.
    pub effects: Effects,
    /// Time step control.
    pub dt_control: DtControl,
    /// Gravity (zero when the model has none) [m/s^2].
    pub gravity: V3<T>,
    /// Stability factors sqrt(1 + zeta^2) - zeta of the bond and contact dash-pots.
    pub damping_factors: (f64, f64),
    /// Hertz constant for the contact-duration limit: t_c = hertz_time * v^(-1/5) (see
    /// `dt::hertz_time_constant`); infinite without contacts.
    pub hertz_time: f64,
    /// Neighbour skin as a fraction of the largest particle diameter.
    pub skin_factor: f64,
}

impl<T: Real> Prepared<T> {
    /// Checks the model and derives everything a backend needs from it.
    pub fn new(model: &Model) -> Result<Self, EngineError> {
        model.check().map_err(EngineError::Invalid)?;
        let mut p = Particles::from_model(model);
        let clumps = Clumps::from_model(model, &mut p);
        let classes: Vec<BondParams<T>> = model.bond_classes.iter().map(|c| c.cast()).collect();
        let mut bonds = Bonds::from_model(model, p.len());
        // Bonds inside a clump (one that is rigid until loaded) wait until it turns deformable.
        for (k, st) in bonds.state.iter_mut().enumerate() {
            if p.clump[bonds.i[k] as usize] != NO_CLUMP {
                st.status |= status::DORMANT;
            }
        }
        let cast = |l: ContactLaw<f64>| ContactLaw {
            e: T::c(l.e),
            nu: T::c(l.nu),
            mu: T::c(l.mu),
            zeta: T::c(l.zeta),
            r_ref: T::c(l.r_ref),
        };
        let laws: Vec<ContactLaw<T>> = model::pair_laws(&model.contact_laws)
            .into_iter()
            .map(cast)
            .collect();
        let wall_laws: Vec<ContactLaw<T>> = model::wall_laws(&model.contact_laws, &model.walls)
            .into_iter()
            .map(cast)
            .collect();
        let max_zeta = |z: &mut dyn Iterator<Item = f64>| z.fold(0.0, f64::max);
        let damping_factors = (
            dt::damping_factor(max_zeta(&mut model.bond_classes.iter().map(|c| c.zeta))),
            dt::damping_factor(max_zeta(&mut model.contact_laws.iter().map(|l| l.zeta))),
        );
        p.k_bond = dt::bond_stiffness(&p, &bonds, &classes);
        let class_stiffness = classes.iter().map(|c| c.k_n0() + c.k_s).collect();
        let mut prep = Prepared {
            p,
            bonds,
            classes,
            clumps,
            class_stiffness,
            walls: model.walls.iter().map(|w| w.cast()).collect(),
            laws,
            wall_laws,
            n_materials: model.contact_laws.len(),
            effects: model.effects,
            dt_control: model.dt,
            gravity: if model.effects.gravity {
                conv(model.gravity)
            } else {
                [T::zero(); 3]
            },
            damping_factors,
            hertz_time: f64::INFINITY,
            skin_factor: model.skin_factor,
        };
        if prep.effects.contacts {
            // The stiffest law, walls included (a rigid wall doubles E*).
            prep.hertz_time = dt::hertz_time_constant(&prep.p, &prep.laws, &prep.wall_laws);
        }
        match prep.dt_control {
            DtControl::Fixed(dt) if model.check_fixed_dt => prep.check_fixed_dt(dt, model)?,
            _ => {}
        }
        Ok(prep)
    }

    /// A fixed step is checked against every law that limits it, before the run: the bonds'
    /// elastic limit sqrt(m/K); with contacts, a tenth of the Hertz contact duration at a
    /// reference closing speed (twice the larger of the fastest initial particle speed, the
    /// speed of a fall across the scene's extent, and 1 m/s: ten steps per impact, with the
    /// lightest effective mass, a clump's included); for a spinning clump, a turn of at most
    /// 0.05 rad per step.
    fn check_fixed_dt(&self, dt: f64, model: &Model) -> Result<(), EngineError> {
        let unstable =
            |limit: f64, law: String| Err(EngineError::FixedDtUnstable { dt, limit, law });
        let limit = self.elastic_limit_from_bonds(1.0);
        if dt > limit {
            return unstable(limit, "the bonds' elastic stability limit sqrt(m/k)".into());
        }
        for (k, c) in model.clumps.iter().enumerate() {
            let first = c.first as usize;
            let w = model.particles[first].w;
            let omega = w.iter().map(|c| c * c).sum::<f64>().sqrt();
            if omega > 0.0 && omega * dt > 0.05 {
                return unstable(
                    0.05 / omega,
                    format!("0.05 rad per step for rigid body {k} spinning at {omega:.3} rad/s"),
                );
            }
        }
        if let Some((duration, v_close)) = self.reference_contact_duration(model) {
            let limit = 0.1 * duration;
            if dt > limit {
                return unstable(
                    limit,
                    format!("a tenth of the Hertz contact duration at a closing speed of {v_close:.3} m/s (twice the fastest body's or a fall across the scene)"),
                );
            }
        }
        Ok(())
    }

    /// The Hertz contact duration \[s\] at a reference closing speed and that speed [m/s]: twice
    /// the larger of the fastest initial particle speed, the speed of a fall across the scene's
    /// extent, and 1 m/s. None without contacts.
    fn reference_contact_duration(&self, model: &Model) -> Option<(f64, f64)> {
        if !(self.effects.contacts && self.hertz_time.is_finite()) {
            return None;
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut v0: f64 = 0.0;
        for p in &model.particles {
            for k in 0..3 {
                lo[k] = lo[k].min(p.x[k]);
                hi[k] = hi[k].max(p.x[k]);
            }
            v0 = v0.max(p.v.iter().map(|c| c * c).sum::<f64>().sqrt());
        }
        let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let g = if self.effects.gravity {
            model.gravity.iter().map(|c| c * c).sum::<f64>().sqrt()
        } else {
            0.0
        };
        let v_close = 2.0 * v0.max((2.0 * g * span).sqrt()).max(1.0);
        Some((self.hertz_time * v_close.powf(-0.2), v_close))
    }

    /// The largest step the run will take \[s\] and the law that sets it, known before the
    /// first step: a fixed step, or the adaptive one's bound from the bonds' elastic limit and
    /// dt_max (the run's steps are at most this long, so end / dt bounds their number from
    /// below). Also the adaptive step during contacts, at the reference closing speed (None
    /// without contacts or when it is not the smaller).
    pub fn largest_dt(&self, model: &Model) -> (f64, String, Option<f64>) {
        match self.dt_control {
            DtControl::Fixed(dt) => (dt, "time.fixed_dt".into(), None),
            DtControl::Adaptive {
                elastic_safety,
                contact_fraction,
                dt_max,
                ..
            } => {
                let elastic = self.elastic_limit_from_bonds(elastic_safety);
                let (dt, law) = if elastic < dt_max {
                    (elastic, "the bonds' elastic limit")
                } else {
                    (dt_max, "time.dt_max")
                };
                let contact = self
                    .reference_contact_duration(model)
                    .map(|(duration, _)| contact_fraction * duration)
                    .filter(|&c| c < dt);
                (dt, law.into(), contact)
            }
        }
    }

    /// The elastic limit sqrt(m/K) times `safety` from the particles' bond stiffness alone (the
    /// check of a fixed dt before the first step, when no contact exists yet).
    pub fn elastic_limit_from_bonds(&self, safety: f64) -> f64 {
        if self.effects.bonds == BondMode::None {
            return f64::INFINITY;
        }
        let gb2 = T::c(self.damping_factors.0 * self.damping_factors.0);
        let p = &self.p;
        let min_ratio = (0..p.len())
            .filter(|&i| p.inv_mass[i] != T::zero() && p.k_bond[i] != T::zero())
            .map(|i| (p.mass[i] * gb2 / p.k_bond[i]).f64())
            .fold(f64::INFINITY, f64::min);
        safety * min_ratio.sqrt()
    }

    /// Index of the contact law between materials `a` and `b`.
    pub fn law_index(&self, a: u32, b: u32) -> usize {
        a as usize * self.n_materials + b as usize
    }

    /// The contact law of material `m` against wall `wall`.
    pub fn wall_law(&self, wall: usize, m: u32) -> &ContactLaw<T> {
        &self.wall_laws[wall * self.n_materials + m as usize]
    }
}
