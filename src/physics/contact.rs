//! Unbonded contact law: Kelvin-Voigt spring and dash-pot with Hertz stiffness (eqs 1-4),
//! Coulomb friction capping a tangential spring that keeps its history.
//!
//! Conventions: for a pair (i, j), `n` is the unit vector from i to j, the overlap `delta` is
//! positive in contact, the approach speed `v_n` is positive when the particles close, `v_t` is
//! the tangential velocity of j relative to i at the contact point, and the tangential spring
//! `xi` is the accumulated tangential displacement of j relative to i. Forces are returned as
//! acting on particle i (j gets the opposite).

use crate::real::{add, cross, dot, norm, scale, sub, Real, V3};

/// Effective radius of two spheres of diameters `d_i`, `d_j`: the factor
/// d_i d_j / (2 (d_i + d_j)) under the square root of eq 1.
#[inline(always)]
pub fn pair_radius<T: Real>(d_i: T, d_j: T) -> T {
    d_i * d_j / (T::c(2.0) * (d_i + d_j))
}

/// Effective radius of a sphere of diameter `d_i` against a plane: eq 1 with d_j -> infinity.
#[inline(always)]
pub fn wall_radius<T: Real>(d_i: T) -> T {
    d_i * T::c(0.5)
}

/// The radius that eq 1 is evaluated with: R* itself when `r_ref` is 0 (eq 1 as printed), or
/// R* (R*/r_ref)^3 with area scaling, so that k_n grows like R*^2, the particle's share of a flat
/// face, instead of sqrt(R*). A flat face of n touching particles then has a total stiffness
/// that does not depend on the particle size (n falls like 1/d^2 as each k_n rises like d^2),
/// and at R* = r_ref the law is eq 1 exactly. `r_ref` is R* of two particles (or a particle and
/// a plane) of the material's `contact_reference_diameter`.
#[inline(always)]
pub fn contact_radius<T: Real>(r_eff: T, r_ref: T) -> T {
    if r_ref > T::zero() {
        let s = r_eff / r_ref;
        r_eff * s * s * s
    } else {
        r_eff
    }
}

/// How a wall deforms under a particle (eq 1 with d_j -> infinity: the wall's curvature
/// vanishes, R* = d_i / 2, and only the effective modulus E* depends on the wall).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    /// A rigid wall: only the particle deforms, E* = E / (1 - nu^2).
    Rigid,
    /// An elastic half-space of Young's modulus `young` \[Pa\] and Poisson ratio `poisson`:
    /// 1 / E* = (1 - nu^2) / E + (1 - nu_w^2) / E_w.
    Elastic {
        /// The wall's Young's modulus \[Pa\].
        young: f64,
        /// The wall's Poisson ratio.
        poisson: f64,
    },
    /// An elastic half-space of each particle's own material (E_w = E, nu_w = nu), so
    /// E* = E / (2 (1 - nu^2)): eq 1 exactly as for two particles, with d_j -> infinity.
    SameMaterial,
}

/// The contact law of a particle of law `particle` against a wall of `kind`: the particle's law
/// with its modulus replaced by the e for which eq 1's (2/3) e / (1 - nu^2) equals (4/3) E* of
/// the pair (nu, friction and damping stay the particle's, so eqs 2-4 are unchanged).
pub fn wall_law(particle: &ContactLaw<f64>, kind: WallKind) -> ContactLaw<f64> {
    let (e, nu) = (particle.e, particle.nu);
    let e_eff = match kind {
        WallKind::SameMaterial => e,
        WallKind::Rigid => 2.0 * e,
        WallKind::Elastic { young, poisson } => {
            let e_star = 1.0 / ((1.0 - nu * nu) / e + (1.0 - poisson * poisson) / young);
            2.0 * (1.0 - nu * nu) * e_star
        }
    };
    ContactLaw {
        e: e_eff,
        // R* of the reference particle against a plane (d/2) is twice that of two (d/4).
        r_ref: 2.0 * particle.r_ref,
        ..*particle
    }
}

/// Eq 1: Hertz normal spring constant k_n = (2/3) E/(1 - nu^2) sqrt(delta R*), the secant
/// stiffness F/delta of a Hertz contact with E* = E / (2 (1 - nu^2)) and effective radius R*.
#[inline(always)]
pub fn hertz_kn<T: Real>(e: T, nu: T, delta: T, r_eff: T) -> T {
    T::c(2.0 / 3.0) * e / (T::one() - nu * nu) * (delta * r_eff).sqrt()
}

/// Eq 2: shear spring constant k_s = k_n / (2 (1 + nu)).
#[inline(always)]
pub fn shear_stiffness<T: Real>(k_n: T, nu: T) -> T {
    k_n / (T::c(2.0) * (T::one() + nu))
}

/// Eq 3: normal viscous modulus c_n = 2 zeta sqrt(M k_n). The paper's eq 3 is zeta = 1
/// (critical damping); `zeta` is the scene's damping ratio.
#[inline(always)]
pub fn normal_damping<T: Real>(zeta: T, m_eff: T, k_n: T) -> T {
    T::c(2.0) * zeta * (m_eff * k_n).sqrt()
}

/// Eq 4: shear viscous modulus c_s = c_n / sqrt(2 (1 + nu)).
#[inline(always)]
pub fn shear_damping<T: Real>(c_n: T, nu: T) -> T {
    c_n / (T::c(2.0) * (T::one() + nu)).sqrt()
}

/// Effective mass of a pair, m_i m_j / (m_i + m_j); a fixed particle (infinite mass) is given
/// as `m = 0` by its inverse mass, so this takes inverse masses.
#[inline(always)]
pub fn effective_mass<T: Real>(inv_m_i: T, inv_m_j: T) -> T {
    T::one() / (inv_m_i + inv_m_j)
}

/// Contact parameters of one material pair.
#[derive(Clone, Copy, Debug)]
pub struct ContactLaw<T> {
    /// Young's modulus E of eq 1 (a DEM tuning parameter; the paper calibrates 90 GPa).
    pub e: T,
    /// Poisson's ratio nu of eqs 1, 2, 4.
    pub nu: T,
    /// Coulomb friction coefficient mu.
    pub mu: T,
    /// Damping ratio zeta of eq 3 (1 = the paper's critical damping).
    pub zeta: T,
    /// Reference effective radius of the area scaling ([`contact_radius`]); 0 = eq 1 as printed.
    pub r_ref: T,
}

/// Result of one contact evaluation.
#[derive(Clone, Copy, Debug)]
pub struct ContactForce<T> {
    /// Normal force magnitude (repulsive, >= 0), acting on i along -n.
    pub f_n: T,
    /// Tangential force on i.
    pub f_t: V3<T>,
    /// Tangent normal stiffness dF/d(delta) = 1.5 k_n, for the time step limit.
    pub k_tangent: T,
}

/// Kelvin-Voigt contact force (eqs 1-4) with Coulomb friction.
///
/// `xi` is the tangential spring, already rotated onto the current tangent plane and
/// incremented by this step's tangential displacement; it is capped here when the contact
/// slides (the spring then holds exactly the Coulomb force).
#[inline(always)]
pub fn contact_force<T: Real>(
    law: &ContactLaw<T>,
    delta: T,
    r_eff: T,
    m_eff: T,
    v_n: T,
    v_t: V3<T>,
    xi: &mut V3<T>,
) -> ContactForce<T> {
    let k_n = hertz_kn(law.e, law.nu, delta, contact_radius(r_eff, law.r_ref));
    let k_s = shear_stiffness(k_n, law.nu);
    let c_n = normal_damping(law.zeta, m_eff, k_n);
    let c_s = shear_damping(c_n, law.nu);
    // No attraction: the dash-pot may not pull the particles together.
    let f_n = (k_n * delta + c_n * v_n).max(T::zero());
    let mut f_t = add(scale(*xi, k_s), scale(v_t, c_s));
    let f_t_mag = norm(f_t);
    let cap = law.mu * f_n;
    if f_t_mag > cap {
        // Sliding: Coulomb force along the trial direction, held by the spring alone (the
        // dash-pot acts while the contact sticks). A spring that kept the Coulomb force less
        // the dash-pot's share, k_s xi = F_t - c_s v_t, points against the dash-pot at a first
        // touch; as the contact loads, k_s grows as delta^(1/2) and c_s only as delta^(1/4), so
        // the next trial force turned round and friction pushed the sliding particle on (the
        // stability suite's blocks sliding onto a floor at 10 m/s gained kinetic energy).
        f_t = if f_t_mag > T::zero() {
            scale(f_t, cap / f_t_mag)
        } else {
            f_t
        };
        *xi = scale(f_t, T::one() / k_s);
    }
    ContactForce {
        f_n,
        f_t,
        k_tangent: T::c(1.5) * k_n,
    }
}

/// Elastic energy stored in a Hertz contact: U = (2/5) k_n delta^2 (normal) + xi^2 k_s / 2
/// (tangential), the tangential part at most (mu k_n delta)^2 / (2 k_s): what the elastic part
/// of the normal force lets friction strain the spring by (a sliding spring holds mu F_n, whose
/// dash-pot share c_n v_n is not elastic energy).
pub fn contact_energy<T: Real>(law: &ContactLaw<T>, delta: T, r_eff: T, xi: V3<T>) -> T {
    let k_n = hertz_kn(law.e, law.nu, delta, contact_radius(r_eff, law.r_ref));
    let k_s = shear_stiffness(k_n, law.nu);
    let tangential = T::c(0.5) * k_s * dot(xi, xi);
    let coulomb = law.mu * k_n * delta;
    let bound = if k_s > T::zero() {
        T::c(0.5) * coulomb * coulomb / k_s
    } else {
        T::zero()
    };
    T::c(0.4) * k_n * delta * delta + tangential.min(bound)
}

/// Rotates a tangential spring onto the tangent plane of the current normal `n`, keeping its
/// length (the usual incremental-spring correction for a rotating contact).
#[inline(always)]
pub fn rotate_spring<T: Real>(xi: V3<T>, n: V3<T>) -> V3<T> {
    let len2 = dot(xi, xi);
    if len2 == T::zero() {
        return xi;
    }
    let p = add(xi, scale(n, -dot(xi, n)));
    let p2 = dot(p, p);
    if p2 == T::zero() {
        return p;
    }
    scale(p, (len2 / p2).sqrt())
}

/// Carries a pair's tangential spring (a bond's shear displacement q_e, or a contact's xi) over
/// the last drift, objectively: the spring turns with the pair and grows by the tangential
/// relative displacement of the two bodies' material points at the contact, so a rigid motion of
/// the pair (translation and rotation) leaves its length unchanged.
///
/// The spring, tangent to the normal before the drift, is
/// 1. tilted by the smallest rotation taking the old normal onto the new one,
/// 2. twisted about the new normal by the pair's mean spin, phi = (w_i + w_j) . n dt / 2,
///    through an exactly orthogonal rational rotation (the Cayley form, angle 2 atan(phi / 2);
///    WGSL has no f64 trigonometry), and
/// 3. incremented by the material points' relative displacement, evaluated at the drift's
///    midpoint and projected on the new tangent plane:
///    du = dv dt - (a_i w_i + a_j w_j) x n_mid dt.
///
/// `d_new` is x_j - x_i now and `n_new` its unit vector (d_new / |d_new|, as the caller's
/// kinematics computed it); `dv` = v_j - v_i and `w_i`, `w_j` are the velocities of the drift
/// that ended now (the half-step ones), so x_j - x_i before it was d_new - dv dt; `a_i`, `a_j`
/// are the lever arms from each centre to the contact point. The old treatment (projection on
/// the new tangent plane and v_t dt at the end point) neither turned the spring about the normal
/// nor used the drift's own kinematics; a block spinning at 20 rad/s gained shear strain at every
/// step until its bonds failed.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn carry_spring<T: Real>(
    q: V3<T>,
    d_new: V3<T>,
    n_new: V3<T>,
    dv: V3<T>,
    w_i: V3<T>,
    w_j: V3<T>,
    a_i: T,
    a_j: T,
    dt: T,
) -> V3<T> {
    let unit = |a: V3<T>| scale(a, T::one() / norm(a));
    if dt == T::zero() {
        return rotate_spring(q, n_new);
    }
    let d_old = sub(d_new, scale(dv, dt));
    let n_old = unit(d_old);
    let n_mid = unit(add(d_old, d_new));
    // 1. Tilt: R v = c v + s x v + (s . v) s / (1 + c), s = n_old x n_new, c = n_old . n_new.
    let (c, s) = (dot(n_old, n_new), cross(n_old, n_new));
    let tilted = add(
        add(scale(q, c), cross(s, q)),
        scale(s, dot(s, q) / (T::one() + c)),
    );
    // 2. Twist about n_new: cos = (1 - t^2) / (1 + t^2), sin = 2 t / (1 + t^2), t = phi / 2.
    let t = T::c(0.25) * dot(add(w_i, w_j), n_mid) * dt;
    let (cos, sin) = (
        (T::one() - t * t) / (T::one() + t * t),
        T::c(2.0) * t / (T::one() + t * t),
    );
    let along = scale(n_new, dot(n_new, tilted));
    let across = sub(tilted, along);
    let twisted = add(
        add(along, scale(across, cos)),
        scale(cross(n_new, across), sin),
    );
    // 3. The material points' relative displacement over the drift, tangential part.
    let spin = add(scale(w_i, a_i), scale(w_j, a_j));
    let du = scale(sub(dv, cross(spin, n_mid)), dt);
    let du_t = sub(du, scale(n_new, dot(du, n_new)));
    add(rotate_spring(twisted, n_new), du_t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_opposes_a_slide_at_every_step_while_the_contact_loads() {
        // A 100 kg particle of radius 0.2 m touching a floor while sliding at 10 m/s, critically
        // damped (the paper's zeta = 1): the overlap doubles every step from 1 nm, so k_s grows
        // by sqrt(2) a step and c_s by 2^(1/4). The force on the particle must stay along the
        // damping's direction (v_t here) with the Coulomb magnitude; the old spring, which kept
        // the Coulomb force less the dash-pot's share, turned it round at the second step.
        let law = ContactLaw {
            e: 90e9,
            nu: 0.2,
            mu: 0.6,
            zeta: 1.0,
            r_ref: 0.0,
        };
        let (r, m, dt) = (0.2_f64, 100.0, 1e-7);
        let v_t = [10.0, 0.0, 0.0];
        let mut xi = [0.0; 3];
        for k in 0..12 {
            let delta = 1e-9 * 2f64.powi(k);
            xi = add(xi, scale(v_t, dt));
            let f = contact_force(&law, delta, r, m, 0.0, v_t, &mut xi);
            assert!(
                dot(f.f_t, v_t) > 0.0,
                "step {k}: friction pushes the slide on"
            );
            assert!(
                (norm(f.f_t) - law.mu * f.f_n).abs() < 1e-9 * f.f_n,
                "step {k}"
            );
            // The books: what friction strains the spring by, no more.
            let k_n = hertz_kn(law.e, law.nu, delta, r);
            let k_s = shear_stiffness(k_n, law.nu);
            let u_t = contact_energy(&law, delta, r, xi) - 0.4 * k_n * delta * delta;
            let bound = 0.5 * (law.mu * k_n * delta).powi(2) / k_s;
            assert!(u_t <= bound * (1.0 + 1e-12), "step {k}: {u_t} > {bound}");
        }
    }

    #[test]
    fn eq1_is_the_hertz_secant_stiffness() {
        // Hertz: F = 4/3 E* sqrt(R) delta^1.5 with 1/E* = 2 (1 - nu^2) / E.
        let (e, nu, r, d): (f64, f64, f64, f64) = (90e9, 0.2, 0.1, 1e-4);
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let f = 4.0 / 3.0 * e_star * r.sqrt() * d.powf(1.5);
        let rel = (hertz_kn(e, nu, d, r) * d - f).abs() / f;
        assert!(rel < 1e-14, "{rel}");
        assert!((pair_radius(0.2_f64, 0.2) - 0.05).abs() < 1e-16);
        assert_eq!(wall_radius(0.2), 0.1);
    }

    #[test]
    fn wall_laws_give_the_hertz_modulus_of_the_pair() {
        let law = ContactLaw {
            e: 30e9,
            nu: 0.2,
            mu: 0.5,
            zeta: 0.1,
            r_ref: 0.0,
        };
        // E* = (3/4) k_n / sqrt(delta R*) from eq 1 with the wall law.
        let e_star = |k: WallKind| {
            let l = wall_law(&law, k);
            0.75 * hertz_kn(l.e, l.nu, 1e-4, 0.1) / (1e-4f64 * 0.1).sqrt()
        };
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(e_star(WallKind::Rigid), 30e9 / (1.0 - 0.04)) < 1e-12);
        assert!(rel(e_star(WallKind::SameMaterial), 30e9 / (2.0 * 0.96)) < 1e-12);
        let soft = WallKind::Elastic {
            young: 10e9,
            poisson: 0.3,
        };
        let want = 1.0 / (0.96 / 30e9 + 0.91 / 10e9);
        assert!(rel(e_star(soft), want) < 1e-12);
        // A half-space of the particle's own material is the same-material wall.
        let own = WallKind::Elastic {
            young: 30e9,
            poisson: 0.2,
        };
        assert!(rel(e_star(own), e_star(WallKind::SameMaterial)) < 1e-12);
        assert_eq!(wall_law(&law, WallKind::Rigid).zeta, 0.1);
    }

    #[test]
    fn coulomb_caps_the_tangential_force() {
        let law: ContactLaw<f64> = ContactLaw {
            e: 1e9,
            nu: 0.25,
            mu: 0.5,
            zeta: 0.0,
            r_ref: 0.0,
        };
        let mut xi: [f64; 3] = [1e-3, 0.0, 0.0];
        let cf = contact_force(&law, 1e-4, 0.1, 1.0, 0.0, [0.0; 3], &mut xi);
        assert!((norm(cf.f_t) - 0.5 * cf.f_n).abs() < 1e-9 * cf.f_n);
        let k_s = shear_stiffness(hertz_kn(1e9, 0.25, 1e-4, 0.1), 0.25);
        assert!((xi[0] * k_s - 0.5 * cf.f_n).abs() < 1e-9 * cf.f_n);
    }
}
