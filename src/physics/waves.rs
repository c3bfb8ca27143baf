//! Wave kinematics and the Morison force: what the water does to a block in front of a wall.
//!
//! Linear (Airy) wave theory (Dean & Dalrymple, *Water wave mechanics for engineers and
//! scientists*, 1991, ch. 3-4): an incident wave of height H and period T in depth h running
//! along +x towards a vertical wall at x_w, and its reflection of coefficient R (1: a standing
//! wave, the case of a caisson; 0: no wall). With xi = x - x_w (negative seaward of the wall),
//! a = H / 2 and the phases theta_i = omega t - k xi, theta_r = omega t + k xi:
//!
//! - eta = a sin theta_i + R a sin theta_r: the elevation over the still water level (at the
//!   wall (1 + R) a sin omega t: still at t = 0, the crest at the wall at T / 4);
//! - u = a omega C(z) (sin theta_i - R sin theta_r), w = a omega S(z) (cos theta_i + R cos
//!   theta_r), with C = cosh k(z + h) / sinh kh and S = sinh k(z + h) / sinh kh, z measured
//!   from the still water level;
//! - the local accelerations du/dt and dw/dt, their time derivatives.
//!
//! Above the still water level (0 < z < eta) the kinematics are those at z = 0 (linear theory
//! has none there; this constant extension is the usual engineering one). The theory's limits
//! are stated, not hidden: [`LinearWave::ursell`] (H L^2 / h^3; above about 26 the wave is
//! cnoidal rather than sinusoidal and linear theory underestimates its crest kinematics) and
//! Miche's breaking limit H_b = 0.142 L tanh kh ([`LinearWave::breaking_height`]), which the
//! constructor refuses to exceed for the incident wave.

/// The wavenumber k \[1/m\] of period `t` \[s\] in depth `h` \[m\] under gravity `g`: the root
/// of the linear dispersion relation omega^2 = g k tanh(k h), by the solver of Goda's
/// wavelength (`physics::goda::dispersion_kh`).
pub fn wavenumber(t: f64, h: f64, g: f64) -> f64 {
    let omega = 2.0 * std::f64::consts::PI / t;
    super::goda::dispersion_kh(omega * omega * h / g) / h
}

/// Checks a wave's parameters (shared by [`LinearWave`] and the stream function wave): the
/// height, period, depth and gravity positive and finite, the reflection within 0..=1, the
/// wall's x finite.
pub fn check_wave(
    height: f64,
    period: f64,
    depth: f64,
    reflection: f64,
    wall_x: f64,
    g: f64,
) -> Result<(), String> {
    for (what, v) in [
        ("height", height),
        ("period", period),
        ("depth", depth),
        ("g", g),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{what} must be positive and finite (got {v})"));
        }
    }
    if !(0.0..=1.0).contains(&reflection) {
        return Err(format!(
            "reflection must lie within 0..=1 (got {reflection})"
        ));
    }
    if !wall_x.is_finite() {
        return Err("wall_x must be finite".into());
    }
    Ok(())
}

/// A linear wave and its reflection at a vertical wall.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearWave {
    /// Incident wave height H \[m\].
    pub height: f64,
    /// Period T \[s\].
    pub period: f64,
    /// Still water depth h \[m\].
    pub depth: f64,
    /// Reflection coefficient R at the wall (0..=1).
    pub reflection: f64,
    /// The wall's x \[m\] (where the reflected wave starts).
    pub wall_x: f64,
    /// Gravity \[m/s^2\].
    pub g: f64,
    /// Wavenumber k \[1/m\].
    pub k: f64,
    /// Angular frequency omega \[1/s\].
    pub omega: f64,
}

/// The water's velocity and local acceleration at a point (x along the wave, z up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Horizontal velocity u \[m/s\].
    pub u: f64,
    /// Vertical velocity w \[m/s\].
    pub w: f64,
    /// Horizontal local acceleration du/dt \[m/s^2\].
    pub du_dt: f64,
    /// Vertical local acceleration dw/dt \[m/s^2\].
    pub dw_dt: f64,
}

impl LinearWave {
    /// The wave of height `height`, period `period` in depth `depth`, reflected with
    /// coefficient `reflection` by a wall at `wall_x`. Refuses a wave above Miche's limit.
    pub fn new(
        height: f64,
        period: f64,
        depth: f64,
        reflection: f64,
        wall_x: f64,
        g: f64,
    ) -> Result<Self, String> {
        check_wave(height, period, depth, reflection, wall_x, g)?;
        let k = wavenumber(period, depth, g);
        let wave = LinearWave {
            height,
            period,
            depth,
            reflection,
            wall_x,
            g,
            k,
            omega: 2.0 * std::f64::consts::PI / period,
        };
        let hb = wave.breaking_height();
        if height > hb {
            return Err(format!(
                "height {height} m is above Miche's breaking limit 0.142 L tanh(kh) = {hb:.3} m \
                 for T = {period} s in h = {depth} m: the wave breaks before it arrives"
            ));
        }
        Ok(wave)
    }

    /// The wavelength L = 2 pi / k \[m\].
    pub fn length(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.k
    }

    /// Miche's breaking height 0.142 L tanh(kh) \[m\].
    pub fn breaking_height(&self) -> f64 {
        0.142 * self.length() * (self.k * self.depth).tanh()
    }

    /// The Ursell number H L^2 / h^3 (linear theory is at home below about 26).
    pub fn ursell(&self) -> f64 {
        self.height * self.length().powi(2) / self.depth.powi(3)
    }

    /// The elevation eta over the still water level at `x` and time `t` \[m\].
    pub fn elevation(&self, x: f64, t: f64) -> f64 {
        self.at(x, 0.0, t).0
    }

    /// The velocity and local acceleration at `x`, height `z` over the still water level and
    /// time `t` (z above 0 is read at 0; below the bed, at the bed).
    pub fn kinematics(&self, x: f64, z: f64, t: f64) -> Kinematics {
        self.at(x, z, t).1
    }

    /// The elevation and the kinematics at once (the phases' sines and cosines computed once:
    /// what a load evaluates per particle and step).
    pub fn at(&self, x: f64, z: f64, t: f64) -> (f64, Kinematics) {
        let a = 0.5 * self.height;
        let (k, h, om, r) = (self.k, self.depth, self.omega, self.reflection);
        let zz = z.clamp(-h, 0.0);
        let sh = (k * h).sinh();
        let c = (k * (zz + h)).cosh() / sh;
        let s = (k * (zz + h)).sinh() / sh;
        let xi = x - self.wall_x;
        let (ti, tr) = (om * t - k * xi, om * t + k * xi);
        let ((si, ci), (sr, cr)) = (ti.sin_cos(), tr.sin_cos());
        (
            a * (si + r * sr),
            Kinematics {
                u: a * om * c * (si - r * sr),
                w: a * om * s * (ci + r * cr),
                du_dt: a * om * om * c * (ci - r * cr),
                dw_dt: -a * om * om * s * (si + r * sr),
            },
        )
    }
}

/// The Morison force on a body of projected area `area` and volume `volume` in water of
/// density `rho` (Morison et al. 1950): drag 0.5 rho C_D A |u_rel| u_rel on the velocity of the
/// water relative to the body, and inertia rho C_M V a on the water's acceleration (the
/// Froude-Krylov part rho V a and the added mass (C_M - 1) rho V a of a fixed body; the added
/// mass on the body's own acceleration is left out).
pub fn morison_force(
    rho: f64,
    c_d: f64,
    c_m: f64,
    area: f64,
    volume: f64,
    u_rel: [f64; 3],
    accel: [f64; 3],
) -> [f64; 3] {
    let speed = (u_rel[0] * u_rel[0] + u_rel[1] * u_rel[1] + u_rel[2] * u_rel[2]).sqrt();
    let drag = 0.5 * rho * c_d * area * speed;
    let inertia = rho * c_m * volume;
    [0, 1, 2].map(|c| drag * u_rel[c] + inertia * accel[c])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Linear theory against values by hand at two depths. The table: python3, the dispersion
    /// relation solved by bisection (200 halvings), then L = 2 pi / k, u at the still water
    /// level (pi H / T) coth kh, at mid-depth (pi H / T) cosh(kh / 2) / sinh kh, at the bed
    /// (pi H / T) / sinh kh, w at the level pi H / T, du/dt at the level (2 pi^2 H / T^2)
    /// coth kh (Dean & Dalrymple 1991, eqs 4.12-4.14 in amplitude form), Miche's limit and
    /// the Ursell number; and Hunt's (1979) published explicit approximation of k as a second,
    /// independent solution (within 1e-6 at these depths).
    #[test]
    fn linear_theory_matches_the_hand_values_at_two_depths() {
        // w at the level for H = 2 m, T = 8 s: pi H / T = pi / 4 exactly.
        use std::f64::consts::FRAC_PI_4;
        // (T, h, H): L, u_swl, u_mid, u_bed, w_swl, du/dt_swl, Miche H_b, Ursell.
        let table = [
            (
                (12.0, 15.0, 10.0),
                [
                    135.352171, 4.348656, 3.684887, 3.472307, 2.617994, 2.276951, 11.5709, 54.282,
                ],
            ),
            (
                (8.0, 5.0, 2.0),
                [
                    53.081522, 1.478481, 1.307866, 1.252619, FRAC_PI_4, 1.161196, 4.0041, 45.082,
                ],
            ),
        ];
        for ((t, h, hh), want) in table {
            let wave = LinearWave::new(hh, t, h, 0.0, 1000.0, 9.81).unwrap();
            let om = 2.0 * PI / t;
            // The crest (sin theta_i = 1) passes x at omega t - k xi = pi / 2; a quarter period
            // before it the acceleration peaks.
            let x = 0.0;
            let xi = x - wave.wall_x;
            let t_crest = (PI / 2.0 + wave.k * xi) / om;
            let crest = |z: f64| wave.kinematics(x, z, t_crest);
            let before = |z: f64| wave.kinematics(x, z, t_crest - t / 4.0);
            let got = [
                wave.length(),
                crest(0.0).u,
                crest(-h / 2.0).u,
                crest(-h).u,
                before(0.0).w,
                before(0.0).du_dt,
                wave.breaking_height(),
                wave.ursell(),
            ];
            for (k, (g, w)) in got.iter().zip(want).enumerate() {
                // The table's printed digits: 6 decimals (4 for Miche, 3 for Ursell).
                let tol = [5e-7, 5e-7, 5e-7, 5e-7, 5e-7, 5e-7, 5e-5, 5e-4][k];
                assert!(
                    (g - w).abs() <= tol,
                    "T = {t}, h = {h}: quantity {k}: {g} vs {w}"
                );
            }
            assert!((wave.elevation(x, t_crest) - hh / 2.0).abs() < 1e-12);
            assert!(crest(0.0).w.abs() < 1e-12 && crest(0.0).du_dt.abs() < 1e-12);
            // Hunt (1979), the six-term form: 1e-6 at these depths.
            let y = om * om * h / 9.81;
            let d = [
                0.6666666667,
                0.3555555556,
                0.1608465608,
                0.0632098765,
                0.0217540484,
                0.0065407983,
            ];
            let s = 1.0
                + d.iter()
                    .enumerate()
                    .map(|(n, c)| c * y.powi(n as i32 + 1))
                    .sum::<f64>();
            let k_hunt = (y * y + y / s).sqrt() / h;
            assert!(
                (k_hunt / wave.k - 1.0).abs() < 1.5e-6,
                "{k_hunt} vs {}",
                wave.k
            );
            // The dispersion relation itself, to the last bits.
            let res = om * om - 9.81 * wave.k * (wave.k * h).tanh();
            assert!(res.abs() < 1e-14 * om * om, "{res}");
        }
        // Deep water: L0 = g T^2 / (2 pi) = 156.131 m for T = 10 s (1.56 T^2).
        let deep = LinearWave::new(1.0, 10.0, 1000.0, 0.0, 0.0, 9.81).unwrap();
        assert!((deep.length() - 9.81 * 100.0 / (2.0 * PI)).abs() < 1e-9);
    }

    /// A standing wave (R = 1) before the wall: the elevation at the wall is 2 a sin omega t,
    /// the horizontal velocity at the wall is zero at all times, and a quarter wavelength
    /// seaward (the node) the elevation stays zero and the velocity is twice the incident one.
    #[test]
    fn a_wall_reflects_a_standing_wave() {
        let wave = LinearWave::new(4.0, 10.0, 12.0, 1.0, 30.0, 9.81).unwrap();
        let node = 30.0 - wave.length() / 4.0;
        let progressive = LinearWave::new(4.0, 10.0, 12.0, 0.0, 30.0, 9.81).unwrap();
        let mut u_node_max: f64 = 0.0;
        for k in 0..200 {
            let t = 10.0 * k as f64 / 200.0;
            let om_t = wave.omega * t;
            assert!((wave.elevation(30.0, t) - 4.0 * om_t.sin()).abs() < 1e-12);
            assert!(wave.kinematics(30.0, -3.0, t).u.abs() < 1e-12);
            assert!(wave.elevation(node, t).abs() < 1e-12);
            u_node_max = u_node_max.max(wave.kinematics(node, 0.0, t).u.abs());
        }
        let u_incident = progressive
            .kinematics(0.0, 0.0, 0.0)
            .u
            .hypot(progressive.kinematics(0.0, 0.0, progressive.period / 4.0).u);
        assert!(
            (u_node_max / (2.0 * u_incident) - 1.0).abs() < 2e-4,
            "{u_node_max} vs {u_incident}"
        );
    }

    #[test]
    fn a_wave_above_the_breaking_limit_is_refused() {
        let e = LinearWave::new(12.0, 12.0, 15.0, 1.0, 0.0, 9.81).unwrap_err();
        assert!(e.contains("Miche") && e.contains("11.571"), "{e}");
        assert!(LinearWave::new(1.0, 10.0, 10.0, 1.5, 0.0, 9.81).is_err());
    }

    /// The Morison force on a sphere of diameter 1 m (A = pi / 4, V = pi / 6) in sea water
    /// (1025 kg/m^3) with C_D = 0.5 and C_M = 1.5 (a sphere's ideal-flow inertia coefficient):
    /// in a steady current of 2 m/s, 0.5 x 1025 x 0.5 x (pi / 4) x 4 = 805.03 N along it, and
    /// against a current of 2 m/s on a body moving at 3 m/s the other way, 25/4 of that; in an
    /// oscillating flow u = U sin omega t (U = 1.5 m/s, T = 5 s) the force by hand at four
    /// phases.
    #[test]
    fn the_morison_force_on_a_sphere_matches_the_formula_by_hand() {
        let (rho, cd, cm) = (1025.0, 0.5, 1.5);
        let (area, vol) = (PI / 4.0, PI / 6.0);
        let f = morison_force(rho, cd, cm, area, vol, [2.0, 0.0, 0.0], [0.0; 3]);
        assert!(
            (f[0] - 805.0331175).abs() < 1e-6 && f[1] == 0.0 && f[2] == 0.0,
            "{f:?}"
        );
        let f = morison_force(rho, cd, cm, area, vol, [5.0, 0.0, 0.0], [0.0; 3]);
        assert!((f[0] / 805.0331175 - 25.0 / 4.0).abs() < 1e-9, "{f:?}");
        // Drag along the relative velocity in 3D: |u| u.
        let f = morison_force(rho, cd, cm, area, vol, [0.0, 3.0, 4.0], [0.0; 3]);
        let q = 0.5 * rho * cd * area * 5.0;
        assert!((f[1] - 3.0 * q).abs() < 1e-9 && (f[2] - 4.0 * q).abs() < 1e-9);
        let (big_u, om) = (1.5, 2.0 * PI / 5.0);
        for (phase, drag_by_hand, inertia_by_hand) in [
            // omega t = 0: u = 0, du/dt = U omega: inertia only, 1025 x 1.5 x (pi/6) x 1.884956.
            (0.0, 0.0, 1517.4516767),
            // pi/2: u = U, du/dt = 0: drag only, 0.5 x 1025 x 0.5 x (pi/4) x 2.25.
            (PI / 2.0, 452.8311286, 0.0),
            // pi: u = 0, du/dt = -U omega.
            (PI, 0.0, -1517.4516767),
            // pi/4: both, u = U / sqrt 2, du/dt = U omega / sqrt 2.
            (PI / 4.0, 226.4155643, 1073.0003707),
        ] {
            let u = big_u * f64::sin(phase);
            let a = big_u * om * f64::cos(phase);
            let f = morison_force(rho, cd, cm, area, vol, [u, 0.0, 0.0], [a, 0.0, 0.0]);
            let hand = drag_by_hand + inertia_by_hand;
            assert!(
                (f[0] - hand).abs() < 1e-6,
                "phase {phase}: {} vs {hand}",
                f[0]
            );
        }
    }
}
