// breakwater GPU kernels: the four step stages (UpdateGrid, ForceParticles, DetermineDt,
// MoveParticles) of engine::cpu, written for one precision `real` (the host puts
// `alias real = f64;` or `f32` and the matching pow / time-compensation helpers in front).
//
// The formulas mirror src/physics (eqs 1-13) and src/engine/cpu operation by operation, in the
// same order, so that f64 results differ from the CPU only where the GPU rounds differently
// (fused multiply-adds, its own x^N).
//
// Layout: every vector quantity is a flat array of 3 n reals (x0 y0 z0 x1 ...), as on the host.

// The bindings and the slots of pr, pu, sim and simu are declared in front of this file from
// engine/gpu/layout.rs (the one table the host uses too).

const WG: u32 = 256u;
const BROKEN: u32 = 8u;
const FAILED_T: u32 = 1u;
const FAILED_C: u32 = 2u;
const FAILED_S: u32 = 4u;
const FAILED: u32 = 7u;
const MAX_CAND: u32 = 32u;
// Set with BROKEN in the step a bond breaks, cleared the next step: the pair only becomes a
// contact candidate from the next step on, as on the CPU (whose neighbour list is rebuilt at the
// start of the step after a break).
const JUST_BROKEN: u32 = 16u;

fn pos3(i: u32) -> vec3<real> {
    return vec3<real>(pos[3u * i], pos[3u * i + 1u], pos[3u * i + 2u]);
}
fn vel3(i: u32) -> vec3<real> {
    return vec3<real>(vel[3u * i], vel[3u * i + 1u], vel[3u * i + 2u]);
}
fn omg3(i: u32) -> vec3<real> {
    return vec3<real>(omg[3u * i], omg[3u * i + 1u], omg[3u * i + 2u]);
}
fn frc3(i: u32) -> vec3<real> {
    return vec3<real>(frc[3u * i], frc[3u * i + 1u], frc[3u * i + 2u]);
}
fn trq3(i: u32) -> vec3<real> {
    return vec3<real>(trq[3u * i], trq[3u * i + 1u], trq[3u * i + 2u]);
}
fn pos_set(i: u32, v: vec3<real>) {
    pos[3u * i] = v.x;
    pos[3u * i + 1u] = v.y;
    pos[3u * i + 2u] = v.z;
}
fn vel_set(i: u32, v: vec3<real>) {
    vel[3u * i] = v.x;
    vel[3u * i + 1u] = v.y;
    vel[3u * i + 2u] = v.z;
}
fn omg_set(i: u32, v: vec3<real>) {
    omg[3u * i] = v.x;
    omg[3u * i + 1u] = v.y;
    omg[3u * i + 2u] = v.z;
}
fn frc_set(i: u32, v: vec3<real>) {
    frc[3u * i] = v.x;
    frc[3u * i + 1u] = v.y;
    frc[3u * i + 2u] = v.z;
}
fn trq_set(i: u32, v: vec3<real>) {
    trq[3u * i] = v.x;
    trq[3u * i + 1u] = v.y;
    trq[3u * i + 2u] = v.z;
}
// Component-wise helpers in the host's operation order (no vec dot: its summation order is
// the same, a0 b0 + a1 b1 + a2 b2, but spelled out to be sure).
fn dot3(a: vec3<real>, b: vec3<real>) -> real {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
fn cross3(a: vec3<real>, b: vec3<real>) -> vec3<real> {
    return vec3<real>(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
fn norm3(a: vec3<real>) -> real {
    return sqrt(dot3(a, a));
}
fn halted() -> bool {
    return atomicLoad(&simu[SIMU_HALTED]) != 0u;
}

// physics::contact::rotate_spring
fn rotate_spring(xi: vec3<real>, n: vec3<real>) -> vec3<real> {
    let len2 = dot3(xi, xi);
    if (len2 == real(0.0)) {
        return xi;
    }
    let p = xi + n * (-dot3(xi, n));
    let p2 = dot3(p, p);
    if (p2 == real(0.0)) {
        return p;
    }
    return p * sqrt(len2 / p2);
}

// ---- contact law (eqs 1-4), physics::contact::contact_force ------------------------------------
struct Contact {
    f_n: real,
    f_t: vec3<real>,
    k_tangent: real,
    xi: vec3<real>,
}

// physics::contact::hertz_kn at physics::contact::contact_radius (the area scaling
// R* (R*/r_ref)^3 when r_ref > 0).
fn contact_kn(law: u32, delta: real, r_eff: real) -> real {
    let e = laws[5u * law];
    let nu = laws[5u * law + 1u];
    let r_ref = laws[5u * law + 4u];
    var r_c = r_eff;
    if (r_ref > real(0.0)) {
        let s = r_eff / r_ref;
        r_c = r_eff * s * s * s;
    }
    return real(2.0 / 3.0) * e / (real(1.0) - nu * nu) * sqrt(delta * r_c);
}

// physics::contact::contact_energy: the Hertz spring's 2/5 k_n delta^2 and the tangential
// spring's k_s xi^2 / 2, at most (mu k_n delta)^2 / (2 k_s).
fn contact_energy(law: u32, delta: real, r_eff: real, xi: vec3<real>) -> real {
    let nu = laws[5u * law + 1u];
    let mu = laws[5u * law + 2u];
    let k_n = contact_kn(law, delta, r_eff);
    let k_s = k_n / (real(2.0) * (real(1.0) + nu));
    let coulomb = mu * k_n * delta;
    var bound = real(0.0);
    if (k_s > real(0.0)) {
        bound = real(0.5) * coulomb * coulomb / k_s;
    }
    return real(0.4) * k_n * delta * delta + min(real(0.5) * k_s * dot3(xi, xi), bound);
}

fn contact_force(law: u32, delta: real, r_eff: real, m_eff: real, v_n: real, v_t: vec3<real>, xi_in: vec3<real>) -> Contact {
    let nu = laws[5u * law + 1u];
    let mu = laws[5u * law + 2u];
    let zeta = laws[5u * law + 3u];
    let k_n = contact_kn(law, delta, r_eff);
    let k_s = k_n / (real(2.0) * (real(1.0) + nu));
    let c_n = real(2.0) * zeta * sqrt(m_eff * k_n);
    let c_s = c_n / sqrt(real(2.0) * (real(1.0) + nu));
    let f_n = max(k_n * delta + c_n * v_n, real(0.0));
    var f_t = xi_in * k_s + v_t * c_s;
    var xi = xi_in;
    let f_t_mag = norm3(f_t);
    let cap = mu * f_n;
    if (f_t_mag > cap) {
        if (f_t_mag > real(0.0)) {
            f_t = f_t * (cap / f_t_mag);
        }
        // physics::contact::contact_force: the spring holds the Coulomb force alone.
        xi = f_t * (real(1.0) / k_s);
    }
    return Contact(f_n, f_t, real(1.5) * k_n, xi);
}

// ---- bond law (eqs 5-13), physics::bond ---------------------------------------------------------
fn cl(c: u32, f: u32) -> real {
    return cls[CLS_FIELDS * c + f];
}
// field indices in BondParams order
const L0: u32 = 0u; const FC: u32 = 1u; const QC: u32 = 2u; const NC: u32 = 3u; const FT: u32 = 4u;
const QT: u32 = 5u; const NT: u32 = 6u; const KS: u32 = 7u; const C0: u32 = 8u; const TPHI: u32 = 9u;
const AY: u32 = 10u; const QSF: u32 = 11u; const XBC: u32 = 12u; const XBT: u32 = 13u;
const QU: u32 = 14u; const CN: u32 = 15u; const CS: u32 = 16u; const FRAC: u32 = 18u;

const RATE: u32 = 19u; const TCAP: u32 = 20u;

fn k_n0(c: u32) -> real {
    return cl(c, FC) / cl(c, QC) * cl(c, NC) / (cl(c, NC) - real(1.0));
}

// physics::rate::dynamic_increase
fn dynamic_increase(rate: real, rate_0: real, switch_at: real, exponent: real, coefficient: real) -> real {
    let r = min(rate, real(300.0)) / rate_0;
    if (r <= real(1.0)) {
        return real(1.0);
    }
    if (r <= switch_at) {
        return powr(r, exponent);
    }
    return coefficient * powr(r, real(1.0 / 3.0));
}

// physics::rate::dif_tension
fn dif_tension(rate: real) -> real {
    return dynamic_increase(rate, real(1e-6), real(1e7), real(0.018), real(0.0062));
}

// physics::rate::dif_compression
fn dif_compression(rate: real) -> real {
    return dynamic_increase(rate, real(30e-6), real(1e6), real(0.014), real(0.012));
}

// The rate-dependent part of a bond class at the bond's strain rate: physics::bond::rate_scaled.
struct Law {
    fc: real,
    qc: real,
    nc: real,
    ft: real,
    qt: real,
    nt: real,
    qu: real,
    c0: real,
}

fn law_of(c: u32, rate: real) -> Law {
    var l = Law(cl(c, FC), cl(c, QC), cl(c, NC), cl(c, FT), cl(c, QT), cl(c, NT), cl(c, QU), cl(c, C0));
    if (cl(c, RATE) != real(0.0)) {
        let kt = dif_tension(rate);
        let kc = dif_compression(rate);
        let qt0 = l.qt;
        l.ft = l.ft * kt;
        l.qt = qt0 * kt;
        if (l.qu > real(0.0)) {
            l.qu = l.qu + (kt - real(1.0)) * qt0;
        }
        l.c0 = l.c0 * kt;
        l.fc = l.fc * kc;
        l.qc = l.qc * kc;
    }
    return l;
}

// physics::bond::popovics_tension
fn popovics_tension(u: real, l: Law) -> real {
    let x = u / l.qt;
    return l.ft * x * l.nt / (l.nt - real(1.0) + powr(x, l.nt));
}

fn popovics_l(q_n: real, l: Law) -> real {
    if (q_n >= real(0.0)) {
        let x = q_n / l.qc;
        return l.fc * x * l.nc / (l.nc - real(1.0) + powr(x, l.nc));
    }
    return -popovics_tension(-q_n, l);
}

fn popovics(q_n: real, c: u32) -> real {
    return popovics_l(q_n, law_of(c, real(0.0)));
}

// physics::bond::tension_force
fn tension_force(u: real, u_max: real, l: Law) -> real {
    if (l.qu <= real(0.0)) {
        return popovics_tension(u, l);
    }
    var x = u;
    if (u_max > l.qt && u < u_max) {
        x = u_max;
    }
    var env: real;
    if (x <= l.qt) {
        env = popovics_tension(x, l);
    } else {
        env = max(l.ft * (l.qu - x) / (l.qu - l.qt), real(0.0));
    }
    if (u_max > l.qt && u < u_max) {
        return env * u / u_max;
    }
    return env;
}

// physics::bond::normal_force
fn normal_force(q_n: real, q_tmax: real, l: Law) -> real {
    if (q_n >= real(0.0)) {
        return popovics_l(q_n, l);
    }
    return -tension_force(-q_n, q_tmax, l);
}

// physics::bond::cohesion_factor
fn cohesion_factor(q_tmax: real, q_t: real, q_u: real) -> real {
    if (q_u <= real(0.0) || q_tmax <= q_t) {
        return real(1.0);
    }
    return max((q_u - q_tmax) / (q_u - q_t), real(0.0));
}

fn softening_alpha(q_sp: real, q_sy: real, q_sf: real, alpha_y: real) -> real {
    if (q_sp <= real(0.0)) {
        return real(1.0);
    }
    if (q_sy + q_sp >= q_sf) {
        return alpha_y;
    }
    return real(1.0) - (real(1.0) - alpha_y) * q_sp / (q_sf - q_sy);
}

// physics::bond::mohr_coulomb_capacity
fn mc_capacity(alpha: real, c0: real, tan_phi0: real, f_n: real, f_t_cap: real) -> real {
    var cap = c0 + f_n * tan_phi0;
    if (f_t_cap > real(0.0) && f_n < real(0.0)) {
        cap = min(cap, c0 * (real(1.0) + f_n / f_t_cap));
    }
    return max(alpha * cap, real(0.0));
}

// ---- UpdateGrid ----------------------------------------------------------------------------------
fn cell_of(x: vec3<real>) -> vec3<i32> {
    let s = pr[PR_INV_CELL];
    return vec3<i32>(i32(floor(x.x * s)), i32(floor(x.y * s)), i32(floor(x.z * s)));
}
fn bucket_of(c: vec3<i32>) -> u32 {
    let h = (c.x * 73856093) ^ (c.y * 19349663) ^ (c.z * 83492791);
    return bitcast<u32>(h) & (pu[PU_BUCKETS] - 1u);
}

@compute @workgroup_size(1)
fn begin_step() {
    if (atomicLoad(&simu[SIMU_HALT_PENDING]) != 0u) {
        atomicStore(&simu[SIMU_HALTED], 1u);
    }
}

// The counts double as fill counters in grid_fill, so they are cleared first.
@compute @workgroup_size(WG)
fn grid_clear(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= pu[PU_BUCKETS] || halted()) {
        return;
    }
    atomicStore(&gcount[gid.x], 0u);
}

@compute @workgroup_size(WG)
fn grid_count(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= pu[PU_N] || halted()) {
        return;
    }
    let x = vec3<real>(pos[3u * i], pos[3u * i + 1u], pos[3u * i + 2u]);
    atomicAdd(&gcount[bucket_of(cell_of(x))], 1u);
}

var<workgroup> scan_tmp: array<u32, 256>;

// Exclusive scan of the bucket counts into gstart (one workgroup: each thread a contiguous
// chunk), then clears the counts for grid_fill to use as fill counters (grid_fill leaves them
// at the counts again; grid_clear resets them next step).
@compute @workgroup_size(WG)
fn grid_scan(@builtin(local_invocation_id) lid: vec3<u32>) {
    if (halted()) {
        return;
    }
    let nb = pu[PU_BUCKETS];
    let chunk = (nb + WG - 1u) / WG;
    let lo = min(lid.x * chunk, nb);
    let hi = min(lo + chunk, nb);
    var sum = 0u;
    for (var b = lo; b < hi; b++) {
        sum += atomicLoad(&gcount[b]);
    }
    scan_tmp[lid.x] = sum;
    workgroupBarrier();
    // Hillis-Steele inclusive scan of the 256 chunk sums.
    for (var off = 1u; off < WG; off = off * 2u) {
        var v = 0u;
        if (lid.x >= off) {
            v = scan_tmp[lid.x - off];
        }
        workgroupBarrier();
        scan_tmp[lid.x] += v;
        workgroupBarrier();
    }
    var run = scan_tmp[lid.x] - sum;
    for (var b = lo; b < hi; b++) {
        gstart[b] = run;
        run += atomicLoad(&gcount[b]);
        atomicStore(&gcount[b], 0u);
    }
    if (lid.x == WG - 1u) {
        gstart[nb] = scan_tmp[WG - 1u];
    }
}

@compute @workgroup_size(WG)
fn grid_fill(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= pu[PU_N] || halted()) {
        return;
    }
    let x = vec3<real>(pos[3u * i], pos[3u * i + 1u], pos[3u * i + 2u]);
    let b = bucket_of(cell_of(x));
    let slot = atomicAdd(&gcount[b], 1u);
    gitems[gstart[b] + slot] = i;
}

// ---- ForceParticles: bonds -------------------------------------------------------------------------
struct Kin {
    n: vec3<real>,
    dist: real,
    v_n: real,
    v_t: vec3<real>,
    ai: real,
    aj: real,
}

// engine::cpu::forces::pair_kinematics with lever arms ai, aj
fn kinematics(i: u32, j: u32, ai_share: real, use_share: bool, sum_r: real) -> Kin {
    let xi = pos3(i);
    let xj = pos3(j);
    let d = xj - xi;
    let dist = norm3(d);
    let n = d * (real(1.0) / dist);
    var ai: real;
    var aj: real;
    if (use_share) {
        ai = dist * ai_share;
        aj = dist * (real(1.0) - ai_share);
    } else {
        let half = real(0.5) * (sum_r - dist);
        ai = pprop[4u * i] - half;
        aj = pprop[4u * j] - half;
    }
    let ci = vel3(i) + cross3(omg3(i), n * ai);
    let cj = vel3(j) + cross3(omg3(j), n * (-aj));
    let v = cj - ci;
    let v_n = dot3(v, n);
    let v_t = v - n * v_n;
    return Kin(n, dist, v_n, v_t, ai, aj);
}

fn unit3(a: vec3<real>) -> vec3<real> {
    return a * (real(1.0) / norm3(a));
}

// physics::contact::carry_spring for the pair (i, j) with lever arms ai, aj (same operation order)
fn carry_spring(q: vec3<real>, i: u32, j: u32, ai: real, aj: real, dt: real) -> vec3<real> {
    let d_new = pos3(j) - pos3(i);
    let n_new = unit3(d_new);
    if (dt == real(0.0)) {
        return rotate_spring(q, n_new);
    }
    let dv = vel3(j) - vel3(i);
    let wi = omg3(i);
    let wj = omg3(j);
    let d_old = d_new - dv * dt;
    let n_old = unit3(d_old);
    let n_mid = unit3(d_old + d_new);
    let c = dot3(n_old, n_new);
    let s = cross3(n_old, n_new);
    let tilted = (q * c + cross3(s, q)) + s * (dot3(s, q) / (real(1.0) + c));
    let t = real(0.25) * dot3(wi + wj, n_mid) * dt;
    let cs = (real(1.0) - t * t) / (real(1.0) + t * t);
    let sn = real(2.0) * t / (real(1.0) + t * t);
    let along = n_new * dot3(n_new, tilted);
    let across = tilted - along;
    let twisted = (along + across * cs) + cross3(n_new, across) * sn;
    let spin = wi * ai + wj * aj;
    let du = (dv - cross3(spin, n_mid)) * dt;
    let du_t = du - n_new * dot3(du, n_new);
    return rotate_spring(twisted, n_new) + du_t;
}

fn bond_pass(b: u32, fracture: bool) {
    let st0 = bstat[b];
    if ((st0 & BROKEN) != 0u) {
        if ((st0 & JUST_BROKEN) != 0u) {
            bstat[b] = st0 & ~JUST_BROKEN;
        }
        red[2u * pu[PU_N] + b] = real(0.0);
        return;
    }
    let i = bij[3u * b];
    let j = bij[3u * b + 1u];
    let c = bij[3u * b + 2u];
    let ri = pprop[4u * i];
    let rj = pprop[4u * j];
    let share = ri / (ri + rj);
    let kin = kinematics(i, j, share, true, real(0.0));
    let dt = sim[SIM_DT_DRIFT];
    var q_e = carry_spring(vec3<real>(bst[BST * b], bst[BST * b + 1u], bst[BST * b + 2u]), i, j, kin.ai, kin.aj, dt);
    var q_sp = bst[BST * b + 3u];
    var q_sy = bst[BST * b + 4u];
    var q_tmax = bst[BST * b + 5u];
    var rate_max = bst[BST * b + 6u];
    var status = st0;
    let q_n = cl(c, L0) - kin.dist;
    var f_n: real;
    var f_s: vec3<real>;
    var rate2 = real(0.0);
    if (fracture && cl(c, FRAC) != real(0.0)) {
        // physics::bond::bond_force
        if (cl(c, RATE) != real(0.0) && (status & FAILED) == 0u) {
            rate_max = max(rate_max, abs(kin.v_n) / cl(c, L0));
        }
        let l = law_of(c, rate_max);
        q_tmax = max(q_tmax, -q_n);
        let spring_n = normal_force(q_n, q_tmax, l);
        var broken = false;
        if (q_n > l.qc) {
            status |= FAILED_C;
            if (q_n > cl(c, XBC) * l.qc) {
                broken = true;
            }
        } else if (-q_n > l.qt) {
            status |= FAILED_T;
            if (l.qu > real(0.0)) {
                broken = -q_n >= l.qu;
            } else if (-q_n > cl(c, XBT) * l.qt) {
                broken = true;
            }
        }
        if (broken) {
            status |= BROKEN | JUST_BROKEN;
            q_e = vec3<real>(real(0.0));
            f_n = real(0.0);
            f_s = vec3<real>(real(0.0));
        } else {
            let k_s = cl(c, KS);
            let c0 = l.c0 * cohesion_factor(q_tmax, l.qt, l.qu);
            let alpha = softening_alpha(q_sp, q_sy, cl(c, QSF), cl(c, AY));
            let f_t_cap = select(real(0.0), l.ft, cl(c, TCAP) != real(0.0));
            let cap = mc_capacity(alpha, c0, cl(c, TPHI), spring_n, f_t_cap);
            let trial = k_s * norm3(q_e);
            if (trial > cap) {
                if ((status & FAILED_S) == 0u) {
                    status |= FAILED_S;
                    q_sy = cap / k_s;
                }
                q_sp += (trial - cap) / k_s;
                let alpha2 = softening_alpha(q_sp, q_sy, cl(c, QSF), cl(c, AY));
                let cap2 = mc_capacity(alpha2, c0, cl(c, TPHI), spring_n, f_t_cap);
                q_e = q_e * (cap2 / trial);
            }
            f_n = spring_n + cl(c, CN) * (-kin.v_n);
            f_s = q_e * k_s + kin.v_t * cl(c, CS);
        }
        let q_t = cl(c, QT);
        rate2 = (kin.v_n * kin.v_n + dot3(kin.v_t, kin.v_t)) / (q_t * q_t);
        if ((st0 & FAILED) == 0u && (status & FAILED) != 0u) {
            atomicAdd(&simu[SIMU_FAILED], 1u);
        }
        if ((status & BROKEN) != 0u) {
            atomicAdd(&simu[SIMU_BROKEN], 1u);
        }
    } else {
        f_n = k_n0(c) * q_n - cl(c, CN) * kin.v_n;
        f_s = q_e * cl(c, KS) + kin.v_t * cl(c, CS);
    }
    let f_i = kin.n * (-f_n) + f_s;
    let m = cross3(kin.n, f_i) * (kin.dist / (ri + rj));
    bst[BST * b] = q_e.x;
    bst[BST * b + 1u] = q_e.y;
    bst[BST * b + 2u] = q_e.z;
    bst[BST * b + 3u] = q_sp;
    bst[BST * b + 4u] = q_sy;
    bst[BST * b + 5u] = q_tmax;
    bst[BST * b + 6u] = rate_max;
    bstat[b] = status;
    bout[6u * b] = f_i.x;
    bout[6u * b + 1u] = f_i.y;
    bout[6u * b + 2u] = f_i.z;
    bout[6u * b + 3u] = m.x;
    bout[6u * b + 4u] = m.y;
    bout[6u * b + 5u] = m.z;
    red[2u * pu[PU_N] + b] = rate2;
}

@compute @workgroup_size(WG)
fn bonds_elastic(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= pu[PU_BONDS] || halted()) {
        return;
    }
    bond_pass(gid.x, false);
}

@compute @workgroup_size(WG)
fn bonds_fracture(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= pu[PU_BONDS] || halted()) {
        return;
    }
    bond_pass(gid.x, true);
}

// ---- ForceParticles: per-particle gather, contacts and walls ------------------------------------------
struct WallHit {
    f: vec3<real>,
    t: vec3<real>,
    k_tangent: real,
    xi: vec3<real>,
}

// engine::interact::wall_contact: particle i touching wall (normal wn) at `gap` < r, its
// tangential spring at wall_xi[o] advanced by the drift dt; the force on the particle, its
// torque and tangent stiffness, and the new spring.
fn wall_contact(i: u32, law: u32, wn: vec3<real>, gap: real, r: real, inv_m: real, o: u32, dt: real) -> WallHit {
    let delta = r - gap;
    let nn = wn * (-real(1.0));
    let arm = r - delta;
    let vc = vel3(i) + cross3(omg3(i), nn * arm);
    let v_rel = vc * (-real(1.0));
    let v_n = dot3(v_rel, nn);
    let v_t = v_rel - nn * v_n;
    let xi = rotate_spring(vec3<real>(wall_xi[o], wall_xi[o + 1u], wall_xi[o + 2u]), nn) + v_t * dt;
    let cf = contact_force(law, delta, (real(2.0) * r) * real(0.5), real(1.0) / inv_m, -v_n, v_t, xi);
    let f_i = nn * (-cf.f_n) + cf.f_t;
    return WallHit(f_i, cross3(nn, f_i) * arm, cf.k_tangent, cf.xi);
}

@compute @workgroup_size(WG)
fn particle_forces(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = pu[PU_N];
    if (i >= n || halted()) {
        return;
    }
    let r = pprop[4u * i];
    let mass = pprop[4u * i + 1u];
    let inv_m = pprop[4u * i + 2u];
    var fs = vec3<real>(fapp[3u * i], fapp[3u * i + 1u], fapp[3u * i + 2u]);
    if (inv_m != real(0.0)) {
        fs = fs + vec3<real>(pr[PR_GRAVITY], pr[PR_GRAVITY + 1u], pr[PR_GRAVITY + 2u]) * mass;
    }
    var ts = vec3<real>(real(0.0));
    var k_bond = real(0.0);
    // Bonded partners (intact, or broken this very step), excluded from contacts.
    var partners: array<u32, 16>;
    var n_partners = 0u;
    var many_partners = false;
    let a0 = badj[i];
    let a1 = badj[i + 1u];
    for (var a = a0; a < a1; a++) {
        let e = badj[n + 1u + a];
        let b = e >> 1u;
        let o = vec3<real>(bout[6u * b], bout[6u * b + 1u], bout[6u * b + 2u]);
        if ((e & 1u) == 0u) {
            fs = fs + o;
        } else {
            fs = fs - o;
        }
        ts = ts + vec3<real>(bout[6u * b + 3u], bout[6u * b + 4u], bout[6u * b + 5u]) * r;
        let bs = bstat[b];
        if ((bs & BROKEN) == 0u) {
            let c = bij[3u * b + 2u];
            k_bond += k_n0(c) + cl(c, KS);
        }
        if ((bs & BROKEN) == 0u || (bs & JUST_BROKEN) != 0u) {
            var other = bij[3u * b];
            if ((e & 1u) == 0u) {
                other = bij[3u * b + 1u];
            }
            if (n_partners < 16u) {
                partners[n_partners] = other;
                n_partners++;
            } else {
                many_partners = true;
            }
        }
    }
    var k_sum = real(0.0);
    var near = false;
    let K = pu[PU_SLOTS_K];
    let par = atomicLoad(&simu[SIMU_STEPS]) & 1u;
    let old_base = (1u - par) * n * K + i * K;
    let new_base = par * n * K + i * K;
    let old_count = scount[(1u - par) * n + i];
    var n_new = 0u;
    if (pu[PU_CONTACTS] != 0u) {
        let xi = pos3(i);
        let ci = cell_of(xi);
        let half_skin = real(0.5) * pr[PR_SKIN];
        var cand: array<u32, 32>;
        var n_cand = 0u;
        for (var dz = -1; dz <= 1; dz++) {
            for (var dy = -1; dy <= 1; dy++) {
                for (var dx = -1; dx <= 1; dx++) {
                    let c = ci + vec3<i32>(dx, dy, dz);
                    let bk = bucket_of(c);
                    for (var s = gstart[bk]; s < gstart[bk + 1u]; s++) {
                        let j = gitems[s];
                        if (j == i) {
                            continue;
                        }
                        let xj = pos3(j);
                        let cj = cell_of(xj);
                        if (any(cj != c)) {
                            continue;
                        }
                        if (inv_m == real(0.0) && pprop[4u * j + 2u] == real(0.0)) {
                            continue;
                        }
                        let d = xj - xi;
                        let sum_r = r + pprop[4u * j];
                        let d2 = dot3(d, d);
                        let reach = sum_r + half_skin;
                        if (d2 >= reach * reach) {
                            continue;
                        }
                        var bonded = false;
                        for (var q = 0u; q < n_partners; q++) {
                            if (partners[q] == j) {
                                bonded = true;
                            }
                        }
                        if (many_partners && !bonded) {
                            for (var a = a0; a < a1; a++) {
                                let e = badj[n + 1u + a];
                                let b = e >> 1u;
                                let bs = bstat[b];
                                let excluded = (bs & BROKEN) == 0u || (bs & JUST_BROKEN) != 0u;
                                if (excluded && (bij[3u * b] == j || bij[3u * b + 1u] == j)) {
                                    bonded = true;
                                }
                            }
                        }
                        if (bonded) {
                            continue;
                        }
                        near = true;
                        if (d2 < sum_r * sum_r) {
                            if (n_cand < MAX_CAND) {
                                cand[n_cand] = j;
                                n_cand++;
                            } else {
                                atomicOr(&simu[SIMU_FLAGS], 4u);
                            }
                        }
                    }
                }
            }
        }
        // Ascending partner order: the CPU's gather order (its pair list is sorted by (i, j)).
        for (var p = 1u; p < n_cand; p++) {
            let key = cand[p];
            var q = p;
            while (q > 0u && cand[q - 1u] > key) {
                cand[q] = cand[q - 1u];
                q--;
            }
            cand[q] = key;
        }
        let dt = sim[SIM_DT_DRIFT];
        for (var p = 0u; p < n_cand; p++) {
            let j = cand[p];
            let rj = pprop[4u * j];
            let sum_r = r + rj;
            let kin = kinematics(i, j, real(0.0), false, sum_r);
            let delta = sum_r - kin.dist;
            var xi_old = vec3<real>(real(0.0));
            for (var q = 0u; q < old_count; q++) {
                if (sid[old_base + q] == j) {
                    let o = 3u * (old_base + q);
                    xi_old = vec3<real>(sxi[o], sxi[o + 1u], sxi[o + 2u]);
                }
            }
            let xi_rot = carry_spring(xi_old, i, j, kin.ai, kin.aj, dt);
            let law = pmat[i] * pu[PU_MATERIALS] + pmat[j];
            let m_eff = real(1.0) / (inv_m + pprop[4u * j + 2u]);
            let r_eff = (real(2.0) * r) * (real(2.0) * rj) / (real(2.0) * (real(2.0) * r + real(2.0) * rj));
            let cf = contact_force(law, delta, r_eff, m_eff, -kin.v_n, kin.v_t, xi_rot);
            let f_i = kin.n * (-cf.f_n) + cf.f_t;
            fs = fs + f_i;
            ts = ts + (cross3(kin.n, f_i) * (kin.dist / sum_r)) * r;
            k_sum += cf.k_tangent;
            if (n_new < K) {
                sid[new_base + n_new] = j;
                let o = 3u * (new_base + n_new);
                sxi[o] = cf.xi.x;
                sxi[o + 1u] = cf.xi.y;
                sxi[o + 2u] = cf.xi.z;
                n_new++;
            } else {
                atomicOr(&simu[SIMU_FLAGS], 4u);
            }
        }
    }
    scount[par * n + i] = n_new;
    var near_wall = false;
    let nw = pu[PU_WALLS];
    if (pu[PU_CONTACTS] != 0u && inv_m != real(0.0)) {
        let nm = pu[PU_MATERIALS];
        let slots = max(nw, 1u);
        for (var wk = 0u; wk < nw; wk++) {
            // The (wall, material) laws follow the nm x nm pair laws.
            let law = nm * nm + wk * nm + pmat[i];
            let wp = vec3<real>(walls[6u * wk], walls[6u * wk + 1u], walls[6u * wk + 2u]);
            let wn = vec3<real>(walls[6u * wk + 3u], walls[6u * wk + 4u], walls[6u * wk + 5u]);
            let x = pos3(i);
            let gap = dot3(x - wp, wn);
            let o = 3u * (i * slots + wk);
            near_wall = near_wall || gap < r + pr[PR_SKIN];
            if (gap >= r) {
                wall_xi[o] = real(0.0);
                wall_xi[o + 1u] = real(0.0);
                wall_xi[o + 2u] = real(0.0);
                continue;
            }
            let hit = wall_contact(i, law, wn, gap, r, inv_m, o, sim[SIM_DT_DRIFT]);
            wall_xi[o] = hit.xi.x;
            wall_xi[o + 1u] = hit.xi.y;
            wall_xi[o + 2u] = hit.xi.z;
            fs = fs + hit.f;
            ts = ts + hit.t;
            k_sum += hit.k_tangent;
        }
    }
    frc_set(i, fs);
    trq_set(i, ts);
    if (pu[PU_CONTACTS] != 0u && (near || near_wall)) {
        atomicOr(&simu[SIMU_FLAGS], 1u);
    }
    var ratio = real(INF);
    if (inv_m != real(0.0)) {
        var k = k_sum / pr[PR_GC2];
        if (pu[PU_BOND_MODE] != 0u) {
            k += k_bond / pr[PR_GB2];
        }
        if (k != real(0.0)) {
            ratio = real(1.0) / (inv_m * k);
        }
    }
    red[i] = ratio;
}

// ---- DetermineDt ------------------------------------------------------------------------------------
var<workgroup> red_a: array<real, 256>;
var<workgroup> red_b: array<real, 256>;
var<workgroup> red_c: array<real, 256>;

@compute @workgroup_size(WG)
fn determine_dt(@builtin(local_invocation_id) lid: vec3<u32>) {
    if (halted()) {
        return;
    }
    let n = pu[PU_N];
    let m = pu[PU_BONDS];
    var lo_ratio = real(INF);
    var hi_speed = real(0.0);
    var hi_rate = real(0.0);
    for (var k = lid.x; k < n; k += WG) {
        lo_ratio = min(lo_ratio, red[k]);
        hi_speed = max(hi_speed, red[n + k]);
    }
    if (pu[PU_BOND_MODE] == 2u) {
        for (var k = lid.x; k < m; k += WG) {
            hi_rate = max(hi_rate, red[2u * n + k]);
        }
    }
    red_a[lid.x] = lo_ratio;
    red_b[lid.x] = hi_speed;
    red_c[lid.x] = hi_rate;
    workgroupBarrier();
    for (var off = WG / 2u; off > 0u; off = off / 2u) {
        if (lid.x < off) {
            red_a[lid.x] = min(red_a[lid.x], red_a[lid.x + off]);
            red_b[lid.x] = max(red_b[lid.x], red_b[lid.x + off]);
            red_c[lid.x] = max(red_c[lid.x], red_c[lid.x + off]);
        }
        workgroupBarrier();
    }
    if (lid.x != 0u) {
        return;
    }
    let elastic = sqrt(red_a[0]);
    let v_max = sqrt(red_b[0]);
    let near = (atomicAnd(&simu[SIMU_FLAGS], ~1u) & 1u) != 0u;
    sim[SIM_ELASTIC] = elastic;
    atomicStore(&simu[SIMU_NEAR], select(0u, 1u, near));
    var dt: real;
    var limit: u32;
    if (pr[PR_FIXED_DT] > real(0.0)) {
        dt = pr[PR_FIXED_DT];
        limit = 4u;
        if (dt > elastic) {
            atomicAdd(&simu[SIMU_FIXED_VIOLATIONS], 1u);
        }
    } else {
        dt = pr[PR_DT_MAX];
        limit = 3u;
        if (near && v_max > real(0.0) && pr[PR_HERTZ_TIME] > real(0.0)) {
            let dt_c = pr[PR_CONTACT_FRACTION] * pr[PR_HERTZ_TIME] * powr(real(2.0) * v_max, real(-0.2));
            if (dt_c < dt) {
                dt = dt_c;
                limit = 2u;
            }
        }
        let dt_e = pr[PR_ELASTIC_SAFETY] * elastic;
        if (dt_e < dt) {
            dt = dt_e;
            limit = 0u;
        }
        if (pu[PU_BOND_MODE] == 2u && red_c[0] > real(0.0)) {
            let dt_t = pr[PR_TENSILE_FRACTION] / sqrt(red_c[0]);
            if (dt_t < dt) {
                dt = dt_t;
                limit = 1u;
            }
        }
    }
    let rest = time_rest();
    var landing = false;
    if (rest <= dt) {
        dt = rest;
        limit = 5u;
        landing = true;
        atomicStore(&simu[SIMU_HALT_PENDING], 1u);
    }
    sim[SIM_DT] = dt;
    sim[SIM_KICK] = real(0.5) * (sim[SIM_DT_DRIFT] + dt);
    sim[SIM_DT_DRIFT] = dt;
    time_advance(dt);
    if (landing) {
        // A landing step ends exactly on its target, as on the CPU.
        sim[SIM_TIME] = sim[SIM_T_END];
        sim[SIM_TIME_LO] = real(0.0);
    }
    sim[SIM_DT_MIN] = min(sim[SIM_DT_MIN], dt);
    sim[SIM_DT_MAX_SEEN] = max(sim[SIM_DT_MAX_SEEN], dt);
    atomicAdd(&simu[SIMU_STEPS], 1u);
    atomicStore(&simu[SIMU_LAST_LIMIT], limit);
    atomicAdd(&simu[SIMU_LIMITED + limit], 1u);
}

// ---- MoveParticles ------------------------------------------------------------------------------------
@compute @workgroup_size(WG)
fn move_particles(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = pu[PU_N];
    if (i >= n || halted()) {
        return;
    }
    let dt = sim[SIM_DT];
    let kick = sim[SIM_KICK];
    let im = pprop[4u * i + 2u];
    if (im == real(0.0)) {
        pos_set(i, pos3(i) + vel3(i) * dt);
        red[n + i] = real(0.0);
        return;
    }
    let v_new = vel3(i) + frc3(i) * (im * kick);
    let w_new = omg3(i) + trq3(i) * (pprop[4u * i + 3u] * kick);
    let x_new = pos3(i) + v_new * dt;
    let bad = !(all(abs(x_new) <= vec3<real>(real(MAXR))) && all(abs(v_new) <= vec3<real>(real(MAXR))) && all(abs(w_new) <= vec3<real>(real(MAXR))));
    if (bad) {
        atomicOr(&simu[SIMU_FLAGS], 2u);
        atomicMin(&simu[SIMU_FIRST_BAD], i);
        // The run stops at this step (the host reports it), as the CPU's does.
        atomicStore(&simu[SIMU_HALT_PENDING], 1u);
    }
    // engine::guard::step_too_long: half its radius in one step while it interacts.
    let interacting = pu[PU_BOND_MODE] != 0u || atomicLoad(&simu[SIMU_NEAR]) != 0u;
    let reach = real(STEP_LIMIT) * pprop[4u * i];
    if (interacting && dot3(v_new, v_new) * dt * dt > reach * reach) {
        atomicOr(&simu[SIMU_FLAGS], 8u);
        atomicMin(&simu[SIMU_FIRST_FAST], i);
        atomicStore(&simu[SIMU_HALT_PENDING], 1u);
    }
    if (pu[PU_EXTERNAL] != 0u) {
        // The CPU's f_app . v_{n+1/2} dt, kept per particle (summed on the host).
        let f = vec3<real>(fapp[3u * i], fapp[3u * i + 1u], fapp[3u * i + 2u]);
        wext[i] = wext[i] + dot3(f, v_new) * dt;
    }
    pos_set(i, x_new);
    vel_set(i, v_new);
    omg_set(i, w_new);
    red[n + i] = dot3(v_new, v_new);
}

// ---- Loads (crate::loads): the applied external force, fext plus every load ------------------------
// loads::table_eval: xs at ldat[base .. base + n], ys at ldat[base + n .. base + 2 n].
fn table_eval(base: u32, n: u32, s: real) -> real {
    if (s <= ldat[base]) {
        return ldat[base + n];
    }
    if (s >= ldat[base + n - 1u]) {
        return ldat[base + 2u * n - 1u];
    }
    var k = 1u;
    while (ldat[base + k] < s) {
        k++;
    }
    let w = (s - ldat[base + k - 1u]) / (ldat[base + k] - ldat[base + k - 1u]);
    return ldat[base + n + k - 1u] + w * (ldat[base + n + k] - ldat[base + n + k - 1u]);
}

// loads::schedule_time
fn schedule_time(t: real, period: real) -> real {
    if (period > real(0.0)) {
        return t - floor(t / period) * period;
    }
    return t;
}

// physics::stream_function::StreamFunctionWave::elevation_at: sum E_j cos(j th), E_j at
// ldat[q + 13 + nt + j - 1], cos(j th) by the recurrence of the CPU.
fn stream_eta(q: u32, nt: u32, th: real) -> real {
    let sc1 = sin_cos_r(th);
    var sj = real(0.0);
    var cj = real(1.0);
    var eta = real(0.0);
    for (var j = 0u; j < nt; j++) {
        let sn = sj * sc1.y + cj * sc1.x;
        cj = cj * sc1.y - sj * sc1.x;
        sj = sn;
        eta = eta + ldat[q + 13u + nt + j] * cj;
    }
    return eta;
}

// physics::stream_function::StreamFunctionWave::kinematics_under: (u, w, du/dt, dw/dt) at
// phase th, height z over the level, under the surface `surf`; v_j at ldat[q + 13 + j - 1],
// the mean current at ldat[q + 12].
fn stream_kin(q: u32, nt: u32, th: real, z: real, surf: real) -> vec4<real> {
    let k = ldat[q + 1u];
    let om = ldat[q + 2u];
    let h = ldat[q + 3u];
    let y = max(min(z, surf) + h, real(0.0));
    let e1 = exp_r(k * (y - h));
    let f1 = exp_r(-k * (y + h));
    let g1 = exp_r(real(-2.0) * k * h);
    let sc1 = sin_cos_r(th);
    var ej = real(1.0);
    var fj = real(1.0);
    var gj = real(1.0);
    var sj = real(0.0);
    var cj = real(1.0);
    var out = vec4<real>(ldat[q + 12u], real(0.0), real(0.0), real(0.0));
    for (var jm = 0u; jm < nt; jm++) {
        let j = real(jm + 1u);
        let v = ldat[q + 13u + jm];
        ej = ej * e1;
        fj = fj * f1;
        gj = gj * g1;
        let sn = sj * sc1.y + cj * sc1.x;
        cj = cj * sc1.y - sj * sc1.x;
        sj = sn;
        let den = real(1.0) + gj;
        let sh = (ej - fj) / den;
        let ch = (ej + fj) / den;
        out.x = out.x + v * ch * cj;
        out.y = out.y - v * sh * sj;
        out.z = out.z - om * j * v * ch * sj;
        out.w = out.w - om * j * v * sh * cj;
    }
    return out;
}

// loads::FlowTerms::force: the wave before its wall (physics::waves::LinearWave's elevation
// and kinematics, or physics::stream_function::StreamFunctionWave::at's where ldat[q + 11],
// its number of terms, is above 0) and the Morison force (physics::waves::morison_force) at
// one particle; `fac` is the schedule's factor (the surface rises with it), `gam` the
// attenuation times it, `t` the load's own time. Constants at ldat[q..q + 13]:
// a, k, omega, h, R, x_w, level, rho, C_D, C_M, 1 / sinh(kh), N, mean current; then the
// stream function's N velocity and N elevation coefficients.
fn flow_force(q: u32, dir: vec3<real>, fac: real, gam: real, area: real, vol: real, x: vec3<real>, v: vec3<real>, t: real) -> vec3<real> {
    let amp = ldat[q];
    let k = ldat[q + 1u];
    let om = ldat[q + 2u];
    let h = ldat[q + 3u];
    let r = ldat[q + 4u];
    let xi = (x.x * dir.x + x.y * dir.y) - ldat[q + 5u];
    let z = x.z - ldat[q + 6u];
    let nt = u32(ldat[q + 11u]);
    var u = real(0.0);
    var w = real(0.0);
    var du = real(0.0);
    var dw = real(0.0);
    if (nt > 0u) {
        let hp = real(1.5707963267948966);
        let ti = om * t - k * xi - hp;
        let tr = om * t + k * xi - hp;
        let eta_i = stream_eta(q, nt, ti);
        var eta = eta_i;
        var kin = stream_kin(q, nt, ti, z, eta_i);
        if (r != real(0.0)) {
            let eta_r = stream_eta(q, nt, tr);
            eta = eta_i + r * eta_r;
            let kr = stream_kin(q, nt, tr, z, eta_r);
            kin = vec4<real>(kin.x - r * kr.x, kin.y + r * kr.y, kin.z - r * kr.z, kin.w + r * kr.w);
        }
        if (z > fac * eta) {
            return vec3<real>(real(0.0), real(0.0), real(0.0));
        }
        u = kin.x;
        w = kin.y;
        du = kin.z;
        dw = kin.w;
    } else {
        let sci = sin_cos_r(om * t - k * xi);
        let scr = sin_cos_r(om * t + k * xi);
        if (z > fac * amp * (sci.x + r * scr.x)) {
            return vec3<real>(real(0.0), real(0.0), real(0.0));
        }
        let zz = clamp(z, -h, real(0.0));
        let e = exp_r(k * (zz + h));
        let c = real(0.5) * (e + real(1.0) / e) * ldat[q + 10u];
        let s = real(0.5) * (e - real(1.0) / e) * ldat[q + 10u];
        u = amp * om * c * (sci.x - r * scr.x);
        w = amp * om * s * (sci.y + r * scr.y);
        du = amp * om * om * c * (sci.y - r * scr.y);
        dw = -amp * om * om * s * (sci.x + r * scr.x);
    }
    let u_w = vec3<real>(gam * u * dir.x, gam * u * dir.y, gam * w);
    let a_w = vec3<real>(gam * du * dir.x, gam * du * dir.y, gam * dw);
    let rel = u_w - v;
    let speed = sqrt(rel.x * rel.x + rel.y * rel.y + rel.z * rel.z);
    let rho = ldat[q + 7u];
    return rel * (real(0.5) * rho * ldat[q + 8u] * area * speed) + a_w * (rho * ldat[q + 9u] * vol);
}

@compute @workgroup_size(WG)
fn apply_loads(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = pu[PU_N];
    if (i >= n || halted()) {
        return;
    }
    let t = time_now();
    let z = pos[3u * i + 2u];
    var f = vec3<real>(fext[3u * i], fext[3u * i + 1u], fext[3u * i + 2u]);
    for (var l = 0u; l < pu[PU_LOADS]; l++) {
        let o = u32(ldat[1u + l]);
        let np = u32(ldat[o + 3u]);
        let ns = u32(ldat[o + 4u]);
        // The load's own clock (loads::Schedule::local_time): off before its start.
        let tl = t - ldat[o + 6u];
        if (np == 0u) {
            // A flow load (loads::FlowTerms): the schedule, 13 constants, the stream function's
            // 2 N coefficients, then per particle.
            let sched = o + 7u;
            let q = sched + 2u * ns;
            let base = q + 13u + 2u * u32(ldat[q + 11u]);
            let a = ldat[base + i];
            let vol = ldat[base + n + i];
            if (a > real(0.0) || vol > real(0.0)) {
                var factor = real(0.0);
                if (tl >= real(0.0)) {
                    factor = table_eval(sched, ns, schedule_time(tl, ldat[o + 5u]));
                }
                let dir = vec3<real>(ldat[o], ldat[o + 1u], ldat[o + 2u]);
                f = f + flow_force(q, dir, factor, factor * ldat[base + 2u * n + i], a, vol, pos3(i), vel3(i), tl);
            }
            continue;
        }
        let prof = o + 7u;
        let sched = prof + 2u * np;
        let a = ldat[sched + 2u * ns + i];
        if (a > real(0.0) && tl >= real(0.0)) {
            let factor = table_eval(sched, ns, schedule_time(tl, ldat[o + 5u]));
            let mag = factor * table_eval(prof, np, z) * a;
            f = f + vec3<real>(ldat[o], ldat[o + 1u], ldat[o + 2u]) * mag;
        }
    }
    fapp[3u * i] = f.x;
    fapp[3u * i + 1u] = f.y;
    fapp[3u * i + 2u] = f.z;
}

// ---- Law probe (tests/gpu_laws.rs): the pure laws on a table of inputs ------------------------------
// ldat[0] rows; row r is 12 reals at ldat[1 + 12 r]: a kind, then the arguments. Its 8 results
// go to red[8 r ..]. Kinds: 0 popovics(q_n) of class 0; 1 softening_alpha; 2 mc_capacity;
// 3 contact_force with law 0 (delta, r_eff, m_eff, v_n, v_t, xi -> f_n, f_t, xi, k_tangent);
// 4 rotate_spring(xi, n); 5 powr(x, n); 6 table_eval of the table stored after the rows;
// 7 schedule_time(t, period); 8 normal_force(q_n, q_tmax) and cohesion_factor(q_tmax) of class 1.
@compute @workgroup_size(WG)
fn probe_laws(@builtin(global_invocation_id) gid: vec3<u32>) {
    let r = gid.x;
    let rows = u32(ldat[0]);
    if (r >= rows) {
        return;
    }
    let a = 1u + 12u * r;
    let kind = u32(ldat[a]);
    var out = array<real, 8>(real(0.0), real(0.0), real(0.0), real(0.0), real(0.0), real(0.0), real(0.0), real(0.0));
    let v1 = vec3<real>(ldat[a + 5u], ldat[a + 6u], ldat[a + 7u]);
    let v2 = vec3<real>(ldat[a + 8u], ldat[a + 9u], ldat[a + 10u]);
    if (kind == 8u) {
        out[0] = normal_force(ldat[a + 1u], ldat[a + 2u], law_of(1u, real(0.0)));
        out[1] = cohesion_factor(ldat[a + 2u], cl(1u, QT), cl(1u, QU));
    } else if (kind == 0u) {
        out[0] = popovics(ldat[a + 1u], 0u);
    } else if (kind == 1u) {
        out[0] = softening_alpha(ldat[a + 1u], ldat[a + 2u], ldat[a + 3u], ldat[a + 4u]);
    } else if (kind == 2u) {
        out[0] = mc_capacity(ldat[a + 1u], ldat[a + 2u], ldat[a + 3u], ldat[a + 4u], ldat[a + 5u]);
    } else if (kind == 3u) {
        let c = contact_force(0u, ldat[a + 1u], ldat[a + 2u], ldat[a + 3u], ldat[a + 4u], v1, v2);
        out[0] = c.f_n;
        out[1] = c.f_t.x;
        out[2] = c.f_t.y;
        out[3] = c.f_t.z;
        out[4] = c.xi.x;
        out[5] = c.xi.y;
        out[6] = c.xi.z;
        out[7] = c.k_tangent;
    } else if (kind == 4u) {
        let v = rotate_spring(vec3<real>(ldat[a + 1u], ldat[a + 2u], ldat[a + 3u]), v1);
        out[0] = v.x;
        out[1] = v.y;
        out[2] = v.z;
    } else if (kind == 5u) {
        out[0] = powr(ldat[a + 1u], ldat[a + 2u]);
    } else if (kind == 6u) {
        let base = 1u + 12u * rows;
        out[0] = table_eval(base + 1u, u32(ldat[base]), ldat[a + 1u]);
    } else if (kind == 7u) {
        out[0] = schedule_time(ldat[a + 1u], ldat[a + 2u]);
    }
    for (var k = 0u; k < 8u; k++) {
        red[8u * r + k] = out[k];
    }
}

// ---- Energy and wall forces, reduced on the GPU ---------------------------------------------------
// The energy probe (GpuEngine::energy): x_n, v_n, w_n and wext_n are copied into scratch, one
// step is taken, then `energy_terms` writes each particle's terms and `reduce_columns` sums
// them per workgroup. The wall forces: `wall_force_terms` and `reduce_columns`.

// physics::bond::popovics_series: sum_j (-y)^j x^2 / (2 + j N) for y <= 1/4.
fn popovics_series(x: real, y: real, n: real) -> real {
    var sum = real(0.0);
    var term = real(1.0);
    var j = real(0.0);
    for (var k = 0u; k < 64u; k++) {
        if (term == real(0.0) || abs(term) <= real(1e-17) * abs(sum)) {
            break;
        }
        sum += term / (real(2.0) + j * n);
        term = term * (-y);
        j += real(1.0);
    }
    return x * x * sum;
}

fn popovics_g(t: real, n: real) -> real {
    return t * n / (n - real(1.0) + powr(t, n));
}

// physics::bond::popovics_energy: the work of eq 5 on one side of the origin up to u >= 0
// (the series while y <= 1/4, 4-point-pair Gauss-Legendre panels beyond).
fn popovics_energy(u: real, f_p: real, q_p: real, n: real) -> real {
    let x = u / q_p;
    let y = powr(x, n) / (n - real(1.0));
    if (y <= real(0.25)) {
        return f_p * q_p * n / (n - real(1.0)) * popovics_series(x, y, n);
    }
    let x0 = powr(real(0.25) * (n - real(1.0)), real(1.0) / n);
    let gx = array<real, 4>(real(0.183434642495650), real(0.525532409916329), real(0.796666477413627), real(0.960289856497536));
    let gw = array<real, 4>(real(0.362683783378362), real(0.313706645877887), real(0.222381034453374), real(0.101228536290376));
    var lo = array<real, 2>(x0, x);
    var hi = array<real, 2>(x, x);
    if (x0 < real(1.0) && x > real(1.0)) {
        hi[0] = real(1.0);
        lo[1] = real(1.0);
    }
    var quad = real(0.0);
    for (var side = 0u; side < 2u; side++) {
        let a0 = lo[side];
        let b0 = hi[side];
        if (b0 <= a0) {
            continue;
        }
        let panels = max(ceil(n * lnr(b0 / a0) / lnr(real(4.0))), real(1.0));
        let ratio = powr(b0 / a0, real(1.0) / panels);
        var a = a0;
        let np = u32(panels);
        for (var p = 0u; p < np; p++) {
            var b = a * ratio;
            if (p + 1u == np) {
                b = b0;
            }
            let mid = real(0.5) * (a + b);
            let half = real(0.5) * (b - a);
            for (var k = 0u; k < 4u; k++) {
                quad += half * gw[k] * (popovics_g(mid + half * gx[k], n) + popovics_g(mid - half * gx[k], n));
            }
            a = b;
        }
    }
    return f_p * q_p * (n / (n - real(1.0)) * popovics_series(x0, real(0.25), n) + quad);
}

// engine::interact::bond_energy_at: bond b's recoverable energy at normal displacement q_n.
fn bond_energy(b: u32, q_n: real) -> real {
    let c = bij[3u * b + 2u];
    let qe = vec3<real>(bst[BST * b], bst[BST * b + 1u], bst[BST * b + 2u]);
    if (pu[PU_BOND_MODE] == 2u && cl(c, FRAC) != real(0.0)) {
        let q_tmax = bst[BST * b + 5u];
        let l = law_of(c, bst[BST * b + 6u]);
        let shear = real(0.5) * cl(c, KS) * dot3(qe, qe);
        if (l.qu > real(0.0) && q_n < real(0.0) && q_tmax > l.qt) {
            let u = -q_n;
            return real(0.5) * tension_force(u, q_tmax, l) * u + shear;
        }
        if (q_n >= real(0.0)) {
            return popovics_energy(q_n, l.fc, l.qc, l.nc) + shear;
        }
        return popovics_energy(-q_n, l.ft, l.qt, l.nt) + shear;
    }
    return real(0.5) * k_n0(c) * q_n * q_n + real(0.5) * cl(c, KS) * dot3(qe, qe);
}

fn before3(k: u32, i: u32) -> vec3<real> {
    let o = 3u * (k * pu[PU_N] + i);
    return vec3<real>(scratch[o], scratch[o + 1u], scratch[o + 2u]);
}

// Particle i's energy terms at t_n (the CPU's step_with_energy): the kinetic energy
// m v_n . v_{n+1/2} / 2 (and the spin's), gravity's potential, the external work so far, the
// bonds it is the first particle of, and its contacts with higher-numbered particles and
// with the walls, at x_n with the springs the step wrote.
@compute @workgroup_size(WG)
fn energy_terms(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = pu[PU_N];
    if (i >= n) {
        return;
    }
    let x0 = before3(0u, i);
    let r = pprop[4u * i];
    let mass = pprop[4u * i + 1u];
    var kinetic = real(0.0);
    var gravity = real(0.0);
    if (pprop[4u * i + 2u] != real(0.0)) {
        let inertia = real(0.4) * mass * r * r;
        kinetic = real(0.5) * (mass * dot3(before3(1u, i), vel3(i)) + inertia * dot3(before3(2u, i), omg3(i)));
        let g = vec3<real>(pr[PR_GRAVITY], pr[PR_GRAVITY + 1u], pr[PR_GRAVITY + 2u]);
        gravity = -mass * dot3(g, x0);
    }
    let ext_work = scratch[9u * n + i];
    var bond = real(0.0);
    if (pu[PU_BOND_MODE] != 0u) {
        for (var a = badj[i]; a < badj[i + 1u]; a++) {
            let e = badj[n + 1u + a];
            let b = e >> 1u;
            if ((e & 1u) != 0u || (bstat[b] & BROKEN) != 0u) {
                continue;
            }
            let j = bij[3u * b + 1u];
            bond += bond_energy(b, cl(bij[3u * b + 2u], L0) - norm3(before3(0u, j) - x0));
        }
    }
    var contact = real(0.0);
    if (pu[PU_CONTACTS] != 0u) {
        let K = pu[PU_SLOTS_K];
        let par = pu[PU_RA_PARITY];
        let base = par * n * K + i * K;
        for (var q = 0u; q < scount[par * n + i]; q++) {
            let j = sid[base + q];
            // Each pair is at both particles: counted at the lower index.
            if (j < i) {
                continue;
            }
            let rj = pprop[4u * j];
            let delta = r + rj - norm3(before3(0u, j) - x0);
            if (delta > real(0.0)) {
                let law = pmat[i] * pu[PU_MATERIALS] + pmat[j];
                let r_eff = (real(2.0) * r) * (real(2.0) * rj) / (real(2.0) * (real(2.0) * r + real(2.0) * rj));
                let o = 3u * (base + q);
                contact += contact_energy(law, delta, r_eff, vec3<real>(sxi[o], sxi[o + 1u], sxi[o + 2u]));
            }
        }
        let nw = pu[PU_WALLS];
        let nm = pu[PU_MATERIALS];
        for (var wk = 0u; wk < nw; wk++) {
            let wp = vec3<real>(walls[6u * wk], walls[6u * wk + 1u], walls[6u * wk + 2u]);
            let wn = vec3<real>(walls[6u * wk + 3u], walls[6u * wk + 4u], walls[6u * wk + 5u]);
            let delta = r - dot3(x0 - wp, wn);
            if (delta > real(0.0)) {
                let o = 3u * (i * max(nw, 1u) + wk);
                let xi = vec3<real>(wall_xi[o], wall_xi[o + 1u], wall_xi[o + 2u]);
                contact += contact_energy(nm * nm + wk * nm + pmat[i], delta, (real(2.0) * r) * real(0.5), xi);
            }
        }
    }
    let t = pu[PU_RA_BASE] + E_TERMS * i;
    scratch[t] = kinetic;
    scratch[t + 1u] = gravity;
    scratch[t + 2u] = ext_work;
    scratch[t + 3u] = bond;
    scratch[t + 4u] = contact;
}

// The force particle i exerts on every wall at the current state (the contact law with the
// springs as they stand, not advanced): 3 terms per wall (engine::interact::wall_forces_at).
@compute @workgroup_size(WG)
fn wall_force_terms(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let n = pu[PU_N];
    if (i >= n) {
        return;
    }
    let nw = pu[PU_WALLS];
    let nm = pu[PU_MATERIALS];
    let r = pprop[4u * i];
    let inv_m = pprop[4u * i + 2u];
    for (var wk = 0u; wk < nw; wk++) {
        var f = vec3<real>(real(0.0));
        let wp = vec3<real>(walls[6u * wk], walls[6u * wk + 1u], walls[6u * wk + 2u]);
        let wn = vec3<real>(walls[6u * wk + 3u], walls[6u * wk + 4u], walls[6u * wk + 5u]);
        let gap = dot3(pos3(i) - wp, wn);
        if (inv_m != real(0.0) && gap < r) {
            let hit = wall_contact(i, nm * nm + wk * nm + pmat[i], wn, gap, r, inv_m, 3u * (i * nw + wk), real(0.0));
            f = hit.f * (-real(1.0));
        }
        let o = 3u * (i * nw + wk);
        scratch[o] = f.x;
        scratch[o + 1u] = f.y;
        scratch[o + 2u] = f.z;
    }
}

// Sums PU_RA_COLS columns of PU_RA_ROWS rows (row-major in scratch from PU_RA_BASE) per
// workgroup of WG rows, into scratch[PU_RA_SUMS + group * cols + col]; the host adds the
// groups' sums.
@compute @workgroup_size(WG)
fn reduce_columns(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let rows = pu[PU_RA_ROWS];
    let cols = pu[PU_RA_COLS];
    let row = wid.x * WG + lid.x;
    for (var c = 0u; c < cols; c++) {
        var v = real(0.0);
        if (row < rows) {
            v = scratch[pu[PU_RA_BASE] + row * cols + c];
        }
        red_a[lid.x] = v;
        workgroupBarrier();
        for (var s = WG / 2u; s > 0u; s = s / 2u) {
            if (lid.x < s) {
                red_a[lid.x] = red_a[lid.x] + red_a[lid.x + s];
            }
            workgroupBarrier();
        }
        if (lid.x == 0u) {
            scratch[pu[PU_RA_SUMS] + wid.x * cols + c] = red_a[0];
        }
        workgroupBarrier();
    }
}
