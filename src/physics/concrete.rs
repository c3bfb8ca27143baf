//! Concrete material defaults and the mapping from material values (stresses, strains) to the
//! bond forces and displacements of eqs 5-13 for a lattice of given spacing.

use super::bond::{compression_handover, popovics_break_ratio, popovics_n, BondParams};
use super::contact::ContactLaw;
use super::contact::{contact_radius, hertz_kn, pair_radius};
use super::lattice::young_100_per_bond_modulus;
use serde::{Deserialize, Serialize};

/// The default bond tensile factor (see [`Material::bond_tensile_factor`]): with it the default
/// concrete's lattice, its bonds' stiffness set by the default bond area, reaches a peak stress of
/// `tensile_strength` when pulled along a cube axis. Measured by `validation::uniaxial` with
/// `cargo run --release --example lattice_tension -- 0` (the test `tests/laws/lattice_tension.rs`
/// holds it to 3 %); 0.682 with the earlier envelope c = f_t, tan(phi) = 1.
pub const LATTICE_TENSILE_FACTOR: f64 = 0.558;

/// The default bond compressive factor (see [`Material::bond_compressive_factor`]): with it the
/// default concrete's lattice reaches a peak stress of `compressive_strength` when pushed along a
/// cube axis. Measured by `validation::uniaxial` (0.332 with the earlier envelope).
pub const LATTICE_COMPRESSIVE_FACTOR: f64 = 0.320;

/// The default bond fracture-energy factor (see [`Material::bond_fracture_factor`]): with it a
/// tension bar of the default concrete along a cube axis (0.8 x 0.3 x 0.3 m, d = 0.05 m)
/// dissipates `fracture_energy` per section area as it separates
/// ([`crate::validation::uniaxial::UniaxialResult::fracture_energy`]). The cracks cross bonds of
/// summed area about 2.6 times their own (a plane through the FCC lattice crosses 2.15 times), so
/// the bonds' own share is about a third. Measured by the same example; the measure scatters by
/// up to 20 % between neighbouring factors (0.35: +22 %, 0.345: +2 %, 0.337: +1 %), as the crack
/// pattern of the bar changes.
pub const LATTICE_FRACTURE_FACTOR: f64 = 0.34;

/// The random packing's bond area factor: the Laguerre face area times it is the bond's area
/// (see [`Material::random_bond_params`]), chosen so that a random packing of the default
/// concrete has the Young's modulus `young` (measured by `validation::uniaxial`, `cargo run
/// --release --example lattice_tension -- random`).
pub const RANDOM_AREA_FACTOR: f64 = 1.422;
/// The random packing's bond tensile factor (as [`LATTICE_TENSILE_FACTOR`] for the lattice).
pub const RANDOM_TENSILE_FACTOR: f64 = 0.90;
/// The random packing's bond compressive factor (as [`LATTICE_COMPRESSIVE_FACTOR`]).
pub const RANDOM_COMPRESSIVE_FACTOR: f64 = 1.68;
/// The random packing's bond cohesion factor (see [`Material::bond_cohesion_factor`]): 1, the
/// continuum's Mohr-Coulomb cohesion. About 4-5 would bring the uniaxial compressive peak to
/// `compressive_strength` (it is about half of it at 1), but makes the splitting strength
/// 2.6-3.6 f_t, far outside fib's 1.0-1.11 f_t (VALIDATION.md, issue 12 part 4), so 1 stays.
pub const RANDOM_COHESION_FACTOR: f64 = 1.0;
/// The random packing's bond fracture-energy factor (as [`LATTICE_FRACTURE_FACTOR`]).
pub const RANDOM_FRACTURE_FACTOR: f64 = 0.25;

/// A bond's strength factor from the Weibull distribution of modulus `m` and mean 1, at the
/// quantile `u` in [0, 1): (-ln(1 - u))^(1/m) / Gamma(1 + 1/m).
pub fn weibull_strength_factor(u: f64, m: f64) -> f64 {
    (-(1.0 - u).ln()).powf(1.0 / m) / gamma(1.0 + 1.0 / m)
}

/// The Gamma function for x > 0 (Lanczos, g = 7, 9 terms: about 1e-15 relative).
pub fn gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma(1.0 - x))
    } else {
        let x = x - 1.0;
        let mut a = C[0];
        let t = x + 7.5;
        for (k, c) in C.iter().enumerate().skip(1) {
            a += c / (x + k as f64);
        }
        (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
    }
}

/// The descending branch of the bonds' tension law.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TensionSoftening {
    /// Linear softening holding the bond's share of the fracture energy (the default).
    FractureEnergy,
    /// Eq 5's own descending branch, removed at the break ratio (the paper's law).
    Popovics,
}

/// How a bond's shear capacity falls as it is pulled (the tension-shear interaction).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum TensionShear {
    /// The Mohr-Coulomb line C + f_n tan(phi) alone (the default): it reaches zero at
    /// f_n = -C / tan(phi), which with a large `bond_cohesion_factor` lies far beyond the
    /// tensile peak.
    MohrCoulomb,
    /// The Mohr-Coulomb line, and in tension at most C (1 - |f_n| / f_t): zero shear capacity at
    /// the bond's tensile peak whatever its cohesion (a crack that opens no longer holds in
    /// shear).
    Linear,
}

/// The Mohr-Coulomb envelope (cohesion c \[Pa\], friction coefficient tan phi) through the
/// uniaxial compressive and tensile strengths `f_c`, `f_t` \[Pa\].
///
/// On the plane of failure, tau = c + sigma tan(phi) (compression positive). In principal
/// stresses the envelope reads sigma_1 (1 - sin phi) / 2 - sigma_3 (1 + sin phi) / 2 = c cos phi,
/// so uniaxial compression fails at f_c = 2 c cos(phi) / (1 - sin phi) and uniaxial tension (the
/// envelope without its cut-off) at f_t = 2 c cos(phi) / (1 + sin phi). Both together give
/// sin(phi) = (f_c - f_t) / (f_c + f_t) and c = sqrt(f_c f_t) / 2, hence
/// tan(phi) = (f_c - f_t) / (2 sqrt(f_c f_t)). For f'c / f_t = 12.6 (24 MPa, 1.905 MPa):
/// c = 3.38 MPa, tan(phi) = 1.634 (phi = 58.5 degrees). The tensile strength is then also the
/// tension cut-off (the normal spring's peak), and at the cut-off the shear capacity is
/// c - f_t tan(phi) = 0.27 MPa > 0: shear capacity no longer vanishes at the tensile peak, as it
/// did with c = f_t and tan(phi) = 1.
pub fn mohr_coulomb_from_strengths(f_c: f64, f_t: f64) -> (f64, f64) {
    let root = (f_c * f_t).sqrt();
    (0.5 * root, (f_c - f_t) / (2.0 * root))
}

/// A material: the unbonded contact law (eqs 1-4) and the concrete bond law (eqs 5-13).
/// Every default is documented with its source; the paper itself gives only E = 90 GPa.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Density [kg/m^3]. Default 2300: the value used in Japanese armour-block design.
    pub density: f64,
    /// Contact Young's modulus E of eq 1 \[Pa\]. Default 90e9: the paper's calibration against
    /// block-wall collision experiments (section 4(1)).
    pub contact_e: f64,
    /// Contact Poisson's ratio nu of eqs 1, 2, 4. Default 0.2, concrete (JSCE Standard
    /// Specifications); the paper gives no value.
    pub contact_nu: f64,
    /// Particle diameter \[m\] at which eq 1 holds as printed; contacts of other sizes are
    /// area-scaled ([`crate::physics::contact::contact_radius`]: k_n grows like the particle's
    /// share of a flat face), so that a flat face pressed on a wall or another block has a
    /// stiffness that does not depend on the resolution. Default (absent): no scaling, eq 1 per
    /// particle at every size, whose flat-face stiffness grows like d^-1.5 as the particles get
    /// finer. The paper's E = 90 GPa is a calibration at about 700 particles per block, so a
    /// scene of one block type sets this to that resolution's diameter (0.077 m for the 0.5t
    /// tetrapod, `cases/wall_collision.toml`).
    pub contact_reference_diameter: Option<f64>,
    /// Coulomb friction coefficient between unbonded particles and against walls. Default 0.5,
    /// a usual DEM value for concrete armour units; the paper gives no value.
    pub friction: f64,
    /// Damping ratio zeta of eq 3, c_n = 2 zeta sqrt(M k_n). Default 1.0: eq 3 as printed
    /// (critical damping).
    pub damping_ratio: f64,
    /// Concrete Young's modulus \[Pa\], the initial slope of the bond's Popovics curve.
    /// Default 25e9: JSCE Standard Specifications for f'c = 24 MPa.
    pub young: f64,
    /// Poisson's ratio of the bonds' shear-to-normal stiffness, k_s = k_n / (2 (1 + nu)) as in
    /// eq 2. Default 0.2 (JSCE).
    pub bond_nu: f64,
    /// Compressive strength f'c \[Pa\]. Default 24e6: a common design strength of armour-block
    /// concrete in Japan (18-30 MPa).
    pub compressive_strength: f64,
    /// Mean tensile strength f_ctm \[Pa\]. Default: fib Model Code 2010 (eq 5.1-3a),
    /// 0.30 (f_cm - 8)^(2/3) MPa with f_cm = `compressive_strength` in MPa, 1.905 MPa for 24 MPa
    /// (the JSCE formula 0.23 f'c^(2/3), 1.91 MPa, gives nearly the same here). A simulation of
    /// real behaviour takes mean strengths, not the characteristic (5 %) ones of design.
    pub tensile_strength: Option<f64>,
    /// Strain at the compressive peak. Default 0.002 (JSCE parabola's peak strain).
    pub compressive_peak_strain: f64,
    /// Strain at the tensile peak. Default 1e-4 (about f_t / E_c, the usual cracking strain).
    pub tensile_peak_strain: f64,
    /// Initial cohesion C_0 of eq 8 \[Pa\]. Default: the Mohr-Coulomb envelope through the
    /// uniaxial strengths, c = sqrt(f'c f_t) / 2 (3.38 MPa for the default concrete); see
    /// [`mohr_coulomb_from_strengths`].
    pub cohesion: Option<f64>,
    /// Initial friction coefficient (tan phi)_0 of eq 9. Default: the same envelope's,
    /// (f'c - f_t) / (2 sqrt(f'c f_t)) (1.634, phi = 58.5 degrees, for the default concrete).
    pub tan_phi: Option<f64>,
    /// Fracture energy G_f \[J/m^2\]: the energy a tensile crack dissipates per area. Default:
    /// fib Model Code 2010 (eq 5.1-9), 73 f_cm^0.18 N/m (129 N/m for 24 MPa).
    pub fracture_energy: Option<f64>,
    /// Descending branch of the bonds in tension: "fracture_energy" (default: linear softening
    /// whose area is the bond's share of G_f, with damage memory and the tension-shear
    /// interaction, see `physics::bond::tension_force`), or "popovics" (eq 5 as printed, removed
    /// at `break_ratio`: the paper's law, whose dissipated energy per crack area grows with the
    /// particle size).
    pub tension_softening: TensionSoftening,
    /// The bonds' tension-shear interaction: "mohr_coulomb" (default) or "linear" (see
    /// [`TensionShear`]).
    pub tension_shear: TensionShear,
    /// Strengths that follow the strain rate (fib MC2010's dynamic increase factors, see
    /// `physics::rate` and `physics::bond::rate_scaled`): true or false. Default false (the
    /// paper's law has none).
    pub strain_rate_effect: bool,
    /// Residual softening coefficient alpha_y of eq 11. Default 0.1.
    pub alpha_y: f64,
    /// Deformation angle gamma_sf of eq 13 (q_sf = r gamma_sf). Default 0.01 (1 % shear strain
    /// at the end of softening): about 40 times the elastic shear angle at yield of the default
    /// concrete's bonds without compression (2.5e-4), and still 5 times it at the bonds'
    /// compressive peak, so softening is gradual. Not from the paper, which gives no value.
    pub gamma_sf: f64,
    /// Bond area as a multiple of the squared lattice spacing d^2. It sets the bond stiffness
    /// k_n = E A / L0 (and k_s through `bond_nu`) and, with the two bond factors below, the bond
    /// strengths. Default (absent): the area that gives the bonded FCC lattice the Young's
    /// modulus `young` along a cube axis (affine elasticity,
    /// [`crate::physics::lattice::young_100_per_bond_modulus`]): 0.5369 for bond_nu = 0.2, since
    /// with an area of d^2 the shear springs make the lattice 1.863 times stiffer than E (a
    /// tension test measures 1.855, `validation::uniaxial`).
    pub bond_area_factor: Option<f64>,
    /// Multiplies the bonds' tensile peak force and displacement (eqs 5-7 in tension) and their
    /// cohesion C_0 (eq 8), so that the bond's tension curve keeps its shape and its stiffness
    /// and the bonded lattice's tensile strength is `tensile_strength`. Default (absent):
    /// [`LATTICE_TENSILE_FACTOR`], measured with a uniaxial tension test of the default concrete
    /// along a cube axis. A material with other bond-law values (tan_phi, cohesion, gamma_sf,
    /// bond_nu, the strain at the peak) has another factor: measure it with `cargo run
    /// --release --example lattice_tension`.
    pub bond_tensile_factor: Option<f64>,
    /// Multiplies the bonds' compressive peak force and displacement (eqs 5-7 in compression),
    /// so that the bond's compression curve keeps its shape and its stiffness and the bonded
    /// lattice's uniaxial compressive strength is `compressive_strength`. Default (absent):
    /// [`LATTICE_COMPRESSIVE_FACTOR`], measured like the tensile one.
    pub bond_compressive_factor: Option<f64>,
    /// Multiplies the bonds' cohesion C_0 (eq 8) on top of `bond_tensile_factor`: the bonds'
    /// shear strength, calibrated apart from their tensile strength (a bonded packing in
    /// uniaxial compression fails by the shear of its inclined bonds, so this factor sets its
    /// compressive strength). Default (absent): 1 for the lattice, [`RANDOM_COHESION_FACTOR`]
    /// for a random packing.
    pub bond_cohesion_factor: Option<f64>,
    /// Multiplies the bonds' fracture energy so that the lattice dissipates `fracture_energy` per
    /// crack area (a crack crosses bonds whose areas do not sum to its own). Default (absent):
    /// [`LATTICE_FRACTURE_FACTOR`], measured with a tension bar (`validation::uniaxial`).
    pub bond_fracture_factor: Option<f64>,
    /// Interaction range gamma of a random packing's bonds (Scholtes and Donze 2013): besides its
    /// Laguerre neighbours, a particle is bonded to every particle closer than gamma (r_i + r_j),
    /// these bonds with the area rho pi min(r_i, r_j)^2, rho the packing's mean ratio of Laguerre
    /// face area to pi min(r)^2 (`geometry::packing::BodyGeometry::random`). More bonds
    /// per particle raise the compressive strength more than the tensile one. Default (absent):
    /// 1, the Laguerre neighbours alone. The factors above are calibrated for 1 only: a larger
    /// range makes the packing stiffer and stronger (VALIDATION.md, issue 12 part 5).
    pub bond_interaction_range: Option<f64>,
    /// Weibull modulus m of the bonds' strength scatter: each bond's strengths (tensile,
    /// compressive, cohesion) are multiplied by a factor from the Weibull distribution of
    /// modulus m and mean 1, drawn from the scene's seed, in random packings. Default (absent):
    /// no scatter. Concrete's tensile strength scatters with m of about 5 to 20 (coefficients of
    /// variation 0.2 to 0.06).
    pub weibull_modulus: Option<f64>,
    /// Damping ratio of the bond dash-pots (not in the paper; damps lattice vibrations).
    /// Default 0.05.
    pub bond_damping_ratio: f64,
    /// With `tension_softening = "popovics"`, a bond past its tensile peak is removed when its
    /// normal force has fallen below this fraction of the peak (eq 5's descending branch); with
    /// the fracture-energy softening it is removed where its force reaches zero. In compression a crushed bond is removed
    /// where the contact law's Hertz force meets eq 5 (a continuous handover, see
    /// `physics::bond::compression_handover`). Shear alone never removes a bond: after softening
    /// it keeps the residual alpha_y of eq 11.
    /// Default 0.1.
    pub break_ratio: f64,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            density: 2300.0,
            contact_e: 90e9,
            contact_nu: 0.2,
            contact_reference_diameter: None,
            friction: 0.5,
            damping_ratio: 1.0,
            young: 25e9,
            bond_nu: 0.2,
            compressive_strength: 24e6,
            tensile_strength: None,
            compressive_peak_strain: 0.002,
            tensile_peak_strain: 1e-4,
            cohesion: None,
            tan_phi: None,
            fracture_energy: None,
            tension_softening: TensionSoftening::FractureEnergy,
            tension_shear: TensionShear::MohrCoulomb,
            strain_rate_effect: false,
            alpha_y: 0.1,
            gamma_sf: 0.01,
            bond_area_factor: None,
            bond_tensile_factor: None,
            bond_compressive_factor: None,
            bond_cohesion_factor: None,
            bond_fracture_factor: None,
            bond_interaction_range: None,
            weibull_modulus: None,
            bond_damping_ratio: 0.05,
            break_ratio: 0.1,
        }
    }
}

impl Material {
    /// Mean tensile strength \[Pa\]: the given one or fib MC2010's 0.30 (f_cm - 8)^(2/3) (MPa).
    /// The scene validation requires f_cm > 8 MPa when it is absent.
    pub fn tensile_strength(&self) -> f64 {
        self.tensile_strength.unwrap_or_else(|| {
            0.30 * (self.compressive_strength / 1e6 - 8.0)
                .max(0.0)
                .powf(2.0 / 3.0)
                * 1e6
        })
    }

    /// Initial cohesion C_0 \[Pa\]: the given one or the Mohr-Coulomb envelope's.
    pub fn cohesion(&self) -> f64 {
        self.cohesion.unwrap_or_else(|| {
            mohr_coulomb_from_strengths(self.compressive_strength, self.tensile_strength()).0
        })
    }

    /// Initial friction coefficient (tan phi)_0: the given one or the Mohr-Coulomb envelope's.
    pub fn tan_phi(&self) -> f64 {
        self.tan_phi.unwrap_or_else(|| {
            mohr_coulomb_from_strengths(self.compressive_strength, self.tensile_strength()).1
        })
    }

    /// Fracture energy G_f \[J/m^2\]: the given one or fib MC2010's 73 f_cm^0.18.
    pub fn fracture_energy(&self) -> f64 {
        self.fracture_energy
            .unwrap_or_else(|| 73.0 * (self.compressive_strength / 1e6).powf(0.18))
    }

    /// The factor on the bonds' fracture energy: the given one or [`LATTICE_FRACTURE_FACTOR`].
    pub fn bond_fracture_factor(&self) -> f64 {
        self.bond_fracture_factor.unwrap_or(LATTICE_FRACTURE_FACTOR)
    }

    /// The bond area over d^2: the given one or the one that makes the lattice's modulus along
    /// a cube axis `young`.
    pub fn bond_area_factor(&self) -> f64 {
        self.bond_area_factor
            .unwrap_or_else(|| 1.0 / young_100_per_bond_modulus(self.bond_nu))
    }

    /// The factor on the bonds' tensile strength, tensile peak displacement and cohesion: the
    /// given one or [`LATTICE_TENSILE_FACTOR`].
    pub fn bond_tensile_factor(&self) -> f64 {
        self.bond_tensile_factor.unwrap_or(LATTICE_TENSILE_FACTOR)
    }

    /// The factor on the bonds' compressive strength and compressive peak displacement: the
    /// given one or [`LATTICE_COMPRESSIVE_FACTOR`].
    pub fn bond_compressive_factor(&self) -> f64 {
        self.bond_compressive_factor
            .unwrap_or(LATTICE_COMPRESSIVE_FACTOR)
    }

    /// Popovics N in compression and in tension (see [`popovics_n`]).
    pub fn popovics_n(&self) -> (Option<f64>, Option<f64>) {
        (
            popovics_n(
                self.young,
                self.compressive_strength,
                self.compressive_peak_strain,
            ),
            popovics_n(
                self.young,
                self.tensile_strength(),
                self.tensile_peak_strain,
            ),
        )
    }

    /// The contact law of eqs 1-4.
    pub fn contact_law(&self) -> ContactLaw<f64> {
        ContactLaw {
            e: self.contact_e,
            nu: self.contact_nu,
            mu: self.friction,
            zeta: self.damping_ratio,
            r_ref: self
                .contact_reference_diameter
                .map_or(0.0, |d| pair_radius(d, d)),
        }
    }

    /// Bond parameters for the FCC lattice's bonds of rest length `l0` between particles of
    /// diameter `d` and mass `m`. Panics if the Popovics N do not exist; the scene validates
    /// that first.
    pub fn bond_params(&self, l0: f64, d: f64, m: f64) -> BondParams<f64> {
        self.bond_params_for(
            l0,
            self.bond_area_factor() * d * d,
            d,
            0.5 * m,
            (
                self.bond_tensile_factor(),
                self.bond_compressive_factor(),
                self.bond_cohesion_factor.unwrap_or(1.0),
            ),
            self.bond_fracture_factor(),
        )
    }

    /// Bond parameters for a bond of a random packing: rest length `l0`, the Laguerre face's
    /// area `face_area` between particles of diameters `d_i`, `d_j` and masses `m_i`, `m_j`,
    /// strengths scaled by `scatter` (1 without a Weibull scatter). The factors are the random
    /// packing's (`RANDOM_*`, each overridden by the material's own key where given).
    #[allow(clippy::too_many_arguments)]
    pub fn random_bond_params(
        &self,
        l0: f64,
        face_area: f64,
        d_i: f64,
        d_j: f64,
        m_i: f64,
        m_j: f64,
        scatter: f64,
    ) -> BondParams<f64> {
        let area = self.bond_area_factor.unwrap_or(RANDOM_AREA_FACTOR) * face_area;
        let s = self.bond_tensile_factor.unwrap_or(RANDOM_TENSILE_FACTOR);
        let s_c = self
            .bond_compressive_factor
            .unwrap_or(RANDOM_COMPRESSIVE_FACTOR);
        let k_c = self.bond_cohesion_factor.unwrap_or(RANDOM_COHESION_FACTOR);
        let g = self.bond_fracture_factor.unwrap_or(RANDOM_FRACTURE_FACTOR);
        // The equal-size pair with the same eq 1 radius (harmonic mean) and the pair's mass.
        let d_eq = 2.0 * d_i * d_j / (d_i + d_j);
        self.bond_params_for(
            l0,
            area,
            d_eq,
            m_i * m_j / (m_i + m_j),
            (scatter * s, scatter * s_c, k_c),
            g,
        )
    }

    /// The bond law of a bond of rest length `l0`, cross-section `area`, between particles of
    /// (equivalent) diameter `d` and effective mass `m_eff`, with the tensile, compressive and
    /// cohesion factors `(s, s_c, k_c)` and the fracture-energy factor `g`.
    fn bond_params_for(
        &self,
        l0: f64,
        area: f64,
        d: f64,
        m_eff: f64,
        (s, s_c, k_c): (f64, f64, f64),
        g: f64,
    ) -> BondParams<f64> {
        let (n_c, n_t) = self.popovics_n();
        let (n_c, n_t) = (n_c.expect("validated"), n_t.expect("validated"));
        let (f_c, q_c) = (
            s_c * self.compressive_strength * area,
            s_c * self.compressive_peak_strain * l0,
        );
        let k_n = self.young * area / l0;
        let k_s = k_n / (2.0 * (1.0 + self.bond_nu));
        BondParams {
            l0,
            area,
            f_c,
            q_c,
            n_c,
            f_t: s * self.tensile_strength() * area,
            q_t: s * self.tensile_peak_strain * l0,
            n_t,
            k_s,
            c0: s * k_c * self.cohesion() * area,
            tan_phi0: self.tan_phi(),
            tension_cap: self.tension_shear == TensionShear::Linear,
            alpha_y: self.alpha_y,
            q_sf: 0.5 * d * self.gamma_sf,
            x_break_c: {
                // The pair's Hertz force at overlap q (eq 1), both particles of diameter d.
                let law = self.contact_law();
                let (e, nu) = (law.e, law.nu);
                let r_eff = contact_radius(pair_radius(d, d), law.r_ref);
                compression_handover(f_c, q_c, n_c, &|q| hertz_kn(e, nu, q, r_eff) * q)
            },
            x_break_t: popovics_break_ratio(n_t, self.break_ratio),
            // The softening's area f_t w_c / 2 is the bond's share of G_f: w_c = 2 g G_f A / f_t
            // with f_t the bond's peak force s f_t A, so w_c does not depend on the particle size.
            q_u: match self.tension_softening {
                TensionSoftening::FractureEnergy => {
                    s * self.tensile_peak_strain * l0
                        + 2.0 * g * self.fracture_energy() / (s * self.tensile_strength())
                }
                TensionSoftening::Popovics => 0.0,
            },
            rate_effect: self.strain_rate_effect,
            c_n: 2.0 * self.bond_damping_ratio * (m_eff * k_n).sqrt(),
            c_s: 2.0 * self.bond_damping_ratio * (m_eff * k_s).sqrt(),
            zeta: self.bond_damping_ratio,
            fracture: true,
        }
    }
}

/// The tip force that cracks a solid frustum cantilever in bending \[N\]: a leg of length `length`
/// from its root (radius `r_root`) to its tip (radius `r_tip`) loaded across its axis at the tip.
/// At distance s from the tip the bending stress is 32 P s / (pi d(s)^3), d(s) = 2 r_tip +
/// 2 (r_root - r_tip) s / length; it is largest at s* = r_tip length / (2 (r_root - r_tip)) (or
/// at the root if s* lies beyond it), and the leg cracks when it reaches `f_t`:
/// P_c = f_t pi d(s*)^3 / (32 s*). Elementary beam theory, for the rigid-until-loaded threshold
/// of a block ("the force that cracks it"); a tetrapod's legs merge near the centre, so the
/// estimate is rough by the leg's stubbiness (length / diameter about 1.3 for a tetrapod).
pub fn frustum_cantilever_crack_force(r_tip: f64, r_root: f64, length: f64, f_t: f64) -> f64 {
    let s = if r_root > r_tip {
        (r_tip * length / (2.0 * (r_root - r_tip))).min(length)
    } else {
        length
    };
    let d = 2.0 * r_tip + 2.0 * (r_root - r_tip) * s / length;
    f_t * std::f64::consts::PI * d.powi(3) / (32.0 * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cohesion_factor_scales_the_bonds_cohesion_and_nothing_else() {
        let a = Material::default();
        let b = Material {
            bond_cohesion_factor: Some(2.5 * RANDOM_COHESION_FACTOR),
            ..Material::default()
        };
        let args = (0.05, 2e-3, 0.05, 0.05, 300.0, 300.0, 1.0);
        let p = |m: &Material| {
            let (l0, face, d_i, d_j, m_i, m_j, sc) = args;
            m.random_bond_params(l0, face, d_i, d_j, m_i, m_j, sc)
        };
        let (pa, pb) = (p(&a), p(&b));
        assert!((pb.c0 / pa.c0 - 2.5).abs() < 1e-12);
        assert_eq!(
            (pa.f_t, pa.q_t, pa.f_c, pa.k_s),
            (pb.f_t, pb.q_t, pb.f_c, pb.k_s)
        );
        // The lattice's bonds take it too (default 1).
        let (la, lb) = (
            a.bond_params(0.05, 0.05, 300.0),
            b.bond_params(0.05, 0.05, 300.0),
        );
        assert!((lb.c0 / la.c0 - 2.5 * RANDOM_COHESION_FACTOR).abs() < 1e-12);
    }

    #[test]
    fn the_frustum_cantilever_cracks_where_s_over_d_cubed_peaks() {
        // A cylinder (no taper): the root section, P = f_t pi d^3 / (32 L); by hand with
        // f_t = 3 MPa, d = 1 m, L = 2 m: 147,262.16 N.
        let p = frustum_cantilever_crack_force(0.5, 0.5, 2.0, 3e6);
        assert!((p / 147_262.155_637_021_55 - 1.0).abs() < 1e-12, "{p}");
    }

    #[test]
    fn gamma_and_the_weibull_factor_have_their_known_values() {
        assert!((gamma(5.0) / 24.0 - 1.0).abs() < 1e-13);
        assert!((gamma(0.5) / std::f64::consts::PI.sqrt() - 1.0).abs() < 1e-13);
        assert!((gamma(1.1) - 0.951_350_769_866_873_2).abs() < 1e-13);
        // Mean 1 and the coefficient of variation of a Weibull of modulus 10,
        // sqrt(Gamma(1.2) / Gamma(1.1)^2 - 1) = 0.1203, by the midpoint rule over u.
        let n = 200_000;
        let xs: Vec<f64> = (0..n)
            .map(|k| weibull_strength_factor((k as f64 + 0.5) / n as f64, 10.0))
            .collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((mean - 1.0).abs() < 1e-4, "{mean}");
        let cv = (gamma(1.2) / gamma(1.1).powi(2) - 1.0).sqrt();
        assert!(
            (var.sqrt() / mean - cv).abs() < 1e-3,
            "{} vs {cv}",
            var.sqrt()
        );
    }
}
