//! The pair and wall interactions both backends share, as pure functions over plain arrays:
//! the kinematics at a contact point, a contact's force re-evaluated from its stored spring, and
//! the host-side reductions (contact and bond elastic energy, wall forces, forces between
//! bodies) over a state read from either backend. The CPU's ForceParticles calls the same
//! functions in its loops, so what the host reports is what the CPU stepped with.

use super::model::Wall;
use super::simulator::BodyContact;
use super::state::BondState;
use crate::physics::bond::{bond_energy_with, BondParams};
use crate::physics::contact::{
    contact_energy, contact_force, effective_mass, pair_radius, rotate_spring, wall_radius,
    ContactLaw,
};
use crate::real::{add, cross, dot, norm, scale, sub, Real, V3};

/// Kinematics of a pair at its contact point: unit normal i->j, distance, lever arms, relative
/// velocity of j w.r.t. i split into its normal component (along n) and tangential part.
pub(crate) struct PairKinematics<T> {
    pub n: V3<T>,
    pub dist: T,
    pub v_n: T,
    pub v_t: V3<T>,
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_kinematics<T: Real>(
    xi: V3<T>,
    xj: V3<T>,
    vi: V3<T>,
    vj: V3<T>,
    wi: V3<T>,
    wj: V3<T>,
    arm_i: impl Fn(T) -> T,
    arm_j: impl Fn(T) -> T,
) -> PairKinematics<T> {
    let d = sub(xj, xi);
    let dist = norm(d);
    let n = scale(d, T::one() / dist);
    let (ai, aj) = (arm_i(dist), arm_j(dist));
    // Velocity of each body's material point at the contact point.
    let ci = add(vi, cross(wi, scale(n, ai)));
    let cj = add(vj, cross(wj, scale(n, -aj)));
    let v = sub(cj, ci);
    let v_n = dot(v, n);
    let v_t = sub(v, scale(n, v_n));
    PairKinematics { n, dist, v_n, v_t }
}

/// The contact force on particle i from particle j now, re-evaluated from the stored tangential
/// spring `xi` (not advanced) at the current positions and velocities: None when apart. Both
/// backends report contact forces between bodies through it.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_force_now<T: Real>(
    law: &ContactLaw<T>,
    x: [V3<T>; 2],
    v: [V3<T>; 2],
    w: [V3<T>; 2],
    r: [T; 2],
    inv_mass: [T; 2],
    xi: V3<T>,
) -> Option<V3<T>> {
    let sum_r = r[0] + r[1];
    let d = sub(x[1], x[0]);
    if dot(d, d) >= sum_r * sum_r {
        return None;
    }
    let half_overlap = |dist: T| T::c(0.5) * (sum_r - dist);
    let kin = pair_kinematics(
        x[0],
        x[1],
        v[0],
        v[1],
        w[0],
        w[1],
        |dist| r[0] - half_overlap(dist),
        |dist| r[1] - half_overlap(dist),
    );
    let mut xi = xi;
    let cf = contact_force(
        law,
        sum_r - kin.dist,
        pair_radius(T::c(2.0) * r[0], T::c(2.0) * r[1]),
        effective_mass(inv_mass[0], inv_mass[1]),
        -kin.v_n,
        kin.v_t,
        &mut xi,
    );
    Some(add(scale(kin.n, -cf.f_n), cf.f_t))
}

/// Sums per-particle-pair contact forces into forces between bodies: `pairs` yields (i, j,
/// force on i, contact point); pairs within one body (fragments of a broken block) are left
/// out. The moments are taken about the origin, so a reader takes them about any point P as
/// M - P x F (the caisson's overturning moment about its heel).
pub(crate) fn sum_body_contacts(
    body: &[u32],
    pairs: impl Iterator<Item = (usize, usize, [f64; 3], [f64; 3])>,
) -> Vec<BodyContact> {
    let mut map: std::collections::BTreeMap<(u32, u32), ([f64; 3], [f64; 3])> = Default::default();
    for (i, j, f, at) in pairs {
        let (a, b) = (body[i], body[j]);
        if a == b {
            continue;
        }
        // Stored as the force on the lower-numbered body.
        let (key, sign) = if a < b { ((a, b), 1.0) } else { ((b, a), -1.0) };
        let f = f.map(|c| sign * c);
        let m = cross(at, f);
        let e = map.entry(key).or_insert(([0.0; 3], [0.0; 3]));
        for k in 0..3 {
            e.0[k] += f[k];
            e.1[k] += m[k];
        }
    }
    map.into_iter()
        .map(|((a, b), (f, m))| BodyContact {
            a,
            b,
            force_on_a: f,
            moment_on_a: m,
        })
        .collect()
}

/// The contact point of two touching spheres on the line of their centres, at radius r_i from
/// centre i (where the overlap is shared in proportion to the radii) \[m\].
pub(crate) fn contact_point<T: Real>(x: [V3<T>; 2], r: [T; 2]) -> [f64; 3] {
    let share = (r[0] / (r[0] + r[1])).f64();
    let (xi, xj) = (x[0].map(|c| c.f64()), x[1].map(|c| c.f64()));
    [0, 1, 2].map(|k| xi[k] + share * (xj[k] - xi[k]))
}

/// A particle's contact with a wall at distance `gap` (the wall plays particle j, on the far
/// side of -normal): advances the tangential spring by this step's drift and returns the force
/// on the particle, its torque and the tangent stiffness; resets the spring when apart.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn wall_contact<T: Real>(
    law: &ContactLaw<T>,
    wall: &Wall<T>,
    gap: T,
    v: V3<T>,
    w: V3<T>,
    r: T,
    inv_mass: T,
    xi: &mut V3<T>,
    dt: T,
) -> Option<(V3<T>, V3<T>, T)> {
    if gap >= r {
        *xi = [T::zero(); 3];
        return None;
    }
    let delta = r - gap;
    let n = scale(wall.normal, -T::one());
    let arm = r - delta;
    let v_rel = scale(add(v, cross(w, scale(n, arm))), -T::one());
    let v_n = dot(v_rel, n);
    let v_t = sub(v_rel, scale(n, v_n));
    *xi = add(rotate_spring(*xi, n), scale(v_t, dt));
    // The effective mass: the particle's own, or a clump's at this particle.
    let cf = contact_force(
        law,
        delta,
        wall_radius(T::c(2.0) * r),
        T::one() / inv_mass,
        -v_n,
        v_t,
        xi,
    );
    let f_i = add(scale(n, -cf.f_n), cf.f_t);
    Some((f_i, scale(cross(n, f_i), arm), cf.k_tangent))
}

/// Elastic energy of the particle-wall contacts at positions `x` with tangential springs
/// `wall_xi` (one slot per particle and wall), walls' laws per (wall, material).
pub(crate) fn wall_energy<T: Real>(
    walls: &[Wall<T>],
    wall_laws: &[ContactLaw<T>],
    n_materials: usize,
    x: &[V3<T>],
    radius: &[T],
    material: &[u32],
    wall_xi: &[V3<T>],
) -> f64 {
    let nw = walls.len().max(1);
    let mut sum = 0.0;
    for i in 0..x.len() {
        for (wk, wall) in walls.iter().enumerate() {
            let delta = radius[i] - dot(sub(x[i], wall.point), wall.normal);
            if delta > T::zero() {
                let law = &wall_laws[wk * n_materials + material[i] as usize];
                sum += contact_energy(
                    law,
                    delta,
                    wall_radius(T::c(2.0) * radius[i]),
                    wall_xi[i * nw + wk],
                )
                .f64();
            }
        }
    }
    sum
}

/// Elastic energy of an intact bond between particles at `xi` and `xj` in state `st`: the bond
/// law's recoverable energy (`physics::bond::bond_energy`) under the fracture law, else the
/// linear springs.
pub(crate) fn bond_elastic_energy<T: Real>(
    prm: &BondParams<T>,
    xi: V3<T>,
    xj: V3<T>,
    st: &BondState<T>,
    fracture: bool,
) -> f64 {
    bond_energy_at(prm, prm.l0 - norm(sub(xj, xi)), st, fracture, f64::NAN)
}

/// [`bond_elastic_energy`] at the normal displacement `q_n`; `x_pow` is the power of eq 5 at
/// q_n if known (see [`bond_energy_with`]), NaN otherwise.
#[inline(always)]
pub(crate) fn bond_energy_at<T: Real>(
    prm: &BondParams<T>,
    q_n: T,
    st: &BondState<T>,
    fracture: bool,
    x_pow: f64,
) -> f64 {
    let q_e = st.q_e;
    if fracture && prm.fracture {
        bond_energy_with(prm, q_n, q_e, st.q_tmax, st.rate_max, x_pow)
    } else {
        let (q, qe) = (q_n.f64(), norm(q_e).f64());
        0.5 * prm.k_n0().f64() * q * q + 0.5 * prm.k_s.f64() * qe * qe
    }
}

/// The force every wall takes from particles at positions, velocities and spins `xvw` with
/// tangential springs `wall_xi` (read, not advanced): the sum both backends report.
#[allow(clippy::too_many_arguments)]
pub(crate) fn wall_forces_at<T: Real>(
    walls: &[Wall<T>],
    wall_laws: &[ContactLaw<T>],
    n_materials: usize,
    xvw: [&[V3<T>]; 3],
    radius: &[T],
    inv_mass: &[T],
    material: &[u32],
    wall_xi: &[V3<T>],
) -> Vec<[f64; 3]> {
    let [x, v, w] = xvw;
    let nw = walls.len();
    let mut out = vec![[0.0; 3]; nw];
    for i in 0..x.len() {
        if inv_mass[i] == T::zero() {
            continue;
        }
        for (wk, wall) in walls.iter().enumerate() {
            let law = &wall_laws[wk * n_materials + material[i] as usize];
            let gap = dot(sub(x[i], wall.point), wall.normal);
            let mut xi = wall_xi[i * nw.max(1) + wk];
            if let Some((f_i, _, _)) = wall_contact(
                law,
                wall,
                gap,
                v[i],
                w[i],
                radius[i],
                inv_mass[i],
                &mut xi,
                T::zero(),
            ) {
                for k in 0..3 {
                    out[wk][k] -= f_i[k].f64();
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two pairs between bodies 0 and 1 and one inside body 1: the sum of the forces on body 0,
    /// and their moment about the origin, by hand.
    #[test]
    fn body_contacts_sum_forces_and_their_moments() {
        let body = [0u32, 1, 1, 0];
        let pairs = vec![
            // (i, j, force on i, contact point)
            (0, 1, [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]),
            // Seen from body 1: the force on body 0 is its opposite.
            (2, 3, [0.0, 0.0, 3.0], [1.0, 0.0, 0.0]),
            (1, 2, [5.0, 5.0, 5.0], [9.0, 9.0, 9.0]),
        ];
        let c = sum_body_contacts(&body, pairs.into_iter());
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].a, c[0].b), (0, 1));
        assert_eq!(c[0].force_on_a, [1.0, 0.0, -3.0]);
        // (0,0,2) x (1,0,0) = (0,2,0); (1,0,0) x (0,0,-3) = (0,3,0).
        assert_eq!(c[0].moment_on_a, [0.0, 5.0, 0.0]);
        // The contact point of spheres of radii 1 and 3, 4 apart, lies 1 from the first.
        assert_eq!(
            contact_point([[0.0f64, 0.0, 0.0], [4.0, 0.0, 0.0]], [1.0, 3.0]),
            [1.0, 0.0, 0.0]
        );
    }
}
