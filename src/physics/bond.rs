//! Concrete bond law of Katsuki & Haraki (2009), as used by the paper (eqs 5-13): a Popovics
//! normal spring in tension and compression and a Mohr-Coulomb shear spring with softening.
//!
//! Conventions: the normal displacement `q_n` is positive in compression (L0 - distance), the
//! normal force `f_n` is positive in compression.
//!
//! Past the tensile peak the paper's eq 5 descends with a shape fixed by N_t and a bond length
//! L0, so the work to break a bond, and with it the energy a crack dissipates per area, grows with
//! the particle size. By default the descending branch is replaced by a linear softening whose
//! area is the bond's share of the concrete's fracture energy G_f ([`tension_force`]), with
//! damage memory (unloading along the secant), and the cohesion of eq 8 falls with the remaining
//! tensile capacity (the tension-shear interaction, [`cohesion_factor`]). `q_u = 0` in the bond
//! parameters keeps eq 5 as printed. The shear spring is an elastic displacement
//! vector `q_e` (j relative to i); plastic slip accumulates in the scalar `q_sp` (eq 12), so that
//! for monotonic loading the total shear displacement is q_s = q_sy + q_sp as in the paper.

use crate::real::{add, norm, scale, Real, V3};

/// Bond status bits (persistent: once set, never cleared, except [`status::DORMANT`]).
pub mod status {
    /// Tension past the peak (|q_n| > q_t).
    pub const FAILED_TENSION: u8 = 1;
    /// Compression past the peak (q_n > q_c).
    pub const FAILED_COMPRESSION: u8 = 2;
    /// Shear reached the Mohr-Coulomb criterion and is softening (eq 11).
    pub const FAILED_SHEAR: u8 = 4;
    /// Removed: the pair now interacts through the unbonded contact law.
    pub const BROKEN: u8 = 8;
    /// Not yet acting: a bond of a block that is still a rigid clump (rigid until loaded). It
    /// is cleared when the block turns deformable, and the bond starts unstressed from there.
    pub const DORMANT: u8 = 16;
    /// A bond that a step does not evaluate: broken or dormant.
    pub const INACTIVE: u8 = BROKEN | DORMANT;
    /// Any failure bit.
    pub const FAILED: u8 = FAILED_TENSION | FAILED_COMPRESSION | FAILED_SHEAR;
    /// The bits reports count, in their order: tension, compression, shear, broken.
    pub const REPORTED: [u8; 4] = [FAILED_TENSION, FAILED_COMPRESSION, FAILED_SHEAR, BROKEN];

    /// Adds one bond's status to counts in the order of [`REPORTED`].
    pub fn count(counts: &mut [usize; 4], status: u8) {
        for (c, bit) in counts.iter_mut().zip(REPORTED) {
            if status & bit != 0 {
                *c += 1;
            }
        }
    }
}

/// Eqs 5-7: Popovics normal spring, f_n = f_max (q/q_max) N / (N - 1 + |q/q_max|^N) with
/// (f_max, q_max, N) = (f_c, q_c, N_c) for q_n >= 0 (compression) and (f_t, q_t, N_t) in tension.
/// Returns the force (compression positive).
#[inline(always)]
pub fn popovics<T: Real>(q_n: T, f_c: T, q_c: T, n_c: T, f_t: T, q_t: T, n_t: T) -> T {
    if q_n >= T::zero() {
        popovics_pow(q_n / q_c, f_c, n_c).0
    } else {
        -popovics_tension(-q_n, f_t, q_t, n_t)
    }
}

/// Eq 5 in tension as a magnitude: the force of a bond opened by `u` >= 0.
#[inline(always)]
pub fn popovics_tension<T: Real>(u: T, f_t: T, q_t: T, n_t: T) -> T {
    popovics_pow(u / q_t, f_t, n_t).0
}

/// Eq 5 at x = |q / q_max| >= 0 as a magnitude, with the power x^N it took (the elastic
/// energy of [`popovics_energy_with`] needs the same power).
#[inline(always)]
fn popovics_pow<T: Real>(x: T, f_max: T, n: T) -> (T, T) {
    let x_n = x.powf(n);
    (f_max * x * n / (n - T::one() + x_n), x_n)
}

/// Tensile force magnitude (>= 0) of a bond opened by `u` = -q_n >= 0 whose largest opening so
/// far is `u_max` (>= u on the envelope).
///
/// With `q_u > 0` (the default), the envelope is eq 5 up to the peak (q_t, f_t), then a linear
/// softening to zero force at q_u = q_t + w_c, so the work done past the peak is f_t w_c / 2, the
/// bond's share of the fracture energy (see `Material::bond_params`); once past the peak, a bond
/// unloads and reloads along the secant to the origin, f = f_env(u_max) u / u_max, so the energy
/// taken by the softening is not given back. With `q_u = 0`, eq 5 as printed (an elastic curve,
/// no memory).
#[inline(always)]
pub fn tension_force<T: Real>(u: T, u_max: T, f_t: T, q_t: T, n_t: T, q_u: T) -> T {
    tension_force_pow(u, u_max, f_t, q_t, n_t, q_u).0
}

/// [`tension_force`] with the power (u / q_t)^N_t where eq 5 was evaluated at `u` itself, NaN
/// where it was not (past the peak, on the softening or its secant).
#[inline(always)]
fn tension_force_pow<T: Real>(u: T, u_max: T, f_t: T, q_t: T, n_t: T, q_u: T) -> (T, T) {
    let eq5 = |x: T| popovics_pow(x / q_t, f_t, n_t);
    if q_u <= T::zero() {
        return eq5(u);
    }
    if u_max > q_t && u < u_max {
        let envelope = (f_t * (q_u - u_max) / (q_u - q_t)).max(T::zero());
        (envelope * u / u_max, T::nan())
    } else if u <= q_t {
        eq5(u)
    } else {
        ((f_t * (q_u - u) / (q_u - q_t)).max(T::zero()), T::nan())
    }
}

/// The normal force of a bond (compression positive): eq 5 in compression, [`tension_force`] in
/// tension.
#[inline(always)]
pub fn normal_force<T: Real>(p: &BondParams<T>, q_n: T, q_tmax: T) -> T {
    normal_force_pow(p, q_n, q_tmax).0
}

/// [`normal_force`] with the power |q_n / q_max|^N of eq 5 at q_n (NaN where eq 5 was not
/// evaluated at q_n).
#[inline(always)]
fn normal_force_pow<T: Real>(p: &BondParams<T>, q_n: T, q_tmax: T) -> (T, T) {
    if q_n >= T::zero() {
        popovics_pow(q_n / p.q_c, p.f_c, p.n_c)
    } else {
        let (f, x_n) = tension_force_pow(-q_n, q_tmax, p.f_t, p.q_t, p.n_t, p.q_u);
        (-f, x_n)
    }
}

/// The bond law at strain rate `rate` [1/s] (the largest the bond has seen while intact): the
/// tensile peak force, its displacement and the cohesion times fib MC2010's tensile dynamic
/// increase factor k_t, the compressive peak force and displacement times the compressive one
/// k_c (`physics::rate`). Each curve keeps its shape and its initial stiffness; the softening
/// keeps its crack opening w_c = q_u - q_t, so its energy grows with k_t as the strength does.
/// Unchanged when the bond has no rate effect.
#[inline(always)]
pub fn rate_scaled<T: Real>(p: &BondParams<T>, rate: T) -> BondParams<T> {
    if !p.rate_effect {
        return *p;
    }
    let kt = crate::physics::rate::dif_tension(rate);
    let kc = crate::physics::rate::dif_compression(rate);
    BondParams {
        f_t: p.f_t * kt,
        q_t: p.q_t * kt,
        q_u: if p.q_u > T::zero() {
            p.q_u + (kt - T::one()) * p.q_t
        } else {
            p.q_u
        },
        c0: p.c0 * kt,
        f_c: p.f_c * kc,
        q_c: p.q_c * kc,
        ..*p
    }
}

/// The tension-shear interaction: the fraction of the cohesion C_0 a bond keeps, the fraction of
/// its tensile strength its softening envelope still carries at its largest opening `q_tmax`
/// (1 up to the peak, falling linearly to 0 where the bond breaks). A crack that opens loses its
/// cohesion with its tensile capacity; with eq 5 as printed (`q_u = 0`) the cohesion is kept.
#[inline(always)]
pub fn cohesion_factor<T: Real>(q_tmax: T, q_t: T, q_u: T) -> T {
    if q_u <= T::zero() || q_tmax <= q_t {
        T::one()
    } else {
        ((q_u - q_tmax) / (q_u - q_t)).max(T::zero())
    }
}

/// The Popovics shape factor N = E / (E - E_sec) with E_sec = f_peak / eps_peak, chosen so the
/// initial slope of eq 5, (f_max/q_max) N/(N-1), equals the elastic modulus E. Returns `None`
/// when E_sec >= E (no N > 1 exists: the peak point is above the elastic line).
pub fn popovics_n(e: f64, f_peak: f64, eps_peak: f64) -> Option<f64> {
    let e_sec = f_peak / eps_peak;
    if e_sec >= e || e_sec <= 0.0 {
        None
    } else {
        Some(e / (e - e_sec))
    }
}

/// The post-peak displacement ratio x = |q/q_max| > 1 at which eq 5 has fallen to `ratio` of its
/// peak: solves x N / (N - 1 + x^N) = ratio by bisection (the descending branch is monotone).
pub fn popovics_break_ratio(n: f64, ratio: f64) -> f64 {
    let g = |x: f64| x * n / (n - 1.0 + x.powf(n)) - ratio;
    let (mut lo, mut hi) = (1.0_f64, 2.0_f64);
    while g(hi) > 0.0 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// Where a bond crushed in compression hands over to the unbonded contact law: the first
/// compression q > 0 (as a ratio x = q / q_c) at which the contact's Hertz force `hertz(q)`
/// reaches the Popovics force of eq 5. Removing the bond there keeps the normal force continuous;
/// removing it anywhere else would release (or create) the difference at once, and past the peak
/// the Hertz force of a deep overlap is many times the crushed bond's, an explosion of energy.
pub fn compression_handover(f_c: f64, q_c: f64, n_c: f64, hertz: &dyn Fn(f64) -> f64) -> f64 {
    let pop = |x: f64| f_c * x * n_c / (n_c - 1.0 + x.powf(n_c));
    let g = |x: f64| hertz(x * q_c) - pop(x);
    // Near zero Popovics (linear) exceeds Hertz (q^1.5); march up to the first crossing.
    let mut lo = 1e-6;
    let mut hi = lo;
    while g(hi) < 0.0 {
        lo = hi;
        hi *= 1.05;
        if hi > 1e9 {
            return f64::INFINITY;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// Eqs 11-13: the softening coefficient alpha as a function of the plastic slip q_sp = q_s - q_sy
/// (eq 12): 1 before yield, falling linearly to alpha_y at q_s = q_sf = r gamma_sf (eq 13), and
/// alpha_y beyond. If q_sf <= q_sy (a yield displacement already beyond q_sf, possible under high
/// compression) the bond softens at once to alpha_y.
#[inline(always)]
pub fn softening_alpha<T: Real>(q_sp: T, q_sy: T, q_sf: T, alpha_y: T) -> T {
    if q_sp <= T::zero() {
        T::one()
    } else if q_sy + q_sp >= q_sf {
        alpha_y
    } else {
        T::one() - (T::one() - alpha_y) * q_sp / (q_sf - q_sy)
    }
}

/// Eqs 8-10: the Mohr-Coulomb shear capacity C + f_n tan(phi) with C = alpha C_0 and
/// tan(phi) = alpha tan(phi)_0; never negative (a bond in strong tension carries no shear).
///
/// `f_t_cap` > 0 adds the linear tension-shear interaction (`tension_shear = "linear"`): in
/// tension (f_n < 0) the capacity is also at most alpha C_0 (1 + f_n / f_t_cap), so it falls to
/// zero at the bond's tensile peak f_t_cap however large the cohesion (the Mohr-Coulomb line
/// alone reaches zero only at f_n = -C_0 / tan(phi)_0). 0 leaves the Mohr-Coulomb line alone.
#[inline(always)]
pub fn mohr_coulomb_capacity<T: Real>(alpha: T, c0: T, tan_phi0: T, f_n: T, f_t_cap: T) -> T {
    let mut cap = c0 + f_n * tan_phi0;
    if f_t_cap > T::zero() && f_n < T::zero() {
        cap = cap.min(c0 * (T::one() + f_n / f_t_cap));
    }
    (alpha * cap).max(T::zero())
}

/// Parameters of one class of bonds (a body's bonds share them: same lattice spacing and
/// concrete). Forces in N, displacements in m.
#[derive(Clone, Copy, Debug)]
pub struct BondParams<T> {
    /// Rest length L0.
    pub l0: T,
    /// Cross-section area A of the bond \[m^2\] (the crack area it opens when it breaks).
    pub area: T,
    /// Compressive peak force f_c (compressive strength times bond area and the compressive factor).
    pub f_c: T,
    /// Displacement at the compressive peak, q_c = eps_c L0.
    pub q_c: T,
    /// Popovics N in compression.
    pub n_c: T,
    /// Tensile peak force f_t (tensile strength times bond area and the tensile factor).
    pub f_t: T,
    /// Displacement at the tensile peak, q_t = eps_t L0.
    pub q_t: T,
    /// Popovics N in tension.
    pub n_t: T,
    /// Shear spring constant k_s.
    pub k_s: T,
    /// Initial cohesion C_0 as a force.
    pub c0: T,
    /// Initial friction coefficient (tan phi)_0.
    pub tan_phi0: T,
    /// Whether the shear capacity in tension also falls linearly to zero at the tensile peak f_t
    /// (the linear tension-shear interaction, see [`mohr_coulomb_capacity`]).
    pub tension_cap: bool,
    /// Residual softening coefficient alpha_y.
    pub alpha_y: T,
    /// Shear displacement at the end of softening, q_sf = r gamma_sf (eq 13).
    pub q_sf: T,
    /// q_n / q_c beyond which a crushed bond is removed: where the contact law's Hertz force
    /// meets eq 5 (see [`compression_handover`]), so the pair's normal force stays continuous.
    pub x_break_c: T,
    /// |q_n| / q_t beyond which a cracked bond is removed (its force below the break ratio);
    /// used only with eq 5 as printed (`q_u = 0`).
    pub x_break_t: T,
    /// Tensile opening where the fracture-energy softening reaches zero force and the bond is
    /// removed, q_t + w_c (see [`tension_force`]); 0 keeps eq 5's own descending branch.
    pub q_u: T,
    /// Whether the strengths follow the strain rate ([`rate_scaled`]).
    pub rate_effect: bool,
    /// Normal dash-pot coefficient of the bond (0 = undamped).
    pub c_n: T,
    /// Shear dash-pot coefficient of the bond.
    pub c_s: T,
    /// Damping ratio the dash-pots were made from (DetermineDt lowers its limit by it).
    pub zeta: T,
    /// Whether the bond follows the fracture law of eqs 5-13 when the scene asks for fracture.
    /// False: linear elastic with the initial stiffness of eq 5 and the shear spring, never
    /// failing (the plate's reinforcement, which the paper treats as rigid).
    pub fracture: bool,
}

impl<T: Real> BondParams<T> {
    /// Initial normal stiffness, the tangent of eq 5 at q_n = 0: (f_max/q_max) N/(N-1).
    pub fn k_n0(&self) -> T {
        self.f_c / self.q_c * self.n_c / (self.n_c - T::one())
    }

    /// Converts to another precision.
    pub fn cast<U: Real>(&self) -> BondParams<U> {
        let c = |x: T| U::c(x.f64());
        BondParams {
            l0: c(self.l0),
            area: c(self.area),
            f_c: c(self.f_c),
            q_c: c(self.q_c),
            n_c: c(self.n_c),
            f_t: c(self.f_t),
            q_t: c(self.q_t),
            n_t: c(self.n_t),
            k_s: c(self.k_s),
            c0: c(self.c0),
            tan_phi0: c(self.tan_phi0),
            tension_cap: self.tension_cap,
            alpha_y: c(self.alpha_y),
            q_sf: c(self.q_sf),
            x_break_c: c(self.x_break_c),
            x_break_t: c(self.x_break_t),
            q_u: c(self.q_u),
            rate_effect: self.rate_effect,
            c_n: c(self.c_n),
            c_s: c(self.c_s),
            zeta: c(self.zeta),
            fracture: self.fracture,
        }
    }
}

/// What one bond evaluation produced.
#[derive(Clone, Copy, Debug)]
pub struct BondForce<T> {
    /// Normal force, compression positive (spring of eq 5 plus dash-pot), acting on i along -n.
    pub f_n: T,
    /// Shear force on i (spring of eq 8 plus dash-pot).
    pub f_s: V3<T>,
    /// The power |q_n / q_max|^N eq 5 took at this q_n (NaN where it took none), which
    /// [`bond_energy`] can reuse.
    pub x_pow: T,
}

/// Evaluates one bond: eq 5-7 normal spring, eq 8-13 shear spring, failure and breaking.
///
/// `q_e` must already be carried over the step (`physics::contact::carry_spring`); `q_tmax` is
/// the bond's largest tensile opening so far and `rate_max` its largest strain rate while
/// intact (with the rate effect), both updated here. `q_n_rate` is the compression rate (approach speed) and `v_t` the
/// tangential relative velocity, used by the optional dash-pots. Updates the shear state and the
/// status bits; a bond that breaks here returns zero force and gets `status::BROKEN`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn bond_force<T: Real>(
    p: &BondParams<T>,
    q_n: T,
    q_n_rate: T,
    v_t: V3<T>,
    q_e: &mut V3<T>,
    q_sp: &mut T,
    q_sy: &mut T,
    q_tmax: &mut T,
    rate_max: &mut T,
    status: &mut u8,
) -> BondForce<T> {
    if p.rate_effect && *status & status::FAILED == 0 {
        *rate_max = rate_max.max(q_n_rate.abs() / p.l0);
    }
    // The scaled copy only with the rate effect: the copy costs in the bond pass.
    let scaled;
    let p = if p.rate_effect {
        scaled = rate_scaled(p, *rate_max);
        &scaled
    } else {
        p
    };
    *q_tmax = q_tmax.max(-q_n);
    let (spring_n, x_pow) = normal_force_pow(p, q_n, *q_tmax);
    // Failure: past the peak of eq 5.
    if q_n > p.q_c {
        *status |= status::FAILED_COMPRESSION;
        if q_n > p.x_break_c * p.q_c {
            return broken(status, q_e);
        }
    } else if -q_n > p.q_t {
        *status |= status::FAILED_TENSION;
        let gone = if p.q_u > T::zero() {
            -q_n >= p.q_u
        } else {
            -q_n > p.x_break_t * p.q_t
        };
        if gone {
            return broken(status, q_e);
        }
    }
    // Shear: elastic predictor, Mohr-Coulomb corrector with softening (eqs 8-13); the cohesion
    // falls with the tensile damage.
    let c0 = p.c0 * cohesion_factor(*q_tmax, p.q_t, p.q_u);
    let alpha = softening_alpha(*q_sp, *q_sy, p.q_sf, p.alpha_y);
    let f_t_cap = if p.tension_cap { p.f_t } else { T::zero() };
    let cap = mohr_coulomb_capacity(alpha, c0, p.tan_phi0, spring_n, f_t_cap);
    let trial = p.k_s * norm(*q_e);
    if trial > cap {
        if *status & status::FAILED_SHEAR == 0 {
            // First yield: q_sy is the displacement at which k_s q_s met the criterion.
            *status |= status::FAILED_SHEAR;
            *q_sy = cap / p.k_s;
        }
        *q_sp += (trial - cap) / p.k_s;
        let alpha = softening_alpha(*q_sp, *q_sy, p.q_sf, p.alpha_y);
        let cap = mohr_coulomb_capacity(alpha, c0, p.tan_phi0, spring_n, f_t_cap);
        *q_e = scale(*q_e, cap / trial);
    }
    BondForce {
        f_n: spring_n + p.c_n * q_n_rate,
        f_s: add(scale(*q_e, p.k_s), scale(v_t, p.c_s)),
        x_pow,
    }
}

#[inline(always)]
fn broken<T: Real>(status: &mut u8, q_e: &mut V3<T>) -> BondForce<T> {
    *status |= status::BROKEN;
    *q_e = [T::zero(); 3];
    BondForce {
        f_n: T::zero(),
        f_s: [T::zero(); 3],
        x_pow: T::nan(),
    }
}

/// Elastic (recoverable) energy of the normal spring plus the shear spring's k_s |q_e|^2 / 2.
/// The normal spring's is the integral of eq 5 from 0 to q_n (8-point Gauss-Legendre; eq 5 has
/// no elementary antiderivative for non-integer N), except for a bond past its tensile peak
/// under the fracture-energy softening: it unloads along its secant, so it holds f u / 2.
///
/// `rate_max` is the bond's rate-effect state (see [`rate_scaled`]).
pub fn bond_energy<T: Real>(p: &BondParams<T>, q_n: T, q_e: V3<T>, q_tmax: T, rate_max: T) -> f64 {
    bond_energy_with(p, q_n, q_e, q_tmax, rate_max, f64::NAN)
}

/// [`bond_energy`] given the power |q_n / q_max|^N that [`bond_force`] took at this q_n
/// (`BondForce::x_pow`, in f64), which spares the energy its own: the same number, where
/// the force's precision is f64. NaN: the energy takes its own power.
pub fn bond_energy_with<T: Real>(
    p: &BondParams<T>,
    q_n: T,
    q_e: V3<T>,
    q_tmax: T,
    rate_max: T,
    x_pow: f64,
) -> f64 {
    let p = &rate_scaled(p, rate_max);
    let qe = norm(q_e).f64();
    let shear = 0.5 * p.k_s.f64() * qe * qe;
    if p.q_u > T::zero() && q_n < T::zero() && q_tmax > p.q_t {
        let u = -q_n;
        let f = tension_force(u, q_tmax, p.f_t, p.q_t, p.n_t, p.q_u);
        return 0.5 * f.f64() * u.f64() + shear;
    }
    let q = q_n.f64();
    let u = if q >= 0.0 {
        popovics_energy_with(q, p.f_c.f64(), p.q_c.f64(), p.n_c.f64(), x_pow)
    } else {
        popovics_energy_with(-q, p.f_t.f64(), p.q_t.f64(), p.n_t.f64(), x_pow)
    };
    u + shear
}

/// The work of eq 5 on one side of the origin, int_0^u f_p (s/q_p) N / (N - 1 + (s/q_p)^N) ds
/// for an opening or closing `u` >= 0 with peak force `f_p` at `q_p` and Popovics exponent
/// `n` > 1.
///
/// With x = u / q_p and y = x^N / (N - 1), the integral is f_p q_p N/(N-1) x^2
/// sum_j (-y)^j / (2 + j N): an alternating series, summed to the last bit while y <= 1/4 (the
/// strains of intact concrete, well below the peak: one power and a few terms instead of the
/// eight powers of a quadrature). Beyond, the series to where y = 1/4 and 8-point
/// Gauss-Legendre panels from there (eq 5 has no elementary antiderivative for non-integer N).
/// Within 1e-10 of an independent integral for N from 1.3 to 15 and u up to 3 q_p (test).
pub fn popovics_energy(u: f64, f_p: f64, q_p: f64, n: f64) -> f64 {
    popovics_energy_with(u, f_p, q_p, n, f64::NAN)
}

/// [`popovics_energy`] given the power (u / q_p)^N (NaN: computed here).
pub fn popovics_energy_with(u: f64, f_p: f64, q_p: f64, n: f64, x_pow: f64) -> f64 {
    let x = u / q_p;
    let x_n = if x_pow.is_nan() { x.powf(n) } else { x_pow };
    let y = x_n / (n - 1.0);
    if y <= 0.25 {
        return f_p * q_p * n / (n - 1.0) * popovics_series(x, y, n);
    }
    // The series up to x0 where y = 1/4, then the quadrature on [x0, x], where eq 5 is smooth
    // (its t^N has a kink at 0 that costs Gauss-Legendre six digits on [0, x]).
    let x0 = (0.25 * (n - 1.0)).powf(1.0 / n);
    const X: [f64; 4] = [
        0.183434642495650,
        0.525532409916329,
        0.796666477413627,
        0.960289856497536,
    ];
    const W: [f64; 4] = [
        0.362683783378362,
        0.313706645877887,
        0.222381034453374,
        0.101228536290376,
    ];
    let g = |t: f64| t * n / (n - 1.0 + t.powf(n));
    // Panels of equal ratio r with r^N <= 4 (t^N, the steep part of eq 5, grows at most
    // fourfold across one), on each side of the peak at t = 1.
    let mut quad = 0.0;
    let sides = if x0 < 1.0 && x > 1.0 {
        [(x0, 1.0), (1.0, x)]
    } else {
        [(x0, x), (x, x)]
    };
    for (lo, hi) in sides {
        if hi <= lo {
            continue;
        }
        let panels = (n * (hi / lo).ln() / 4f64.ln()).ceil().max(1.0) as i32;
        let ratio = (hi / lo).powf(1.0 / panels as f64);
        for p in 0..panels {
            let a = lo * ratio.powi(p);
            let b = if p + 1 == panels { hi } else { a * ratio };
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            for k in 0..4 {
                quad += half * W[k] * (g(mid + half * X[k]) + g(mid - half * X[k]));
            }
        }
    }
    f_p * q_p * (n / (n - 1.0) * popovics_series(x0, 0.25, n) + quad)
}

/// sum_j (-y)^j x^2 / (2 + j N) for y <= 1/4: an alternating series with falling terms,
/// summed until the first term left out is below the last bit.
fn popovics_series(x: f64, y: f64, n: f64) -> f64 {
    let mut sum = 0.0f64;
    let mut term = 1.0f64;
    let mut j = 0.0;
    while term != 0.0 && term.abs() > 1e-17 * sum.abs() {
        sum += term / (2.0 + j * n);
        term *= -y;
        j += 1.0;
    }
    x * x * sum
}

#[cfg(test)]
mod tests {
    use super::mohr_coulomb_capacity;
    use super::popovics_energy;

    #[test]
    fn the_linear_interaction_caps_the_shear_capacity_in_tension_only() {
        let (c0, tp, f_t) = (10.0_f64, 1.6, 2.0);
        // Off: the Mohr-Coulomb line, zero only at -c0 / tan(phi).
        assert!((mohr_coulomb_capacity(1.0, c0, tp, -2.0, 0.0) - 6.8).abs() < 1e-12);
        // On: the line from c0 at zero to zero at the tensile peak binds in tension.
        assert!((mohr_coulomb_capacity(1.0, c0, tp, -0.5, f_t) - 7.5).abs() < 1e-12);
        assert_eq!(mohr_coulomb_capacity(1.0, c0, tp, -f_t, f_t), 0.0);
        assert_eq!(mohr_coulomb_capacity(0.5, c0, tp, -3.0, f_t), 0.0);
        // Where the Mohr-Coulomb line is lower it still governs (small cohesion).
        assert!((mohr_coulomb_capacity(1.0, 1.0_f64, tp, -0.5, f_t) - 0.2).abs() < 1e-12);
        // Compression: unchanged.
        assert_eq!(
            mohr_coulomb_capacity(0.8, c0, tp, 3.0, f_t),
            mohr_coulomb_capacity(0.8, c0, tp, 3.0, 0.0)
        );
    }

    /// The integral of eq 5 by composite Simpson on 2e5 panels with the substitution s = t^2
    /// (it smooths the t^N kink at 0): an independent reference.
    fn reference(u: f64, f_p: f64, q_p: f64, n: f64) -> f64 {
        let m = 200_000;
        let h = u.sqrt() / m as f64;
        let g = |t: f64| {
            let s = t * t;
            let x = s / q_p;
            f_p * x * n / (n - 1.0 + x.powf(n)) * 2.0 * t
        };
        let mut sum = g(0.0) + g(u.sqrt());
        for k in 1..m {
            sum += g(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    #[test]
    fn the_series_and_the_quadrature_agree_with_an_independent_integral() {
        // Concrete's exponents (compression about 1.9, tension up to about 10 and more) and
        // strains from far below the peak to past it, both sides of the switch at y = 1/4.
        for n in [1.3, 1.92, 3.0, 7.5, 15.0] {
            for x in [1e-4, 1e-2, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.5, 3.0] {
                // Within 1e-10 (the former 8-point rule on [0, x] missed by 1.7e-7 at N 1.3).
                let (f_p, q_p) = (2.0e5, 3.0e-5);
                let e = popovics_energy(x * q_p, f_p, q_p, n);
                let r = reference(x * q_p, f_p, q_p, n);
                assert!((e / r - 1.0).abs() < 1e-10, "N {n} x {x}: {e} vs {r}");
            }
        }
    }

    #[test]
    fn the_energy_is_continuous_where_the_series_hands_over() {
        for n in [1.3f64, 1.92, 7.5] {
            // y = x^N / (N - 1) = 1/4.
            let x = (0.25 * (n - 1.0)).powf(1.0 / n);
            let below = popovics_energy(x * (1.0 - 1e-12), 1.0, 1.0, n);
            let above = popovics_energy(x * (1.0 + 1e-12), 1.0, 1.0, n);
            assert!(
                (above / below - 1.0).abs() < 1e-10,
                "N {n}: {below} {above}"
            );
        }
    }
}
