//! Goda's wave pressure on the upright section of a vertical or composite breakwater (Goda 1974;
//! Goda 2000, *Random Seas and Design of Maritime Structures*, 2nd ed., section 4.2), with
//! Takahashi's impulsive pressure coefficient (Takahashi, Tanimoto & Shimosako 1994) as an
//! option. The design standard for caisson breakwaters in Japan, where the paper's case is set.
//!
//! Heights are measured up from the still water level (SWL): the sea bed is at z = -h, the
//! caisson's base (the top of the rubble mound under it) at z = -h', the mound's berm (the top
//! of its armour) at z = -d, the crest at z = +h_c.
//!
//! The profile p(z): zero at z = eta*, linear to p1 at the SWL, linear from p1 to p2 at the sea
//! bed below it (so p3 = alpha3 p1 at the base is on that line). The uplift under the base is a
//! triangle from p_u at the seaward heel to zero at the lee.

/// Standard gravity \[m/s^2\] (the value used everywhere in breakwater).
pub const G: f64 = 9.81;

/// Sea water density \[kg/m^3\] (Goda's rho_0 g = 1.01 tf/m^3 is 1030 kg/m^3).
pub const SEA_WATER_DENSITY: f64 = 1030.0;

/// Goda's breaker index coefficient A for the breaking-height cap on H_max
/// ([`breaking_height`]): 0.17 (Goda 1970, regular waves).
pub const BREAKER_INDEX_A: f64 = 0.17;

/// What Goda's formula is evaluated from. Names follow Goda; the command line's flags and the
/// scene's keys are the field names.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GodaInput {
    /// Design wave height H_D = H_max \[m\]. None: from `h13` (H_max = min(1.8 H_1/3, the
    /// breaking height at h_b)).
    #[serde(default)]
    pub hd: Option<f64>,
    /// Wave period \[s\] (Goda uses T_max ~ T_1/3) for the wavelength at the structure.
    pub t: f64,
    /// Water depth at the structure \[m\].
    pub h: f64,
    /// Depth of the caisson's base below the SWL, h' \[m\] (0 < h' <= h).
    pub h_prime: f64,
    /// Depth above the armour layer of the mound's berm, d \[m\] (0 < d <= h').
    pub d: f64,
    /// Crest freeboard above the SWL, h_c \[m\] (>= 0).
    pub hc: f64,
    /// Angle between the wave direction and the normal to the breakwater \[deg\] (0..=90).
    /// Goda rotates it by up to 15 deg toward the normal for design; this module takes it as
    /// given.
    #[serde(default)]
    pub beta: f64,
    /// Significant wave height H_1/3 \[m\] at the site: with `slope`, gives h_b and the
    /// breaking cap on H_max.
    #[serde(default)]
    pub h13: Option<f64>,
    /// Sea bed slope tan(theta) in front of the breakwater (0 = flat).
    #[serde(default)]
    pub slope: f64,
    /// Berm width B_M \[m\]: with `takahashi`, the impulsive coefficient alpha_I.
    #[serde(default)]
    pub bm: Option<f64>,
    /// Use Takahashi's impulsive pressure coefficient: alpha2 becomes max(alpha2, alpha_I).
    #[serde(default)]
    pub takahashi: bool,
    /// Modification factors lambda1 (hydrostatic part), lambda2 (dynamic part), lambda3
    /// (uplift). 1, 1, 1 for a plain upright section; see [`covered_lambdas`].
    #[serde(default = "ones")]
    pub lambda: [f64; 3],
    /// Water density \[kg/m^3\].
    #[serde(default = "sea_water")]
    pub rho: f64,
    /// Caisson width B \[m\] (for the uplift force F_U = p_u B / 2).
    #[serde(default = "default_width")]
    pub b: f64,
}

fn ones() -> [f64; 3] {
    [1.0; 3]
}
fn sea_water() -> f64 {
    SEA_WATER_DENSITY
}
fn default_width() -> f64 {
    DEFAULT_CAISSON_WIDTH
}

/// The caisson width assumed when none is given \[m\]: 20 m, a typical width for a caisson
/// in 15 m of water (Gotoh et al. 2005 give no width in the text we have).
pub const DEFAULT_CAISSON_WIDTH: f64 = 20.0;

impl GodaInput {
    /// The paper's sea state at a caisson in h = 15 m with H = 10 m (other values assumed and
    /// documented in the breakwater case): T = 12 s, h' = 10 m, d = 8 m, h_c = 5 m, normal
    /// incidence, plain factors.
    pub fn paper() -> Self {
        GodaInput {
            hd: Some(10.0),
            t: 12.0,
            h: 15.0,
            h_prime: 10.0,
            d: 8.0,
            hc: 5.0,
            beta: 0.0,
            h13: None,
            slope: 0.0,
            bm: None,
            takahashi: false,
            lambda: ones(),
            rho: SEA_WATER_DENSITY,
            b: DEFAULT_CAISSON_WIDTH,
        }
    }

    /// Checks every field; the message names the field and what is allowed.
    pub fn check(&self) -> Result<(), String> {
        let finite_pos = |name: &str, v: f64| -> Result<(), String> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be a positive number (got {v})"))
            }
        };
        finite_pos("t (wave period, s)", self.t)?;
        finite_pos("h (water depth at the structure, m)", self.h)?;
        finite_pos("h_prime (h', depth of the caisson base, m)", self.h_prime)?;
        finite_pos("d (depth above the berm armour, m)", self.d)?;
        finite_pos("rho (water density, kg/m^3)", self.rho)?;
        finite_pos("b (caisson width, m)", self.b)?;
        if self.h_prime > self.h {
            return Err(format!(
                "h_prime (h' = {} m, the caisson base below the still water level) must not exceed h = {} m (the depth at the structure)",
                self.h_prime, self.h
            ));
        }
        if self.d > self.h_prime {
            return Err(format!(
                "d (= {} m, the depth above the berm armour) must not exceed h_prime (h' = {} m): the berm cannot lie below the caisson base",
                self.d, self.h_prime
            ));
        }
        if !(self.hc.is_finite() && self.hc >= 0.0) {
            return Err(format!(
                "hc (crest freeboard above the still water level, m) must be 0 or more (got {})",
                self.hc
            ));
        }
        if !(self.beta.is_finite() && (0.0..=90.0).contains(&self.beta)) {
            return Err(format!(
                "beta (wave angle to the breakwater's normal) must be within 0..=90 degrees (got {})",
                self.beta
            ));
        }
        if !(self.slope.is_finite() && (0.0..1.0).contains(&self.slope)) {
            return Err(format!(
                "slope (sea bed tan(theta)) must be within 0 (flat) and 1 (got {})",
                self.slope
            ));
        }
        for (k, l) in self.lambda.iter().enumerate() {
            if !(l.is_finite() && (0.0..=2.0).contains(l)) {
                return Err(format!(
                    "lambda{} (modification factor) must be within 0..=2 (got {l})",
                    k + 1
                ));
            }
        }
        match (self.hd, self.h13) {
            (None, None) => {
                return Err(
                    "give the design wave height hd (H_max), or h13 (H_1/3) to derive it".into(),
                )
            }
            (Some(hd), _) => finite_pos("hd (design wave height H_max, m)", hd)?,
            _ => {}
        }
        if let Some(h13) = self.h13 {
            finite_pos("h13 (significant wave height H_1/3, m)", h13)?;
        }
        if self.takahashi {
            match self.bm {
                None => {
                    return Err(
                        "takahashi needs bm (the berm width B_M, m) for the impulsive coefficient"
                            .into(),
                    )
                }
                Some(bm) if !(bm.is_finite() && bm >= 0.0) => {
                    return Err(format!(
                        "bm (berm width B_M, m) must be 0 or more (got {bm})"
                    ))
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// Goda's pressures and every intermediate.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GodaPressure {
    /// Deep-water wavelength L0 = g T^2 / (2 pi) \[m\].
    pub l0: f64,
    /// Wavelength at depth h from linear dispersion \[m\].
    pub l: f64,
    /// Depth h_b at 5 H_1/3 seaward of the structure \[m\] (h on a flat bed or without h13).
    pub h_b: f64,
    /// The design wave height used, H_D = H_max \[m\].
    pub h_d: f64,
    /// Elevation above the SWL where the pressure vanishes, eta* \[m\].
    pub eta_star: f64,
    /// alpha1: the pressure coefficient of the wave's depth factor.
    pub alpha1: f64,
    /// alpha2: the coefficient of the mound's effect (breaking on the berm).
    pub alpha2: f64,
    /// alpha3: the ratio p3 / p1 at the base.
    pub alpha3: f64,
    /// Takahashi's alpha_I (None without the option).
    pub alpha_i: Option<f64>,
    /// The coefficient in p1's dynamic part: alpha2, or max(alpha2, alpha_I).
    pub alpha_star: f64,
    /// Pressure at the SWL \[Pa\].
    pub p1: f64,
    /// Pressure at the sea bed (the profile's value there) \[Pa\].
    pub p2: f64,
    /// Pressure at the caisson's base \[Pa\].
    pub p3: f64,
    /// Pressure at the crest \[Pa\] (0 if eta* <= h_c).
    pub p4: f64,
    /// Uplift pressure at the seaward heel \[Pa\].
    pub pu: f64,
    /// Total horizontal force on the upright section per metre of breakwater \[N/m\].
    pub fh: f64,
    /// Total uplift force per metre \[N/m\].
    pub fu: f64,
    /// The overturning moment of the horizontal pressure about the caisson's base (the heel's
    /// level) per metre, M_P = (2 p1 + p3) h'^2 / 6 + (p1 + p4) h' h_c* / 2 + (p1 + 2 p4)
    /// h_c*^2 / 6 \[N m/m\] (Goda 2000, eq. 4.8).
    pub mp: f64,
    /// The uplift's overturning moment about the landward heel per metre, M_U = 2 F_U B / 3
    /// \[N m/m\] (the triangular uplift's centroid at B / 3 from the seaward edge).
    pub mu: f64,
    /// The depth h \[m\] (for the profile).
    pub h: f64,
    /// h' \[m\].
    pub h_prime: f64,
    /// h_c \[m\].
    pub hc: f64,
}

/// The wavelength \[m\] of period `t` \[s\] in depth `h` \[m\] from the linear dispersion
/// relation L = L0 tanh(2 pi h / L), solved by Newton's method in k h to 1e-14.
pub fn wavelength(t: f64, h: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    // (omega^2 h / g) = kh tanh(kh)
    two_pi * h / dispersion_kh((two_pi / t).powi(2) * h / G)
}

/// The root kh of the linear dispersion relation kh tanh(kh) = y, y = omega^2 h / g:
/// Eckart's approximation, then Newton on f(x) = x tanh x - y to 1e-14 (what [`wavelength`]
/// solves; shared with the wave kinematics of other gravities).
pub fn dispersion_kh(y: f64) -> f64 {
    let mut x = y / (y.tanh()).sqrt().max(1e-300);
    for _ in 0..50 {
        let th = x.tanh();
        let f = x * th - y;
        let df = th + x * (1.0 - th * th);
        let dx = f / df;
        x -= dx;
        if dx.abs() < 1e-14 * x {
            break;
        }
    }
    x
}

/// Goda's breaker index (Goda 1970): the breaking height \[m\] at depth `h_b` on a bed of
/// slope `slope` for deep-water wavelength `l0`:
/// H_b = A L0 {1 - exp[-1.5 pi h_b / L0 (1 + 15 tan^(4/3) theta)]}, A = [`BREAKER_INDEX_A`].
pub fn breaking_height(l0: f64, h_b: f64, slope: f64) -> f64 {
    BREAKER_INDEX_A
        * l0
        * (1.0
            - (-1.5 * std::f64::consts::PI * h_b / l0 * (1.0 + 15.0 * slope.powf(4.0 / 3.0))).exp())
}

/// The design height H_max \[m\] from H_1/3: 1.8 H_1/3, capped by the breaking height at h_b
/// ([`breaking_height`]). This is the simplified form of Goda's rule (H_max is the highest
/// breaking wave at 5 H_1/3 seaward within the surf zone); Goda's random-wave surf-zone
/// formulae, which need the equivalent deep-water height H0', are not used.
pub fn h_max(h13: f64, l0: f64, h_b: f64, slope: f64) -> f64 {
    (1.8 * h13).min(breaking_height(l0, h_b, slope))
}

/// alpha1 = 0.6 + (1/2) [(4 pi h / L) / sinh(4 pi h / L)]^2.
pub fn alpha1(h: f64, l: f64) -> f64 {
    let k = 4.0 * std::f64::consts::PI * h / l;
    0.6 + 0.5 * (k / k.sinh()).powi(2)
}

/// alpha2 = min{ (h_b - d) / (3 h_b) (H_D / d)^2, 2 d / H_D }.
pub fn alpha2(h_b: f64, d: f64, h_d: f64) -> f64 {
    ((h_b - d) / (3.0 * h_b) * (h_d / d).powi(2)).min(2.0 * d / h_d)
}

/// alpha3 = 1 - (h'/h) [1 - 1 / cosh(2 pi h / L)].
pub fn alpha3(h_prime: f64, h: f64, l: f64) -> f64 {
    1.0 - h_prime / h * (1.0 - 1.0 / (2.0 * std::f64::consts::PI * h / l).cosh())
}

/// Takahashi's impulsive pressure coefficient alpha_I = alpha_I0 alpha_I1 (Takahashi,
/// Tanimoto & Shimosako 1994), from the wave height `h_d`, the berm depth `d`, the depth `h`,
/// the berm width `bm` and the wavelength `l`:
/// alpha_I0 = H/d (H <= 2d) or 2; with delta11 = 0.93 (B_M/L - 0.12) + 0.36 (0.4 - d/h) and
/// delta22 = -0.36 (B_M/L - 0.12) + 0.93 (0.4 - d/h), delta1 = 20 delta11 (<= 0) or 15
/// delta11, delta2 = 4.9 delta22 (<= 0) or 3 delta22; alpha_I1 = cos(delta2) / cosh(delta1)
/// for delta2 <= 0, else 1 / (cosh(delta1) cosh(delta2)^(1/2)).
pub fn takahashi_alpha_i(h_d: f64, d: f64, h: f64, bm: f64, l: f64) -> f64 {
    let a0 = if h_d <= 2.0 * d { h_d / d } else { 2.0 };
    let (u, v) = (bm / l - 0.12, 0.4 - d / h);
    let d11 = 0.93 * u + 0.36 * v;
    let d22 = -0.36 * u + 0.93 * v;
    let d1 = if d11 <= 0.0 { 20.0 * d11 } else { 15.0 * d11 };
    let d2 = if d22 <= 0.0 { 4.9 * d22 } else { 3.0 * d22 };
    let a1 = if d2 <= 0.0 {
        d2.cos() / d1.cosh()
    } else {
        1.0 / (d1.cosh() * d2.cosh().sqrt())
    };
    a0 * a1
}

/// The modification factors [lambda1, lambda2, lambda3] for an upright section fully covered
/// by wave-dissipating blocks, as the Japanese technical standard gives them (Takahashi 2002,
/// *Design of vertical breakwaters*): lambda1 = lambda3 = 1 for H/h <= 0.3,
/// 1.2 - (2/3) H/h up to 0.6, 0.8 above; lambda2 = 0 (no impulsive part behind the blocks).
pub fn covered_lambdas(h_d: f64, h: f64) -> [f64; 3] {
    let r = h_d / h;
    let l = if r <= 0.3 {
        1.0
    } else if r <= 0.6 {
        1.2 - 2.0 / 3.0 * r
    } else {
        0.8
    };
    [l, 0.0, l]
}

/// Evaluates Goda's formula (after checking the input).
pub fn goda(inp: &GodaInput) -> Result<GodaPressure, String> {
    inp.check()?;
    let two_pi = 2.0 * std::f64::consts::PI;
    let l0 = G * inp.t * inp.t / two_pi;
    let l = wavelength(inp.t, inp.h);
    let h_b = match inp.h13 {
        Some(h13) => inp.h + 5.0 * h13 * inp.slope,
        None => inp.h,
    };
    let h_d = match (inp.hd, inp.h13) {
        (Some(hd), _) => hd,
        (None, Some(h13)) => h_max(h13, l0, h_b, inp.slope),
        (None, None) => unreachable!("checked"),
    };
    let [l1, l2, l3] = inp.lambda;
    let cb = inp.beta.to_radians().cos();
    let eta_star = 0.75 * (1.0 + cb) * l1 * h_d;
    let a1 = alpha1(inp.h, l);
    let a2 = alpha2(h_b, inp.d, h_d);
    let a3 = alpha3(inp.h_prime, inp.h, l);
    let alpha_i =
        (inp.takahashi).then(|| takahashi_alpha_i(h_d, inp.d, inp.h, inp.bm.unwrap_or(0.0), l));
    let alpha_star = alpha_i.map_or(a2, |ai| a2.max(ai));
    let rho_g_h = inp.rho * G * h_d;
    let p1 = 0.5 * (1.0 + cb) * (l1 * a1 + l2 * alpha_star * cb * cb) * rho_g_h;
    let p2 = p1 / (two_pi * inp.h / l).cosh();
    let p3 = a3 * p1;
    let p4 = if eta_star > inp.hc {
        p1 * (1.0 - inp.hc / eta_star)
    } else {
        0.0
    };
    let pu = 0.5 * (1.0 + cb) * l3 * a1 * a3 * rho_g_h;
    let hc_star = eta_star.min(inp.hc);
    let fh = 0.5 * (p1 + p3) * inp.h_prime + 0.5 * (p1 + p4) * hc_star;
    let fu = 0.5 * pu * inp.b;
    let hp = inp.h_prime;
    let mp = (2.0 * p1 + p3) * hp * hp / 6.0
        + 0.5 * (p1 + p4) * hp * hc_star
        + (p1 + 2.0 * p4) * hc_star * hc_star / 6.0;
    let mu = 2.0 / 3.0 * fu * inp.b;
    let out = GodaPressure {
        l0,
        l,
        h_b,
        h_d,
        eta_star,
        alpha1: a1,
        alpha2: a2,
        alpha3: a3,
        alpha_i,
        alpha_star,
        p1,
        p2,
        p3,
        p4,
        pu,
        fh,
        fu,
        mp,
        mu,
        h: inp.h,
        h_prime: inp.h_prime,
        hc: inp.hc,
    };
    out.check_finite(inp)?;
    Ok(out)
}

/// Miche's limiting steepness (1944): no wave is higher than 0.142 L tanh(2 pi h / L) at a
/// depth h where its wavelength is L (0.142 = 1/7 in deep water).
pub const MICHE_STEEPNESS: f64 = 0.142;

/// The highest wave \[m\] of wavelength `l` at depth `h` (Miche 1944).
pub fn miche_height(l: f64, h: f64) -> f64 {
    MICHE_STEEPNESS * l * (2.0 * std::f64::consts::PI * h / l).tanh()
}

impl GodaPressure {
    /// Every value finite, or an error naming the first that is not and the inputs that make
    /// it (a period of 1e-300 s gives a wavelength of 0 and NaN pressures).
    fn check_finite(&self, inp: &GodaInput) -> Result<(), String> {
        let values = [
            ("L0", self.l0),
            ("L", self.l),
            ("h_b", self.h_b),
            ("H_D", self.h_d),
            ("eta*", self.eta_star),
            ("alpha1", self.alpha1),
            ("alpha2", self.alpha2),
            ("alpha3", self.alpha3),
            ("alpha*", self.alpha_star),
            ("p1", self.p1),
            ("p2", self.p2),
            ("p3", self.p3),
            ("p4", self.p4),
            ("pu", self.pu),
            ("F_H", self.fh),
            ("F_U", self.fu),
            ("M_P", self.mp),
            ("M_U", self.mu),
        ];
        match values.iter().find(|(_, v)| !v.is_finite()) {
            None if self.l > 0.0 && self.l0 > 0.0 => Ok(()),
            found => Err(format!(
                "the wave (t = {:e} s, h = {} m) gives {} = {}: no wave has this period and depth; wind waves and swell have periods of about 2 to 25 s",
                inp.t,
                inp.h,
                found.map_or("L", |f| f.0),
                found.map_or(self.l, |f| f.1)
            )),
        }
    }

    /// What the engineer should know about the wave given, in words: a design height beyond
    /// the breaking height at h_b by Goda's breaker index (the wave breaks before it reaches
    /// the wall; Goda's H_max is capped there), or beyond Miche's limit at the structure (no
    /// such wave exists at that depth).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let goda_cap = breaking_height(self.l0, self.h_b, 0.0);
        let miche = miche_height(self.l, self.h);
        if self.h_d > miche {
            w.push(format!(
                "H_D = {} m is {:.1} times the highest wave at h = {} m (Miche's limit 0.142 L tanh(kh) = {:.2} m for L = {:.1} m): no such wave reaches the wall unbroken; Goda's formula is outside its range",
                self.h_d,
                self.h_d / miche,
                self.h,
                miche,
                self.l
            ));
        } else if self.h_d > goda_cap * 1.0001 {
            w.push(format!(
                "H_D = {} m exceeds the breaking height {:.2} m at h_b = {} m (Goda 1970's breaker index on a flat bed): the wave breaks before the wall, and Goda's rule caps H_max there (give --h13 and --slope to derive H_max)",
                self.h_d, goda_cap, self.h_b
            ));
        }
        w
    }
}

impl GodaPressure {
    /// The pressure \[Pa\] at height `z` above the SWL \[m\]: zero from eta* up, linear to p1
    /// at the SWL, linear from p1 to p2 at the sea bed, p2 below it.
    pub fn pressure_at(&self, z: f64) -> f64 {
        if z >= self.eta_star {
            0.0
        } else if z >= 0.0 {
            self.p1 * (1.0 - z / self.eta_star)
        } else if z >= -self.h {
            self.p1 + (self.p1 - self.p2) * z / self.h
        } else {
            self.p2
        }
    }

    /// The profile's corners: heights relative to the SWL (the sea bed, the SWL, eta*) and the
    /// pressures there; p(z) is the straight line between them (exact, since the profile is
    /// piecewise linear), the load tables' form.
    pub fn profile_points(&self) -> ([f64; 3], [f64; 3]) {
        ([-self.h, 0.0, self.eta_star], [self.p2, self.p1, 0.0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The expected values below were computed by hand (a separate step-by-step evaluation of
    // the printed formulas, in /tmp with Python's math module, g = 9.81, rho = 1030), not by
    // this module.
    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn dispersion_matches_its_limits_and_a_hand_value() {
        // Deep water: L -> L0; shallow: L -> T sqrt(g h).
        let l0 = G * 8.0 * 8.0 / (2.0 * std::f64::consts::PI);
        assert!(close(wavelength(8.0, 500.0), l0, 1e-10));
        assert!(close(
            wavelength(200.0, 1.0),
            200.0 * (G * 1.0).sqrt(),
            1e-4
        ));
        // T = 12 s, h = 15 m: L = 135.35217 m (fixed-point iteration of L0 tanh(2 pi h / L)).
        assert!(close(wavelength(12.0, 15.0), 135.352170543324, 1e-10));
        let l = wavelength(12.0, 15.0);
        // It solves the dispersion relation itself.
        let resid = l - G * 144.0 / (2.0 * std::f64::consts::PI)
            * (2.0 * std::f64::consts::PI * 15.0 / l).tanh();
        assert!(resid.abs() < 1e-9, "{resid}");
    }

    #[test]
    fn plain_goda_at_the_papers_sea_state() {
        // H_D = 10, T = 12, h = 15, h' = 10, d = 8, h_c = 5, beta = 0, lambdas 1, B = 20.
        let p = goda(&GodaInput::paper()).unwrap();
        let want = [
            (p.l, 135.352170543324),
            (p.eta_star, 15.0),
            (p.alpha1, 0.8718985584588657),
            (p.alpha2, 0.24305555555555555),
            (p.alpha3, 0.8656521418948052),
            (p.p1, 112658.30854235917),
            (p.p2, 89955.20486672898),
            (p.p3, 97522.90609193905),
            (p.p4, 75105.53902823945),
            (p.pu, 76263.30103588566),
            (p.fh, 1520315.6920979877),
            (p.fu, 762633.0103588565),
            // M_P: the profile's moment about the base integrated numerically (200,000
            // midpoints over h' + h_c, python3): 11170044.019743, 3.5e-12 from the formula's
            // 11170044.019704415; M_U = 2/3 F_U B.
            (p.mp, 11170044.019704415),
            (p.mu, 10168440.138118086),
        ];
        for (k, (got, exp)) in want.iter().enumerate() {
            assert!(close(*got, *exp, 1e-10), "item {k}: {got} vs {exp}");
        }
        assert!(close(p.mp, 11170044.019743111, 1e-11));
        assert_eq!(p.alpha_i, None);
    }

    #[test]
    fn sloping_bed_oblique_wave_and_takahashi() {
        // H_1/3 = 6 m on a 1/50 bed (h_b = 15.6 m, H_b = 11.03 m > 1.8 H_1/3 = 10.8 m, so
        // H_D = 10.8 m), T = 11 s, h = 15, h' = 11, d = 7, h_c = 6, beta = 15 deg, B_M = 15 m:
        // alpha_I = 1.3435 > alpha2 = 0.4374, so the impulsive coefficient governs p1.
        let inp = GodaInput {
            hd: None,
            t: 11.0,
            h: 15.0,
            h_prime: 11.0,
            d: 7.0,
            hc: 6.0,
            beta: 15.0,
            h13: Some(6.0),
            slope: 0.02,
            bm: Some(15.0),
            takahashi: true,
            ..GodaInput::paper()
        };
        let p = goda(&inp).unwrap();
        let want = [
            (p.h_b, 15.6),
            (p.h_d, 10.8),
            (p.l, 122.29165579779118),
            (p.eta_star, 15.923999192941455),
            (p.alpha1, 0.839211519841003),
            (p.alpha2, 0.43742543171114606),
            (p.alpha3, 0.8256237376819267),
            (p.alpha_i.unwrap(), 1.3435487486116042),
            (p.p1, 224484.54987195975),
            (p.p2, 171105.30884264957),
            (p.p3, 185339.77311713228),
            (p.p4, 139901.06786394794),
            (p.pu, 74322.57153179354),
            (p.fh, 3347190.629647729),
            (p.fu, 743225.7153179355),
        ];
        for (k, (got, exp)) in want.iter().enumerate() {
            assert!(close(*got, *exp, 1e-10), "item {k}: {got} vs {exp}");
        }
        // Without the option the same sea state has alpha* = alpha2.
        let plain = goda(&GodaInput {
            takahashi: false,
            ..inp
        })
        .unwrap();
        assert_eq!(plain.alpha_star, plain.alpha2);
        assert!(plain.p1 < p.p1);
    }

    #[test]
    fn breaking_caps_h_max_and_covered_factors() {
        // H_1/3 = 8 m on a 1/30 bed in h = 10 m (h_b = 11.33 m), T = 14 s: the breaking height
        // 9.541 m is below 1.8 H_1/3 = 14.4 m. Behind blocks (H/h = 0.954 > 0.6): lambda1 =
        // lambda3 = 0.8, lambda2 = 0.
        let lam = covered_lambdas(9.541027745434308, 10.0);
        assert_eq!(lam, [0.8, 0.0, 0.8]);
        let p = goda(&GodaInput {
            hd: None,
            t: 14.0,
            h: 10.0,
            h_prime: 7.0,
            d: 5.0,
            hc: 4.0,
            h13: Some(8.0),
            slope: 1.0 / 30.0,
            lambda: lam,
            ..GodaInput::paper()
        })
        .unwrap();
        let want = [
            (p.h_d, 9.541027745434308),
            (p.eta_star, 11.449233294521171),
            (p.alpha2, 0.6782717640563913),
            (p.p1, 75262.31801844572),
            (p.p4, 48968.04447806422),
            (p.pu, 69950.8726169797),
            (p.fh, 756706.8922170089),
        ];
        for (k, (got, exp)) in want.iter().enumerate() {
            assert!(close(*got, *exp, 1e-10), "item {k}: {got} vs {exp}");
        }
        assert_eq!(covered_lambdas(2.0, 10.0), [1.0, 0.0, 1.0]);
        assert!(close(covered_lambdas(4.5, 10.0)[0], 0.9, 1e-12));
    }

    #[test]
    fn the_profile_integrates_to_the_horizontal_force() {
        for inp in [
            GodaInput::paper(),
            // A crest above eta*: the profile ends at eta* (p4 = 0).
            GodaInput {
                hc: 20.0,
                ..GodaInput::paper()
            },
        ] {
            let p = goda(&inp).unwrap();
            let (z0, z1) = (-p.h_prime, p.eta_star.min(p.hc));
            let n = 200_000;
            let dz = (z1 - z0) / n as f64;
            // Midpoint rule on a piecewise-linear profile: exact but for the cells that hold a
            // kink, so 1e-9 relative.
            let f: f64 = (0..n)
                .map(|k| p.pressure_at(z0 + (k as f64 + 0.5) * dz) * dz)
                .sum();
            assert!(close(f, p.fh, 1e-9), "{f} vs {}", p.fh);
            // The corners with straight lines between them, constant beyond (the load tables).
            let (zs, ps) = p.profile_points();
            let line = |z: f64| {
                if z <= zs[0] {
                    ps[0]
                } else if z >= zs[2] {
                    ps[2]
                } else {
                    let k = if z <= zs[1] { 1 } else { 2 };
                    ps[k - 1] + (z - zs[k - 1]) / (zs[k] - zs[k - 1]) * (ps[k] - ps[k - 1])
                }
            };
            for z in [
                -20.0, -15.0, -12.0, -p.h_prime, -1.0, 0.0, 3.0, 14.9, 15.0, 40.0,
            ] {
                assert!((line(z) - p.pressure_at(z)).abs() < 1e-9 * p.p1, "z = {z}");
            }
            assert!(close(p.pressure_at(-p.h_prime), p.p3, 1e-12));
        }
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let bad = |f: &dyn Fn(&mut GodaInput), want: &str| {
            let mut i = GodaInput::paper();
            f(&mut i);
            let e = goda(&i).unwrap_err();
            assert!(e.contains(want), "{e}");
        };
        bad(&|i| i.h = -1.0, "h (water depth");
        bad(&|i| i.h_prime = 16.0, "must not exceed h = 15");
        bad(&|i| i.d = 11.0, "must not exceed h_prime");
        bad(&|i| i.d = -2.0, "d (depth above the berm");
        bad(&|i| i.beta = 95.0, "within 0..=90");
        bad(&|i| i.beta = -5.0, "within 0..=90");
        bad(&|i| i.hc = -1.0, "hc (crest");
        bad(&|i| i.t = f64::NAN, "t (wave period");
        bad(&|i| i.hd = None, "give the design wave height");
        bad(&|i| i.takahashi = true, "needs bm");
        bad(&|i| i.lambda[1] = 3.0, "lambda2");
        bad(&|i| i.slope = 1.5, "slope");
    }
}
