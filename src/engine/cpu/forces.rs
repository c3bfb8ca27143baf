//! ForceParticles: bond forces (eqs 5-13) per bond, contact forces (eqs 1-4) per candidate
//! pair, then a gather per particle that adds its bonds', pairs' and walls' forces in a fixed
//! order (no atomics, so the sum order never depends on scheduling).

use super::super::interact::{
    bond_elastic_energy, bond_energy_at, contact_point, pair_force_now, pair_kinematics,
    sum_body_contacts, wall_contact, wall_energy, wall_forces_at,
};
use super::super::model::BondMode;
use super::super::state::BondState;
use super::super::{Energy, Engine};
use super::SUM_CHUNK;
use crate::physics::bond::{bond_force, status, BondParams};
use crate::physics::contact::{
    carry_spring, contact_energy, contact_force, effective_mass, pair_radius,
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
        .map(|f| {
            let at = contact_point([p.x[i], p.x[j]], [p.radius[i], p.radius[j]]);
            (i, j, f.map(|c| c.f64()), at)
        })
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
