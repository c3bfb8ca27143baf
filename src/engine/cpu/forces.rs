//! ForceParticles: bond forces (eqs 5-13) per bond, contact forces (eqs 1-4) per candidate
//! pair, then a gather per particle that adds its bonds', pairs' and walls' forces in a fixed
//! order (no atomics, so the sum order never depends on scheduling).

use super::super::model::BondMode;
use super::super::model::Wall;
use super::super::state::BondState;
use super::super::{Energy, Engine};
use super::SUM_CHUNK;
use crate::physics::bond::{bond_energy_with, bond_force, status, BondParams};
use crate::physics::contact::{
    carry_spring, contact_energy, contact_force, effective_mass, pair_radius, rotate_spring,
    wall_radius, ContactLaw,
};
use crate::real::{add, cross, dot, norm, scale, sub, Real, V3};
use rayon::prelude::*;

/// What one ForceParticles pass reports besides the forces.
#[derive(Clone, Copy, Debug)]
pub struct ForceReport {
    /// Bonds that failed (got their first failure bit) this step.
    pub new_failed: usize,
    /// Bonds that broke this step.
    pub new_broken: usize,
    /// Largest |v_rel| / q_t over intact bonds (v_rel at the bond's contact point), for the
    /// tensile-displacement limit of DetermineDt; reduced here to spare a second bond pass.
    pub max_tensile_rate: f64,
    /// Smallest m / K over free particles, K the damping-weighted sum of the particle's spring
    /// stiffnesses (intact bonds and this step's contacts), for the elastic limit.
    pub min_mass_per_stiffness: f64,
    /// Whether a contact is near: a pair within r_i + r_j + skin/2 or a particle within the
    /// skin of a wall (the contact-duration limit applies only then).
    pub contact_possible: bool,
    /// The bonds' elastic energy after this pass's update, when it was asked for.
    pub bond_elastic: Option<f64>,
}

#[derive(Clone, Copy)]
struct BondPartial {
    failed: usize,
    broken: usize,
    rate2: f64,
}

impl BondPartial {
    const ZERO: BondPartial = BondPartial {
        failed: 0,
        broken: 0,
        rate2: 0.0,
    };
    fn join(a: Self, b: Self) -> Self {
        BondPartial {
            failed: a.failed + b.failed,
            broken: a.broken + b.broken,
            rate2: a.rate2.max(b.rate2),
        }
    }
}

/// Kinematics of a pair at its contact point: unit normal i->j, distance, lever arms, relative
/// velocity of j w.r.t. i split into its normal component (along n) and tangential part.
struct PairKinematics<T> {
    n: V3<T>,
    dist: T,
    v_n: T,
    v_t: V3<T>,
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_kinematics<T: Real>(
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

/// What a bond evaluation reads besides the bond itself.
struct BondInputs<'a, T: Real> {
    p: &'a super::super::state::Particles<T>,
    classes: &'a [BondParams<T>],
    i: &'a [u32],
    j: &'a [u32],
    class: &'a [u32],
    dt: T,
}

/// Evaluates bond `k` into `out` (eqs 5-13 with `FRACTURE`, otherwise linear elastic springs
/// with the law's initial stiffness); returns its events and its normal displacement q_n (zero
/// for an inactive bond) and the power of eq 5 it took (`BondForce::x_pow`; NaN if none).
#[inline(always)]
fn eval_bond<T: Real, const FRACTURE: bool>(
    c: &BondInputs<'_, T>,
    k: usize,
    st: &mut BondState<T>,
    out: &mut [V3<T>; 2],
) -> (BondPartial, T, T) {
    let p = c.p;
    if st.status & status::INACTIVE != 0 {
        // No force, also when a restore has made a woken bond dormant again.
        *out = [[T::zero(); 3]; 2];
        return (BondPartial::ZERO, T::zero(), T::nan());
    }
    let (i, j) = (c.i[k] as usize, c.j[k] as usize);
    let prm: &BondParams<T> = &c.classes[c.class[k] as usize];
    let (ri, rj) = (p.radius[i], p.radius[j]);
    let share = ri / (ri + rj);
    let kin = pair_kinematics(
        p.x[i],
        p.x[j],
        p.v[i],
        p.v[j],
        p.w[i],
        p.w[j],
        |d| d * share,
        |d| d * (T::one() - share),
    );
    st.q_e = carry_spring(
        st.q_e,
        sub(p.x[j], p.x[i]),
        kin.n,
        sub(p.v[j], p.v[i]),
        p.w[i],
        p.w[j],
        kin.dist * share,
        kin.dist * (T::one() - share),
        c.dt,
    );
    let q_n = prm.l0 - kin.dist;
    let (f_n, f_s, events, x_pow) = if FRACTURE && prm.fracture {
        let before = st.status;
        let bf = bond_force(
            prm,
            q_n,
            -kin.v_n,
            kin.v_t,
            &mut st.q_e,
            &mut st.q_sp,
            &mut st.q_sy,
            &mut st.q_tmax,
            &mut st.rate_max,
            &mut st.status,
        );
        // (|v_rel| / q_t)^2; the square root is taken once, after the reduction.
        let rate2 = (kin.v_n * kin.v_n + dot(kin.v_t, kin.v_t)) / (prm.q_t * prm.q_t);
        let ev = BondPartial {
            failed: (before & status::FAILED == 0 && st.status & status::FAILED != 0) as usize,
            broken: (st.status & status::BROKEN != 0) as usize,
            rate2: rate2.f64(),
        };
        (bf.f_n, bf.f_s, ev, bf.x_pow)
    } else {
        let f_n = prm.k_n0() * q_n - prm.c_n * kin.v_n;
        let f_s = add(scale(st.q_e, prm.k_s), scale(kin.v_t, prm.c_s));
        (f_n, f_s, BondPartial::ZERO, T::nan())
    };
    let f_i = add(scale(kin.n, -f_n), f_s);
    let m = scale(cross(kin.n, f_i), kin.dist / (ri + rj));
    *out = [f_i, m];
    (events, q_n, x_pow)
}

/// Evaluates every bond into `bonds.out`. `FRACTURE` selects the full law of eqs 5-13 (with
/// failure and breaking); otherwise linear elastic springs with the law's initial stiffness.
///
/// With `ENERGY` it also sums the bonds' elastic energy after their update (the same terms, in
/// the same order, as [`potential_energy`]: chunks of `SUM_CHUNK` bonds summed in sequence),
/// in the same pass: a record then costs no second pass over the bonds and their particles.
fn bond_pass<T: Real, const FRACTURE: bool, const ENERGY: bool>(
    e: &mut Engine<T>,
) -> (BondPartial, f64) {
    let b = &mut e.bonds;
    let c = BondInputs {
        p: &e.p,
        classes: &e.classes,
        i: &b.i,
        j: &b.j,
        class: &b.class,
        dt: e.dt_drift,
    };
    if !ENERGY {
        let partial = b
            .state
            .par_iter_mut()
            .zip(b.out.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .map(|(k, (st, out))| eval_bond::<T, FRACTURE>(&c, k, st, out).0)
            .reduce(|| BondPartial::ZERO, BondPartial::join);
        return (partial, 0.0);
    }
    // The force's power is the energy's own only in f64 (the energy is always summed in f64).
    let reuse_power = T::NAME == "f64";
    let chunks: Vec<(BondPartial, f64)> = b
        .state
        .par_chunks_mut(SUM_CHUNK)
        .zip(b.out.par_chunks_mut(SUM_CHUNK))
        .enumerate()
        .map(|(ch, (sts, outs))| {
            let mut partial = BondPartial::ZERO;
            let mut energy = 0.0;
            for (n, (st, out)) in sts.iter_mut().zip(outs.iter_mut()).enumerate() {
                let k = ch * SUM_CHUNK + n;
                let (ev, q_n, x_pow) = eval_bond::<T, FRACTURE>(&c, k, st, out);
                partial = BondPartial::join(partial, ev);
                if st.status & status::INACTIVE == 0 {
                    let prm = &c.classes[c.class[k] as usize];
                    let x_pow = if reuse_power { x_pow.f64() } else { f64::NAN };
                    energy += bond_energy_at(prm, q_n, st, FRACTURE, x_pow);
                }
            }
            (partial, energy)
        })
        .collect();
    let partial = chunks
        .iter()
        .fold(BondPartial::ZERO, |a, (p, _)| BondPartial::join(a, *p));
    (partial, chunks.iter().map(|(_, e)| e).sum())
}

/// Evaluates every candidate contact pair into the neighbour list's outputs; returns whether a
/// pair lies within r_i + r_j + skin/2 (a contact is near).
fn pair_pass<T: Real>(e: &mut Engine<T>) -> bool {
    let p = &e.p;
    let laws = &e.laws;
    let nm = e.n_materials;
    let dt = e.dt_drift;
    let g = &mut e.grid;
    let pairs = &g.pairs;
    let half_skin = T::c(0.5) * g.skin;
    g.xi.par_iter_mut()
        .zip(g.out.par_iter_mut())
        .zip(g.k.par_iter_mut())
        .enumerate()
        .with_min_len(64)
        .map(|(c, ((xi, out), k))| {
            let (i, j) = (pairs[c].0 as usize, pairs[c].1 as usize);
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let d = sub(p.x[j], p.x[i]);
            let sum_r = ri + rj;
            let d2 = dot(d, d);
            let near = d2 < (sum_r + half_skin) * (sum_r + half_skin);
            if d2 >= sum_r * sum_r {
                *xi = [T::zero(); 3];
                *out = [[T::zero(); 3]; 2];
                *k = T::zero();
                return near;
            }
            let half_overlap = |dist: T| T::c(0.5) * (sum_r - dist);
            let kin = pair_kinematics(
                p.x[i],
                p.x[j],
                p.v[i],
                p.v[j],
                p.w[i],
                p.w[j],
                |dist| ri - half_overlap(dist),
                |dist| rj - half_overlap(dist),
            );
            let delta = sum_r - kin.dist;
            *xi = carry_spring(
                *xi,
                d,
                kin.n,
                sub(p.v[j], p.v[i]),
                p.w[i],
                p.w[j],
                ri - half_overlap(kin.dist),
                rj - half_overlap(kin.dist),
                dt,
            );
            let law = &laws[p.material[i] as usize * nm + p.material[j] as usize];
            let m_eff = effective_mass(p.inv_mass[i], p.inv_mass[j]);
            let cf = contact_force(
                law,
                delta,
                pair_radius(T::c(2.0) * ri, T::c(2.0) * rj),
                m_eff,
                -kin.v_n,
                kin.v_t,
                xi,
            );
            let f_i = add(scale(kin.n, -cf.f_n), cf.f_t);
            *out = [f_i, scale(cross(kin.n, f_i), kin.dist / sum_r)];
            *k = cf.k_tangent;
            near
        })
        .reduce(|| false, |a, b| a || b)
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
/// force on i); pairs within one body (fragments of a broken block) are left out.
pub(crate) fn sum_body_contacts(
    body: &[u32],
    pairs: impl Iterator<Item = (usize, usize, [f64; 3])>,
) -> Vec<super::super::simulator::BodyContact> {
    let mut map: std::collections::BTreeMap<(u32, u32), [f64; 3]> = Default::default();
    for (i, j, f) in pairs {
        let (a, b) = (body[i], body[j]);
        if a == b {
            continue;
        }
        // Stored as the force on the lower-numbered body.
        let (key, sign) = if a < b { ((a, b), 1.0) } else { ((b, a), -1.0) };
        let e = map.entry(key).or_insert([0.0; 3]);
        for k in 0..3 {
            e[k] += sign * f[k];
        }
    }
    map.into_iter()
        .map(|((a, b), f)| super::super::simulator::BodyContact {
            a,
            b,
            force_on_a: f,
        })
        .collect()
}

/// The contact forces between bodies now (each pair re-evaluated by `pair_force_now`).
pub fn body_contacts<T: Real>(e: &Engine<T>) -> Vec<super::super::simulator::BodyContact> {
    if !e.effects.contacts {
        return Vec::new();
    }
    let p = &e.p;
    let pairs = e.grid.pairs.iter().enumerate().filter_map(|(c, &(i, j))| {
        let (i, j) = (i as usize, j as usize);
        if p.body[i] == p.body[j] {
            return None;
        }
        let law = &e.laws[p.material[i] as usize * e.n_materials + p.material[j] as usize];
        pair_force_now(
            law,
            [p.x[i], p.x[j]],
            [p.v[i], p.v[j]],
            [p.w[i], p.w[j]],
            [p.radius[i], p.radius[j]],
            [p.inv_mass[i], p.inv_mass[j]],
            e.grid.xi[c],
        )
        .map(|f| (i, j, f.map(|c| c.f64())))
    });
    sum_body_contacts(&p.body, pairs)
}

/// Adds one bond's or pair's output to a particle's force and torque: adjacency entry `a` says
/// which end the particle is (side 0 takes the force, side 1 its opposite); the torque vector is
/// the same for both ends, scaled by the particle's radius.
#[inline(always)]
fn accumulate<T: Real>(fs: &mut V3<T>, ts: &mut V3<T>, a: u32, o: &[V3<T>; 2], r: T) {
    *fs = if a & 1 == 0 {
        add(*fs, o[0])
    } else {
        sub(*fs, o[0])
    };
    *ts = add(*ts, scale(o[1], r));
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

/// Gathers bonds, pairs, walls, gravity and external forces per particle; returns the smallest
/// m / K over free particles and whether a particle is near a wall (see [`ForceReport`]).
fn gather<T: Real>(e: &mut Engine<T>, contacts: bool) -> (f64, bool) {
    let bonds = &e.bonds;
    let grid = &e.grid;
    let walls = &e.walls;
    let nw = walls.len();
    let nm = e.n_materials;
    let wall_laws = &e.wall_laws;
    let gravity = e.gravity;
    let dt = e.dt_drift;
    let p = &mut e.p;
    let (x, v, w, radius, inv_mass, material, f_app) = (
        &p.x,
        &p.v,
        &p.w,
        &p.radius,
        &p.inv_mass,
        &p.material,
        &p.f_app,
    );
    let mass = &p.mass;
    let wall_xi = &mut e.wall_xi;
    let have_pairs = contacts && !grid.adj_start.is_empty();
    let (gb2, gc2) = (
        T::c(e.damping_factors.0 * e.damping_factors.0),
        T::c(e.damping_factors.1 * e.damping_factors.1),
    );
    let class_k = &e.class_stiffness;
    let (b_state, b_class) = (&bonds.state, &bonds.class);
    let bonds_on = e.effects.bonds != BondMode::None;
    let skin = grid.skin;
    p.force
        .par_iter_mut()
        .zip(p.torque.par_iter_mut())
        .zip(p.k_contact.par_iter_mut())
        .zip(wall_xi.par_chunks_mut(nw.max(1)))
        .enumerate()
        .with_min_len(128)
        .map(|(i, (((f, t), kc), wxi))| {
            let mut fs = f_app[i];
            if inv_mass[i] != T::zero() {
                fs = add(fs, scale(gravity, mass[i]));
            }
            let mut ts = [T::zero(); 3];
            let r = radius[i];
            // Bonds intact after this step's evaluation also give the stiffness for DetermineDt.
            let mut k_bond = T::zero();
            for &a in &bonds.adj[bonds.adj_start[i] as usize..bonds.adj_start[i + 1] as usize] {
                let b = (a >> 1) as usize;
                accumulate(&mut fs, &mut ts, a, &bonds.out[b], r);
                if b_state[b].status & status::INACTIVE == 0 {
                    k_bond += class_k[b_class[b] as usize];
                }
            }
            let mut k_sum = T::zero();
            let mut near_wall = false;
            if have_pairs {
                for &a in &grid.adj[grid.adj_start[i] as usize..grid.adj_start[i + 1] as usize] {
                    let c = (a >> 1) as usize;
                    accumulate(&mut fs, &mut ts, a, &grid.out[c], r);
                    k_sum += grid.k[c];
                }
            }
            if contacts && inv_mass[i] != T::zero() {
                for (wk, wall) in walls.iter().enumerate() {
                    let law = &wall_laws[wk * nm + material[i] as usize];
                    let gap = dot(sub(x[i], wall.point), wall.normal);
                    near_wall |= gap < r + skin;
                    if let Some((f_i, t_i, k)) =
                        wall_contact(law, wall, gap, v[i], w[i], r, inv_mass[i], &mut wxi[wk], dt)
                    {
                        fs = add(fs, f_i);
                        ts = add(ts, t_i);
                        k_sum += k;
                    }
                }
            }
            *f = fs;
            *t = ts;
            *kc = k_sum;
            if inv_mass[i] == T::zero() {
                return (f64::INFINITY, near_wall);
            }
            let mut k = k_sum / gc2;
            if bonds_on {
                k += k_bond / gb2;
            }
            let ratio = if k == T::zero() {
                f64::INFINITY
            } else {
                // The effective mass: the particle's own, or a clump's at this particle.
                (T::one() / (inv_mass[i] * k)).f64()
            };
            (ratio, near_wall)
        })
        .reduce(|| (f64::INFINITY, false), |a, b| (a.0.min(b.0), a.1 || b.1))
}

/// The ForceParticles stage.
///
/// With `want_energy` the bond pass also sums the bonds' elastic energy after their update
/// (`ForceReport::bond_elastic`), for [`potential_energy_with`].
pub fn force_particles<T: Real>(e: &mut Engine<T>, want_energy: bool) -> ForceReport {
    let (b, bond_elastic) = match (e.effects.bonds, want_energy) {
        (BondMode::None, _) => (BondPartial::ZERO, 0.0),
        (BondMode::Elastic, false) => bond_pass::<T, false, false>(e),
        (BondMode::Elastic, true) => bond_pass::<T, false, true>(e),
        (BondMode::Fracture, false) => bond_pass::<T, true, false>(e),
        (BondMode::Fracture, true) => bond_pass::<T, true, true>(e),
    };
    let contacts = e.effects.contacts;
    let pair_near = contacts && !e.grid.pairs.is_empty() && pair_pass(e);
    let (min_mass_per_stiffness, near_wall) = gather(e, contacts);
    ForceReport {
        new_failed: b.failed,
        new_broken: b.broken,
        max_tensile_rate: b.rate2.sqrt(),
        min_mass_per_stiffness,
        contact_possible: contacts && (near_wall || pair_near),
        bond_elastic: want_energy.then_some(bond_elastic),
    }
}

/// Potential and elastic energy terms at the current positions (kinetic left zero).
pub fn potential_energy<T: Real>(e: &Engine<T>) -> Energy {
    potential_energy_with(e, None)
}

/// [`potential_energy`], with the bonds' elastic energy given where a bond pass has just summed
/// it (`Some`), computed here otherwise.
pub fn potential_energy_with<T: Real>(e: &Engine<T>, bond_elastic: Option<f64>) -> Energy {
    let p = &e.p;
    let g = e.gravity;
    let gravity: f64 =
        p.x.par_chunks(SUM_CHUNK)
            .enumerate()
            .map(|(c, xs)| {
                let mut s = 0.0;
                for (k, x) in xs.iter().enumerate() {
                    let i = c * SUM_CHUNK + k;
                    if p.inv_mass[i] != T::zero() {
                        s -= p.mass[i].f64() * dot(g, *x).f64();
                    }
                }
                s
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum();
    let fracture = e.effects.bonds == BondMode::Fracture;
    let bond_elastic: f64 = if let Some(known) = bond_elastic {
        known
    } else if e.effects.bonds == BondMode::None {
        0.0
    } else {
        e.bonds
            .state
            .par_chunks(SUM_CHUNK)
            .enumerate()
            .map(|(c, sts)| {
                let mut s = 0.0;
                for (k, st) in sts.iter().enumerate() {
                    let b = c * SUM_CHUNK + k;
                    s += one_bond_energy(e, b, st, fracture);
                }
                s
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    };
    let mut contact_elastic = 0.0;
    if e.effects.contacts {
        for (c, &(i, j)) in e.grid.pairs.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            let dist = norm(sub(p.x[j], p.x[i]));
            let delta = p.radius[i] + p.radius[j] - dist;
            if delta > T::zero() {
                let law = &e.laws[p.material[i] as usize * e.n_materials + p.material[j] as usize];
                let r_eff = pair_radius(T::c(2.0) * p.radius[i], T::c(2.0) * p.radius[j]);
                contact_elastic += contact_energy(law, delta, r_eff, e.grid.xi[c]).f64();
            }
        }
        contact_elastic += wall_energy(
            &e.walls,
            &e.wall_laws,
            e.n_materials,
            &p.x,
            &p.radius,
            &p.material,
            &e.wall_xi,
        );
    }
    Energy {
        gravity,
        bond_elastic,
        contact_elastic,
        ..Default::default()
    }
}

fn one_bond_energy<T: Real>(e: &Engine<T>, b: usize, st: &BondState<T>, fracture: bool) -> f64 {
    if st.status & status::INACTIVE != 0 {
        return 0.0;
    }
    let (i, j) = (e.bonds.i[b] as usize, e.bonds.j[b] as usize);
    let prm = &e.classes[e.bonds.class[b] as usize];
    bond_elastic_energy(prm, e.p.x[i], e.p.x[j], st, fracture)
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
fn bond_energy_at<T: Real>(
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

/// The force on each wall from its contacts at the current state (normal and tangential, the
/// tangential springs read, not advanced).
pub fn wall_forces<T: Real>(e: &Engine<T>) -> Vec<[f64; 3]> {
    if !e.effects.contacts {
        return vec![[0.0; 3]; e.walls.len()];
    }
    let p = &e.p;
    wall_forces_at(
        &e.walls,
        &e.wall_laws,
        e.n_materials,
        [&p.x, &p.v, &p.w],
        &p.radius,
        &p.inv_mass,
        &p.material,
        &e.wall_xi,
    )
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

    /// A 0.5t block torn apart along x and crushed along z (a velocity field of 20/s each way),
    /// so that its bonds pass through compression, tension, the softening past the tensile
    /// peak, shear failure and breaking.
    fn torn_block<T: Real>() -> Engine<T> {
        let text = r#"
[time]
fixed_dt = 1e-6
[effects]
gravity = false
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 100
position = [0.0, 0.0, 0.0]
"#;
        let s = crate::scene::parse(text, "test.toml").unwrap();
        let b = crate::setup::build(&s, "test.toml").unwrap();
        let mut e = Engine::new(&b.model).unwrap();
        for k in 0..e.p.len() {
            let x = e.p.x[k];
            e.p.v[k] = [T::c(20.0) * x[0], T::zero(), T::c(-20.0) * x[2]];
        }
        e
    }

    /// The bond energy summed inside the bond pass (a record's) equals the separate pass of
    /// `potential_energy` after the same update: bitwise in f64, where the pass reuses the
    /// force's power of eq 5, and in f32, where it does not. Checked at every step of a tearing
    /// that takes bonds through every branch of the law.
    fn fused_energy_is_the_separate_pass<T: Real>() {
        let mut e = torn_block::<T>();
        let (mut failed, mut broken) = (0, 0);
        for _ in 0..3000 {
            let (mut one, mut other) = (e.clone(), e.clone());
            let fused = force_particles(&mut one, true).bond_elastic.unwrap();
            force_particles(&mut other, false);
            let separate = potential_energy(&other).bond_elastic;
            assert_eq!(fused.to_bits(), separate.to_bits(), "{fused} vs {separate}");
            e.step_inner(None, false).unwrap();
            failed = e.n_failed;
            broken = e.n_broken;
        }
        // The tearing reached the law's failure branches, not only its elastic start.
        assert!(
            failed > 10 && broken > 0,
            "{failed} failed, {broken} broken"
        );
    }

    #[test]
    fn fused_bond_energy_is_the_separate_pass_in_f64() {
        fused_energy_is_the_separate_pass::<f64>();
    }

    #[test]
    fn fused_bond_energy_is_the_separate_pass_in_f32() {
        fused_energy_is_the_separate_pass::<f32>();
    }
}
