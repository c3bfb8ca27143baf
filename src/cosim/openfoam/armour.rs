//! The armour layer in the flume: the DEM's blocks as a porous zone of the fluid, and the
//! fluid's field on the blocks.
//!
//! The zone is made from the DEM's armour particles (`topoSet`: the cells within a particle's
//! radius of its centre in the flume's x-z plane, and each cell that holds a centre), its
//! porosity from the particles' solid volume against the zone's bulk volume in the DEM's
//! slice, n = 1 - sum V_i / (V_zone W / D) (W the slice's width, D the flume's depth), and its
//! resistance is OpenFOAM's Darcy-Forchheimer source (`explicitPorositySource`) with van
//! Gent's coefficients for the unit's nominal diameter D_n ([`van_gent`]).
//!
//! Every window the fluid's velocity, phase fraction and pressure are sampled at each armour
//! particle's centre and at ± `gradient_step` beside it in x and z (OpenFOAM's `probes`,
//! interpolated from the cell values, `cellPoint`), and each particle takes
//! ([`particle_force`]):
//! - the resistance of its share of the zone, (mu d + rho f |u| / 2) u V_i / (1 - n): what the
//!   fluid loses to the porous zone there, so the blocks take the fluid's own momentum sink;
//! - the Froude-Krylov force of the wave, -V_i grad(p - p_still), with p_still the still
//!   water's rho_w g (swl - z) below the still water level (its buoyancy is `[water]`'s).
//!
//! The partner's own totals for the check, from OpenFOAM's function objects: the porous force
//! (`forces` with `porosity yes`) and -(1 - n) times the volume integral of grad p over the zone
//! (`volFieldValue`), both scaled from the flume's depth to the slice.

pub use crate::cosim::ArmourParticle;

/// What the scene asks of the armour zone.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmourSpec {
    /// The flume's x of the DEM's x = 0 (the DEM's x runs along the flume's) \[m\].
    pub x_origin: f64,
    /// Van Gent's laminar coefficient alpha (1000 for rock, van Gent 1995).
    pub alpha: f64,
    /// Van Gent's turbulent coefficient beta (1.1 for rock, van Gent 1995).
    pub beta: f64,
    /// The distance beside a particle's centre the pressure gradient is sampled at \[m\].
    pub gradient_step: f64,
    /// The particles, in the DEM partner's armour order.
    pub particles: Vec<ArmourParticle>,
}

/// The zone's porous medium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Porous {
    /// Porosity n.
    pub porosity: f64,
    /// Darcy coefficient d \[1/m^2\] (OpenFOAM's `d`: the source mu d u).
    pub d: f64,
    /// Forchheimer coefficient f \[1/m\] (OpenFOAM's `f`: the source rho f |u| u / 2).
    pub f: f64,
}

/// Van Gent's (1995) Darcy-Forchheimer coefficients for a porous layer of units of nominal
/// diameter `d_n` and porosity `n`, as OpenFOAM's `DarcyForchheimer` takes them: the pressure
/// gradient a u + b |u| u of the filter velocity u with a = alpha (1 - n)^2 / n^3 nu / d_n^2 and
/// b = beta (1 - n) / n^3 / d_n (van Gent, "Wave interaction with permeable coastal
/// structures", 1995; the form of del Jesus et al. 2012, IH-FOAM), so d = alpha (1 - n)^2 /
/// (n^3 d_n^2) and f = 2 beta (1 - n) / (n^3 d_n).
pub fn van_gent(n: f64, d_n: f64, alpha: f64, beta: f64) -> Porous {
    Porous {
        porosity: n,
        d: alpha * (1.0 - n).powi(2) / (n.powi(3) * d_n * d_n),
        f: 2.0 * beta * (1.0 - n) / (n.powi(3) * d_n),
    }
}

/// The fluid where a particle stands, sampled by the flume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidSample {
    /// The velocity (x, y, z) \[m/s\].
    pub u: [f64; 3],
    /// The water's phase fraction.
    pub alpha: f64,
    /// The pressure gradient (x, y, z) \[Pa/m\].
    pub grad_p: [f64; 3],
}

/// The two phases' densities \[kg/m^3\] and kinematic viscosities \[m^2/s\] (water, air).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phases {
    /// Water's density.
    pub rho_water: f64,
    /// Air's density.
    pub rho_air: f64,
    /// Water's kinematic viscosity.
    pub nu_water: f64,
    /// Air's kinematic viscosity.
    pub nu_air: f64,
}

/// The fluid's force on one armour particle \[N\] (its resistance share and the wave's
/// Froude-Krylov force, see the module's documentation), with `volume` its solid volume, `z`
/// its height against the still water level `swl` (the flume's), `g` gravity's magnitude.
/// Returns (resistance, Froude-Krylov).
pub fn particle_force(
    s: &FluidSample,
    volume: f64,
    porous: &Porous,
    phases: &Phases,
    z_above_swl: f64,
    g: f64,
) -> ([f64; 3], [f64; 3]) {
    let a = s.alpha.clamp(0.0, 1.0);
    let rho = a * phases.rho_water + (1.0 - a) * phases.rho_air;
    let mu = a * phases.rho_water * phases.nu_water + (1.0 - a) * phases.rho_air * phases.nu_air;
    let speed = (s.u[0] * s.u[0] + s.u[1] * s.u[1] + s.u[2] * s.u[2]).sqrt();
    let bulk = volume / (1.0 - porous.porosity);
    let c = (mu * porous.d + 0.5 * rho * porous.f * speed) * bulk;
    let drag = s.u.map(|u| c * u);
    // The still water's gradient below its level: d p_still / dz = -rho_w g.
    let still_z = if z_above_swl < 0.0 {
        -phases.rho_water * g
    } else {
        0.0
    };
    let fk = [
        -volume * s.grad_p[0],
        -volume * s.grad_p[1],
        -volume * (s.grad_p[2] - still_z),
    ];
    (drag, fk)
}

/// The flume's probe points for the particles: per particle its centre, then ± `step` in x,
/// then ± `step` in z, in the flume's coordinates (x_origin + x, `y`, swl + z).
pub fn probe_points(spec: &ArmourSpec, swl: f64, y: f64) -> Vec<[f64; 3]> {
    let h = spec.gradient_step;
    spec.particles
        .iter()
        .flat_map(|p| {
            let (x, z) = (spec.x_origin + p.x[0], swl + p.x[2]);
            [
                [x, y, z],
                [x + h, y, z],
                [x - h, y, z],
                [x, y, z + h],
                [x, y, z - h],
            ]
        })
        .collect()
}

/// The samples at the particles from the probes' values: `p` (5 per particle, in
/// [`probe_points`]' order), `u` and `alpha` at the probes (the centres' are used).
pub fn samples(p: &[f64], u: &[[f64; 3]], alpha: &[f64], step: f64) -> Vec<FluidSample> {
    (0..p.len() / 5)
        .map(|i| {
            let k = 5 * i;
            FluidSample {
                u: u[k],
                alpha: alpha[k],
                grad_p: [
                    (p[k + 1] - p[k + 2]) / (2.0 * step),
                    0.0,
                    (p[k + 3] - p[k + 4]) / (2.0 * step),
                ],
            }
        })
        .collect()
}

/// `system/topoSetDict` for the zone `armour` (see the module's documentation).
pub fn topo_set_dict(spec: &ArmourSpec, swl: f64, depth: f64) -> String {
    let mut actions = String::new();
    let mut first = true;
    for p in &spec.particles {
        let (x, z) = (spec.x_origin + p.x[0], swl + p.x[2]);
        actions.push_str(&format!(
            "    {{ name armourCells; type cellSet; action {}; source cylinderToCell; p1 ({x:e} {:e} {z:e}); p2 ({x:e} {:e} {z:e}); radius {:e}; }}\n",
            if first { "new" } else { "add" },
            -depth,
            2.0 * depth,
            p.radius
        ));
        first = false;
    }
    let points: Vec<String> = spec
        .particles
        .iter()
        .map(|p| {
            format!(
                "({:e} {:e} {:e})",
                spec.x_origin + p.x[0],
                0.5 * depth,
                swl + p.x[2]
            )
        })
        .collect();
    actions.push_str(&format!(
        "    {{ name armourCells; type cellSet; action add; source nearestToCell; points ({}); }}\n",
        points.join(" ")
    ));
    actions.push_str(
        "    { name armour; type cellZoneSet; action new; source setToCellZone; set armourCells; }\n",
    );
    format!(
        "FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n    object      topoSetDict;\n}}\n// Written by breakwater's OpenFOAM partner: the DEM's armour particles as the cell zone\n// \"armour\" (the cells within a particle's radius of its centre in x-z, and those holding a\n// centre).\nactions\n(\n{actions});\n"
    )
}

/// The zone's volume sample for `-postProcess` (its header has the zone's volume).
pub fn zone_volume_dict() -> &'static str {
    "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n    object      breakwaterZone;\n}\nfunctions\n{\n    breakwaterZone\n    {\n        type            volFieldValue;\n        libs            (fieldFunctionObjects);\n        regionType      cellZone;\n        name            armour;\n        operation       volIntegrate;\n        fields          (p);\n        writeFields     false;\n    }\n}\n"
}

/// The zone's volume from a `volFieldValue` output's header (`# Volume : V`).
pub fn zone_volume(text: &str) -> Option<f64> {
    text.lines()
        .find(|l| l.starts_with("# Volume"))
        .and_then(|l| l.split(':').nth(1))
        .and_then(|v| v.trim().parse().ok())
}

/// `constant/fvOptions`: the zone's Darcy-Forchheimer source.
pub fn fv_options(p: &Porous) -> String {
    format!(
        "FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n    object      fvOptions;\n}}\n// Written by breakwater's OpenFOAM partner: the armour's resistance (van Gent's\n// coefficients, porosity {n:.6}).\narmourPorosity\n{{\n    type            explicitPorositySource;\n    explicitPorositySourceCoeffs\n    {{\n        selectionMode   cellZone;\n        cellZone        armour;\n        type            DarcyForchheimer;\n        d   ({d:e} {d:e} {d:e});\n        f   ({f:e} {f:e} {f:e});\n        coordinateSystem\n        {{\n            type    cartesian;\n            origin  (0 0 0);\n            coordinateRotation {{ type axesRotation; e1 (1 0 0); e2 (0 1 0); }}\n        }}\n    }}\n}}\n",
        n = p.porosity,
        d = p.d,
        f = p.f
    )
}

/// The coupling's armour function objects (appended to `system/breakwaterCoupling`): the
/// probes, the porous force, the zone's pressure-gradient integral, each at every window's end.
pub fn function_objects(points: &[[f64; 3]], patch: &str, window: f64) -> String {
    let pts: Vec<String> = points
        .iter()
        .map(|p| format!("({:e} {:e} {:e})", p[0], p[1], p[2]))
        .collect();
    format!(
        r#"// The armour zone's field (src/cosim/openfoam/armour.rs).
breakwaterGradP
{{
    type            grad;
    libs            (fieldFunctionObjects);
    field           p;
    executeControl  adjustableRunTime;
    executeInterval {window:e};
    writeControl    none;
}}
breakwaterArmour
{{
    type            probes;
    libs            (sampling);
    fields          (p U alpha.water);
    interpolationScheme cellPoint;
    writeControl    adjustableRunTime;
    writeInterval   {window:e};
    probeLocations
    (
        {}
    );
}}
breakwaterPorous
{{
    type            forces;
    libs            (forces);
    writeControl    adjustableRunTime;
    writeInterval   {window:e};
    patches         ({patch});
    porosity        yes;
    rho             rho;
    CofR            (0 0 0);
    log             false;
}}
breakwaterZoneGradP
{{
    type            volFieldValue;
    libs            (fieldFunctionObjects);
    regionType      cellZone;
    name            armour;
    operation       volIntegrate;
    fields          (grad(p));
    writeControl    adjustableRunTime;
    writeInterval   {window:e};
    writeFields     false;
    log             false;
}}
"#,
        pts.join("\n        ")
    )
}

/// A probes output's row for time `t` (within `tol`): its values, vectors' components in turn.
pub fn probe_row(text: &str, t: f64, tol: f64) -> Option<Vec<f64>> {
    text.lines().rev().find_map(|l| {
        if l.starts_with('#') {
            return None;
        }
        let mut w = l.split_whitespace();
        let time: f64 = w.next()?.parse().ok()?;
        if (time - t).abs() > tol {
            return None;
        }
        l.replace(['(', ')'], " ")
            .split_whitespace()
            .skip(1)
            .map(|v| v.parse().ok())
            .collect()
    })
}

/// The vectors of a row for time `t` in a `forces` or `volFieldValue` output: every "( ... )"
/// group, in order.
pub fn vector_row(text: &str, t: f64, tol: f64) -> Option<Vec<[f64; 3]>> {
    let v = probe_row(text, t, tol)?;
    (v.len() % 3 == 0).then(|| v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn van_gents_coefficients_by_hand() {
        // n = 0.5, D_n = 3.26 m (an 80t tetrapod of 2300 kg/m^3), alpha 1000, beta 1.1:
        // d = 1000 x 0.25 / (0.125 x 10.6276) = 188.19, f = 2 x 1.1 x 0.5 / (0.125 x 3.26) = 2.6994.
        let p = van_gent(0.5, 3.26, 1000.0, 1.1);
        assert!((p.d - 1000.0 * 0.25 / (0.125 * 3.26 * 3.26)).abs() < 1e-9);
        assert!((p.d - 188.19).abs() < 0.01, "{}", p.d);
        assert!((p.f - 2.6994).abs() < 1e-4, "{}", p.f);
    }

    #[test]
    fn a_particles_share_of_the_resistance_and_the_waves_push() {
        let porous = Porous {
            porosity: 0.5,
            d: 100.0,
            f: 2.0,
        };
        let phases = Phases {
            rho_water: 1000.0,
            rho_air: 1.0,
            nu_water: 1e-6,
            nu_air: 1.5e-5,
        };
        // Water at 3 m/s along x, 4 m/s up: |u| = 5; a 2 m^3 particle stands for 4 m^3 of zone.
        let s = FluidSample {
            u: [3.0, 0.0, 4.0],
            alpha: 1.0,
            grad_p: [-500.0, 0.0, -1000.0 * 9.81 + 200.0],
        };
        let (drag, fk) = particle_force(&s, 2.0, &porous, &phases, -3.0, 9.81);
        let c = (1e-3 * 100.0 + 0.5 * 1000.0 * 2.0 * 5.0) * 4.0;
        assert!((drag[0] - 3.0 * c).abs() < 1e-9 && (drag[2] - 4.0 * c).abs() < 1e-9);
        // The wave's gradient only: the still water's is [water]'s buoyancy.
        assert!((fk[0] - 1000.0).abs() < 1e-9, "{fk:?}");
        assert!((fk[2] + 400.0).abs() < 1e-6, "{fk:?}");
        // Above the still water level the whole gradient is the wave's.
        let (_, fk) = particle_force(&s, 2.0, &porous, &phases, 1.0, 9.81);
        assert!((fk[2] - 2.0 * (1000.0 * 9.81 - 200.0)).abs() < 1e-6);
        // In air the resistance is air's.
        let dry = FluidSample { alpha: 0.0, ..s };
        let (drag, _) = particle_force(&dry, 2.0, &porous, &phases, 1.0, 9.81);
        let c = (1.5e-5 * 100.0 + 0.5 * 2.0 * 5.0) * 4.0;
        assert!((drag[0] - 3.0 * c).abs() < 1e-9);
    }

    #[test]
    fn probes_rows_and_gradients() {
        let text = "# Probe 0 (1 0.5 2)\n#  Time\n0.5  (1 0 2)  (3 0 4)\n1  (5 0 6)  (7 0 8)\n";
        assert_eq!(
            probe_row(text, 1.0, 1e-9).unwrap(),
            vec![5.0, 0.0, 6.0, 7.0, 0.0, 8.0]
        );
        assert!(probe_row(text, 0.75, 1e-9).is_none());
        let v = vector_row(text, 0.5, 1e-9).unwrap();
        assert_eq!(v, vec![[1.0, 0.0, 2.0], [3.0, 0.0, 4.0]]);
        // p = 10 x - 3 z at the five points of a particle at (0, 0): the central differences.
        let h = 0.5;
        let p = [0.0, 10.0 * h, -10.0 * h, -3.0 * h, 3.0 * h];
        let s = samples(&p, &[[1.0, 0.0, 0.0]; 5], &[1.0; 5], h);
        assert_eq!(s.len(), 1);
        assert!((s[0].grad_p[0] - 10.0).abs() < 1e-12 && (s[0].grad_p[2] + 3.0).abs() < 1e-12);
        assert_eq!(
            zone_volume(
                "# Region : cellZone armour\n# Cells : 42\n# Volume        : 2.10000000e+01\n"
            ),
            Some(21.0)
        );
    }
}
