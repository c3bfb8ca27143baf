//! What an engine is built from: particles, bonds, walls, laws and the declared effects.
//! A scene file is turned into a [`Model`] by `setup::build`; tests build models directly.

use crate::physics::bond::BondParams;
pub use crate::physics::contact::WallKind;
use crate::physics::contact::{wall_law, ContactLaw};
use crate::real::{conv, Real, V3};

/// How bonds behave.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BondMode {
    /// No bonds: every body is loose particles.
    None,
    /// Linear elastic bonds with the initial stiffness of eq 5 and the shear spring, never failing.
    Elastic,
    /// The full concrete law of eqs 5-13 with failure and breaking.
    Fracture,
}

/// The physical effects a model uses; the step is built from them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effects {
    /// Gravity acts.
    pub gravity: bool,
    /// Unbonded contacts (particle-particle and particle-wall) are computed.
    pub contacts: bool,
    /// Bond behaviour.
    pub bonds: BondMode,
}

/// Time step control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DtControl {
    /// A fixed step \[s\] (checked against the elastic limit at start).
    Fixed(f64),
    /// Adaptive: dt = min(elastic_safety sqrt(m/k), tensile_fraction q_t / v_rel,
    /// contact_fraction t_Hertz(v_max), dt_max).
    Adaptive {
        /// Safety factor on sqrt(m / k) (leapfrog is stable below about sqrt(2) of it).
        elastic_safety: f64,
        /// Largest fraction of the tensile peak displacement q_t a bond may move in one step.
        tensile_fraction: f64,
        /// Largest fraction of the Hertz contact duration at the current largest speed.
        contact_fraction: f64,
        /// Upper bound \[s\].
        dt_max: f64,
    },
}

/// One particle's initial state.
#[derive(Clone, Copy, Debug)]
pub struct ParticleInit {
    /// Position \[m\].
    pub x: [f64; 3],
    /// Velocity [m/s].
    pub v: [f64; 3],
    /// Angular velocity [rad/s].
    pub w: [f64; 3],
    /// Radius \[m\].
    pub radius: f64,
    /// Mass \[kg\].
    pub mass: f64,
    /// Body index.
    pub body: u32,
    /// Material index (into the model's contact laws).
    pub material: u32,
    /// Kinematic (infinite mass; a support, rigid rebar or driven impactor): moves with `v`.
    pub fixed: bool,
}

/// An infinite plane: particles stay on the side its normal points to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall<T> {
    /// A point on the plane \[m\].
    pub point: V3<T>,
    /// Unit normal pointing into the domain.
    pub normal: V3<T>,
    /// How the wall deforms in a contact.
    pub kind: WallKind,
}

impl Wall<f64> {
    /// Converts to the engine's precision.
    pub fn cast<T: Real>(&self) -> Wall<T> {
        Wall {
            point: conv(self.point),
            normal: conv(self.normal),
            kind: self.kind,
        }
    }
}

/// A rigid body (clump): a contiguous range of particles that moves as one rigid body.
///
/// With a `release_force` the clump is rigid until loaded: its bonds (inside the range) are
/// dormant while it is rigid, and at the end of the first step where the contact and load forces
/// on it exceed the force, it turns into its bonded particles, with the clump's velocities and
/// its bonds unstressed from the current configuration (exact for a rigid body). See
/// `cpu::release`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClumpInit {
    /// First particle.
    pub first: u32,
    /// Number of particles.
    pub count: u32,
    /// The load measure at which the clump turns deformable \[N\] (half the sum of the
    /// magnitudes of the non-gravity forces on its particles); None: rigid throughout.
    pub release_force: Option<f64>,
}

/// Everything an engine is built from.
#[derive(Clone, Debug)]
pub struct Model {
    /// Particles.
    pub particles: Vec<ParticleInit>,
    /// Bonds (i, j, class).
    pub bonds: Vec<(u32, u32, u32)>,
    /// Bond parameter classes.
    pub bond_classes: Vec<BondParams<f64>>,
    /// Rigid bodies (clumps); their particles carry no bonds, except the dormant bonds inside a
    /// clump that is rigid until loaded.
    pub clumps: Vec<ClumpInit>,
    /// Contact law per material.
    pub contact_laws: Vec<ContactLaw<f64>>,
    /// Planes.
    pub walls: Vec<Wall<f64>>,
    /// Gravity vector [m/s^2] (used when `effects.gravity`).
    pub gravity: [f64; 3],
    /// Effects.
    pub effects: Effects,
    /// Time step control.
    pub dt: DtControl,
    /// Neighbour-list skin as a fraction of the largest particle diameter.
    pub skin_factor: f64,
    /// Refuse a fixed step above the laws' stability limits at start (see
    /// `scene::TimeControl::check_fixed_dt`).
    pub check_fixed_dt: bool,
}

impl Model {
    /// Consistency checks that the scene layer cannot express (indices, finite numbers).
    pub fn check(&self) -> Result<(), String> {
        let n = self.particles.len() as u32;
        for (k, p) in self.particles.iter().enumerate() {
            let finite = p.x.iter().chain(&p.v).chain(&p.w).all(|c| c.is_finite());
            let positive = |v: f64| v.is_finite() && v > 0.0;
            if !finite || !positive(p.radius) || !positive(p.mass) {
                return Err(format!(
                    "particle {k}: non-finite state or non-positive radius/mass"
                ));
            }
            if p.material as usize >= self.contact_laws.len() {
                return Err(format!(
                    "particle {k}: material index {} out of range",
                    p.material
                ));
            }
        }
        for (k, &(i, j, c)) in self.bonds.iter().enumerate() {
            if i >= n || j >= n || i == j || c as usize >= self.bond_classes.len() {
                return Err(format!("bond {k}: bad particle or class index"));
            }
        }
        let mut in_clump = vec![None; self.particles.len()];
        for (k, c) in self.clumps.iter().enumerate() {
            let end = c.first as usize + c.count as usize;
            if c.count == 0 || end > self.particles.len() {
                return Err(format!("clump {k}: bad particle range"));
            }
            if let Some(f) = c.release_force {
                if !(f.is_finite() && f > 0.0) {
                    return Err(format!(
                        "clump {k}: the release force must be positive and finite (got {f})"
                    ));
                }
            }
            for (i, flag) in in_clump
                .iter_mut()
                .enumerate()
                .take(end)
                .skip(c.first as usize)
            {
                if flag.is_some() || self.particles[i].fixed {
                    return Err(format!("clump {k}: particle {i} is fixed or in two clumps"));
                }
                *flag = Some(k);
            }
        }
        for (k, &(i, j, _)) in self.bonds.iter().enumerate() {
            match (in_clump[i as usize], in_clump[j as usize]) {
                (None, None) => {}
                (Some(a), Some(b)) if a == b && self.clumps[a].release_force.is_some() => {}
                _ => {
                    return Err(format!(
                        "bond {k}: joins a clump particle (clumps are rigid, without bonds, \
                         except inside a clump that is rigid until loaded)"
                    ))
                }
            }
        }
        for (k, w) in self.walls.iter().enumerate() {
            let nn = w.normal.iter().map(|c| c * c).sum::<f64>();
            if (nn - 1.0).abs() > 1e-9 {
                return Err(format!("wall {k}: normal is not a unit vector"));
            }
            if let WallKind::Elastic { young, poisson } = w.kind {
                if !(young.is_finite() && young > 0.0 && -1.0 < poisson && poisson < 0.5) {
                    return Err(format!(
                        "wall {k}: an elastic wall needs young > 0 and -1 < poisson < 0.5 (got {young}, {poisson})"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The contact law of each (wall, material) pair, row-major: the material's own law against the
/// wall's kind ([`wall_law`]).
pub fn wall_laws(laws: &[ContactLaw<f64>], walls: &[Wall<f64>]) -> Vec<ContactLaw<f64>> {
    let pair = pair_laws(laws);
    let n = laws.len();
    walls
        .iter()
        .flat_map(|w| (0..n).map(move |m| (w.kind, m)))
        .map(|(kind, m)| wall_law(&pair[m * n + m], kind))
        .collect()
}

/// Contact laws for each (material i, material j) pair, row-major: the mean of the two
/// materials' parameters (identical materials give their own law).
pub fn pair_laws(laws: &[ContactLaw<f64>]) -> Vec<ContactLaw<f64>> {
    let mut out = Vec::with_capacity(laws.len() * laws.len());
    for a in laws {
        for b in laws {
            out.push(ContactLaw {
                e: 0.5 * (a.e + b.e),
                nu: 0.5 * (a.nu + b.nu),
                mu: 0.5 * (a.mu + b.mu),
                zeta: 0.5 * (a.zeta + b.zeta),
                // The finer of the two references (the stiffer scaling); 0 if either is eq 1.
                r_ref: if a.r_ref > 0.0 && b.r_ref > 0.0 {
                    a.r_ref.min(b.r_ref)
                } else {
                    0.0
                },
            });
        }
    }
    out
}
