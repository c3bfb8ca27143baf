//! Concrete material defaults and the mapping from material values (stresses, strains) to the
//! bond forces and displacements of eqs 5-13 for a lattice of given spacing.

use super::bond::{compression_handover, popovics_break_ratio, popovics_n, BondParams};
use super::contact::ContactLaw;
use super::contact::{hertz_kn, pair_radius};
use super::lattice::young_100_per_bond_modulus;
use serde::{Deserialize, Serialize};

/// The default bond tensile factor (see [`Material::bond_tensile_factor`]): with it the default
/// concrete's lattice, its bonds' stiffness set by the default bond area, reaches a peak stress of
/// `tensile_strength` when pulled along a cube axis. Measured by `validation::uniaxial` (the
/// test `tests/lattice_tension.rs` holds it to 3 %).
pub const LATTICE_TENSILE_FACTOR: f64 = 0.682;

/// The default bond compressive factor (see [`Material::bond_compressive_factor`]): with it the
/// default concrete's lattice reaches a peak stress of `compressive_strength` when pushed along a
/// cube axis. Measured by `validation::uniaxial`.
pub const LATTICE_COMPRESSIVE_FACTOR: f64 = 0.332;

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
    /// Tensile strength \[Pa\]. Default: 0.23 f'c^(2/3) MPa (JSCE), 1.91 MPa for 24 MPa.
    pub tensile_strength: Option<f64>,
    /// Strain at the compressive peak. Default 0.002 (JSCE parabola's peak strain).
    pub compressive_peak_strain: f64,
    /// Strain at the tensile peak. Default 1e-4 (about f_t / E_c, the usual cracking strain).
    pub tensile_peak_strain: f64,
    /// Initial cohesion C_0 \[Pa\]. Default: equal to the tensile strength (cohesion of concrete
    /// is of the order of f_t).
    pub cohesion: Option<f64>,
    /// Initial friction coefficient (tan phi)_0. Default 1.0 (shear-friction coefficient of
    /// concrete, ACI 318 for roughened concrete; 0.8-1.0 is the usual range).
    pub tan_phi: f64,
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
    /// Damping ratio of the bond dash-pots (not in the paper; damps lattice vibrations).
    /// Default 0.05.
    pub bond_damping_ratio: f64,
    /// A bond past its tensile peak is removed when its normal force has fallen below this
    /// fraction of the peak (eq 5's descending branch). In compression a crushed bond is removed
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
            friction: 0.5,
            damping_ratio: 1.0,
            young: 25e9,
            bond_nu: 0.2,
            compressive_strength: 24e6,
            tensile_strength: None,
            compressive_peak_strain: 0.002,
            tensile_peak_strain: 1e-4,
            cohesion: None,
            tan_phi: 1.0,
            alpha_y: 0.1,
            gamma_sf: 0.01,
            bond_area_factor: None,
            bond_tensile_factor: None,
            bond_compressive_factor: None,
            bond_damping_ratio: 0.05,
            break_ratio: 0.1,
        }
    }
}

impl Material {
    /// Tensile strength \[Pa\]: the given one or JSCE's 0.23 f'c^(2/3) (f'c in MPa).
    pub fn tensile_strength(&self) -> f64 {
        self.tensile_strength
            .unwrap_or_else(|| 0.23 * (self.compressive_strength / 1e6).powf(2.0 / 3.0) * 1e6)
    }

    /// Initial cohesion C_0 \[Pa\].
    pub fn cohesion(&self) -> f64 {
        self.cohesion.unwrap_or_else(|| self.tensile_strength())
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
        }
    }

    /// Bond parameters for bonds of rest length `l0` between particles of diameter `d` and
    /// mass `m`. Panics if the Popovics N do not exist; the scene validates that first.
    pub fn bond_params(&self, l0: f64, d: f64, m: f64) -> BondParams<f64> {
        let (n_c, n_t) = self.popovics_n();
        let (n_c, n_t) = (n_c.expect("validated"), n_t.expect("validated"));
        let area = self.bond_area_factor() * d * d;
        let (s, s_c) = (self.bond_tensile_factor(), self.bond_compressive_factor());
        let (f_c, q_c) = (
            s_c * self.compressive_strength * area,
            s_c * self.compressive_peak_strain * l0,
        );
        let k_n = self.young * area / l0;
        let k_s = k_n / (2.0 * (1.0 + self.bond_nu));
        let m_eff = 0.5 * m;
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
            c0: s * self.cohesion() * area,
            tan_phi0: self.tan_phi,
            alpha_y: self.alpha_y,
            q_sf: 0.5 * d * self.gamma_sf,
            x_break_c: {
                // The pair's Hertz force at overlap q (eq 1), both particles of diameter d.
                let (e, nu, r_eff) = (self.contact_e, self.contact_nu, pair_radius(d, d));
                compression_handover(f_c, q_c, n_c, &|q| hertz_kn(e, nu, q, r_eff) * q)
            },
            x_break_t: popovics_break_ratio(n_t, self.break_ratio),
            c_n: 2.0 * self.bond_damping_ratio * (m_eff * k_n).sqrt(),
            c_s: 2.0 * self.bond_damping_ratio * (m_eff * k_s).sqrt(),
            zeta: self.bond_damping_ratio,
            fracture: true,
        }
    }
}
