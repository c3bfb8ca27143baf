//! A 0.5t tetrapod hitting a rigid wall (the paper's section 4(1), Fig. 6): peak collision force
//! against collision velocity, with the Hertz estimate for a sphere of the leg tip's radius and a
//! fitted power law F = a v^b.
//!
//! Set-up: gravity off, the wall the plane x = 0 (normal +x), the block moving along -x with one
//! leg pointing at the wall (tip first) or standing with its flank to the wall (side first, see
//! [`Orientation`]), its nearest particle 1 mm away. The peak force is the largest wall
//! force over the impact, sampled every step, until the block has left the wall.

use crate::engine::{Backend, BondMode};
use crate::geometry::tetrapod::TetrapodDims;
use crate::physics::concrete::Material;
use crate::scene::{BodySpec, PackingKind, PlaneSpec, Scene};
use serde::Serialize;

/// How the block of a wall collision is made, beyond the paper's set-up.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallVariant {
    /// Turns on the area-scaled contact (`Material::contact_reference_diameter`) with this
    /// reference diameter \[m\]; `None` is eq 1 per particle as printed.
    pub contact_reference_diameter: Option<f64>,
    /// How the block is filled (`resolution.packing`); FCC by default.
    pub packing: PackingKind,
    /// The scene's seed (the random packing's realisation).
    pub seed: u64,
    /// The bonds' dynamic increase factor of strength (`Material::strain_rate_effect`).
    pub strain_rate_effect: bool,
}

/// Which part of the block meets the wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Orientation {
    /// One leg pointing at the wall: its flat tip face hits (the Hertz comparison).
    Tip,
    /// The standing block moving horizontally, its upright leg parallel to the wall: it meets
    /// the wall with its flank, two lower legs touching at the edge of their tip faces. (No leg
    /// can touch a flat wall with its side first: the legs are 109.5 degrees apart, so another
    /// leg's tip always reaches further.)
    Side,
}

/// One collision.
#[derive(Clone, Debug, Serialize)]
pub struct WallImpact {
    /// Orientation.
    pub orientation: Orientation,
    /// Collision velocity [m/s].
    pub velocity: f64,
    /// Peak wall force from the DEM \[N\].
    pub peak_force: f64,
    /// Hertz estimate for a sphere of the tip radius \[N\].
    pub hertz_force: f64,
    /// Contact duration \[s\].
    pub duration: f64,
    /// Steps simulated.
    pub steps: u64,
}

/// The paper's resolution: about 700 particles per block, where its contact E = 90 GPa is a
/// calibration.
pub const PAPER_PARTICLES: usize = 700;

/// The particle diameter of the 0.5t block at the paper's resolution \[m\]: the reference
/// diameter of the area-scaled contact that keeps eq 1 as calibrated there.
pub fn paper_reference_diameter() -> f64 {
    TetrapodDims::of_type("0.5t")
        .expect("0.5t")
        .geometry(None, PAPER_PARTICLES)
        .diameter
}

/// The collision scene for one velocity and orientation, its block made as `variant` says.
pub fn wall_scene(
    velocity: f64,
    particles: usize,
    bonds: BondMode,
    orientation: Orientation,
    variant: &WallVariant,
) -> Scene {
    let mut s: Scene = toml::from_str("").expect("empty scene");
    s.seed = variant.seed;
    s.resolution.packing = variant.packing;
    s.materials.insert(
        "concrete".into(),
        Material {
            contact_reference_diameter: variant.contact_reference_diameter,
            strain_rate_effect: variant.strain_rate_effect,
            ..Material::default()
        },
    );
    s.effects.bonds = bonds;
    s.title = format!(
        "0.5t tetrapod against a rigid wall at {velocity} m/s, {} first",
        match orientation {
            Orientation::Tip => "tip",
            Orientation::Side => "side",
        }
    );
    s.effects.gravity = false;
    s.resolution.particles_per_block = particles;
    let t = TetrapodDims::of_type("0.5t").expect("0.5t");
    let block = BodySpec {
        velocity: [-velocity, 0.0, 0.0],
        ..BodySpec::tetrapod("block", "0.5t", [t.leg_length() + 0.3, 0.0, 0.0])
    };
    s.bodies = vec![match orientation {
        // Leg +z turned to -x (rotation about y by -90 degrees); its tip face at x = L.
        Orientation::Tip => BodySpec {
            axis: [0.0, 1.0, 0.0],
            angle_deg: -90.0,
            ..block
        },
        // Standing (identity): the lower legs at azimuths 120 and 240 degrees lead along -x.
        Orientation::Side => block,
    }];
    s.planes = vec![PlaneSpec::new(Some("wall"), [0.0; 3], [1.0, 0.0, 0.0])];
    s
}

/// Hertz peak force of a sphere of radius `r` and mass `m` hitting a rigid wall at `v`, with the
/// eq 1 stiffness (wall: d_j -> infinity): F = K^(2/5) (5/4 m v^2)^(3/5), K = (2/3) E/(1-nu^2) sqrt(r).
pub fn hertz_wall_peak(e: f64, nu: f64, r: f64, m: f64, v: f64) -> f64 {
    let k = 2.0 / 3.0 * e / (1.0 - nu * nu) * r.sqrt();
    k.powf(0.4) * (1.25 * m * v * v).powf(0.6)
}

/// Runs one collision.
pub fn impact(
    velocity: f64,
    particles: usize,
    bonds: BondMode,
    orientation: Orientation,
) -> WallImpact {
    impact_on(
        Backend::Cpu,
        velocity,
        particles,
        bonds,
        orientation,
        &WallVariant::default(),
    )
}

/// [`impact`] on a chosen backend (the peak is sampled every step: on the GPU a read-back per
/// step).
pub fn impact_on(
    backend: Backend,
    velocity: f64,
    particles: usize,
    bonds: BondMode,
    orientation: Orientation,
    variant: &WallVariant,
) -> WallImpact {
    let mut s = wall_scene(velocity, particles, bonds, orientation, variant);
    let built = crate::setup::build(&s, "<wall>").expect("wall scene builds");
    // Move the block so its nearest particle surface is 1 mm from the wall.
    let gap = built
        .model
        .particles
        .iter()
        .map(|p| p.x[0] - p.radius)
        .fold(f64::INFINITY, f64::min);
    s.bodies[0].position[0] -= gap - 1e-3;
    let built = crate::setup::build(&s, "<wall>").expect("wall scene builds");
    let mass: f64 = built.model.particles.iter().map(|p| p.mass).sum();
    let mat = Material::default();
    let tip = TetrapodDims::of_type("0.5t").expect("0.5t").r1;
    // Through the one driver, without output files; the observer samples the wall force every
    // step and ends the run 10 ms after the contact.
    s.time.end = 0.1;
    s.time.output_interval = 0.1;
    let mut obs = WallPeak {
        peak: 0.0,
        touched: false,
        t_on: 0.0,
        t_off: 0.0,
    };
    let opts = crate::driver::RunOptions {
        precision: crate::driver::Precision::F64,
        threads: rayon::current_num_threads(),
        out: None,
        progress: false,
        backend,
        checkpoint_every: None,
        stop: None,
        scene_text: String::new(),
        scene_file: "<wall>".into(),

        overwrite: false,
    };
    let summary = crate::driver::run_observed(&s, &built, &opts, &mut obs).expect("stable");
    let WallPeak {
        peak, t_on, t_off, ..
    } = obs;
    WallImpact {
        orientation,
        velocity,
        peak_force: peak,
        hertz_force: hertz_wall_peak(mat.contact_e, mat.contact_nu, tip, mass, velocity),
        duration: t_off - t_on,
        steps: summary.stats.steps,
    }
}

/// The largest wall force over an impact, sampled every step; ends the run 10 ms after the
/// contact.
struct WallPeak {
    peak: f64,
    touched: bool,
    t_on: f64,
    t_off: f64,
}

impl crate::driver::StepObserver<f64> for WallPeak {
    fn after_step(&mut self, e: &dyn crate::engine::Simulator<f64>) -> bool {
        let f = e.wall_forces()[0];
        let mag = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        if mag > 0.0 {
            if !self.touched {
                self.t_on = e.time();
            }
            self.touched = true;
            self.t_off = e.time();
            self.peak = self.peak.max(mag);
        } else if self.touched && e.time() - self.t_off > 0.01 {
            return false;
        }
        true
    }
}

/// Least-squares fit of F = a v^b to (v, F); returns (a, b).
pub fn power_law(points: &[(f64, f64)]) -> (f64, f64) {
    let (ln_a, b) =
        crate::validation::regression::line_fit(points.iter().map(|&(v, f)| (v.ln(), f.ln())));
    (ln_a.exp(), b)
}

/// A sweep (the `sweep` command): every orientation at every speed, each with every seed.
pub struct Sweep<'a> {
    /// Impact speeds [m/s].
    pub velocities: &'a [f64],
    /// Particles per block.
    pub particles: usize,
    /// Bond law.
    pub bonds: BondMode,
    /// Orientations; the first is the one fitted and plotted.
    pub orientations: &'a [Orientation],
    /// The block's make (its `seed` is replaced by each of `seeds`).
    pub variant: WallVariant,
    /// The random packing's seeds (realisations): each runs at every speed.
    pub seeds: &'a [u64],
    /// Backend.
    pub backend: Backend,
}

/// One speed of one orientation: the peak force over the seeds.
#[derive(Clone, Copy, Debug)]
pub struct SweepPoint {
    /// Impact speed [m/s].
    pub velocity: f64,
    /// Mean peak force over the seeds \[N\].
    pub mean: f64,
    /// Its sample standard deviation \[N\] (0 with one seed).
    pub sd: f64,
    /// Seeds in the mean.
    pub seeds: usize,
}

/// One orientation over the speeds.
#[derive(Clone, Debug)]
pub struct SweepSeries {
    /// The orientation.
    pub orientation: Orientation,
    /// Its points, in the order of the speeds.
    pub points: Vec<SweepPoint>,
    /// F = a v^b fitted to the mean peaks, (a, b), with two speeds or more.
    pub fit: Option<(f64, f64)>,
}

/// What a sweep reports as it goes, in order: each impact, each speed's mean once its seeds are
/// done, each orientation once its speeds are done.
pub enum SweepEvent<'a> {
    /// One impact, with the seed of its block.
    Impact(u64, &'a WallImpact),
    /// One speed's mean over the seeds.
    Point(Orientation, &'a SweepPoint),
    /// One orientation's series.
    Series(&'a SweepSeries),
}

/// What a sweep found: a series per orientation and the Hertz estimate at each speed.
pub struct SweepResult {
    /// A series per orientation, in the order asked.
    pub series: Vec<SweepSeries>,
    /// (speed, Hertz peak for a sphere of the tip radius) at each speed.
    pub hertz: Vec<(f64, f64)>,
}

/// Runs the sweep's impacts one after another, telling `report` as it goes.
pub fn sweep(s: &Sweep, mut report: impl FnMut(SweepEvent)) -> SweepResult {
    let mut out = SweepResult {
        series: Vec::new(),
        hertz: Vec::new(),
    };
    for &o in s.orientations {
        let mut points = Vec::with_capacity(s.velocities.len());
        for &v in s.velocities {
            let mut peaks = Vec::with_capacity(s.seeds.len());
            for &seed in s.seeds {
                let variant = WallVariant { seed, ..s.variant };
                let r = impact_on(s.backend, v, s.particles, s.bonds, o, &variant);
                report(SweepEvent::Impact(seed, &r));
                if out.hertz.len() < s.velocities.len() && peaks.is_empty() {
                    out.hertz.push((v, r.hertz_force));
                }
                peaks.push(r.peak_force);
            }
            let (mean, sd) = crate::validation::regression::mean_sd(&peaks);
            let p = SweepPoint {
                velocity: v,
                mean,
                sd,
                seeds: peaks.len(),
            };
            report(SweepEvent::Point(o, &p));
            points.push(p);
        }
        let mv: Vec<(f64, f64)> = points.iter().map(|p| (p.velocity, p.mean)).collect();
        let series = SweepSeries {
            orientation: o,
            fit: (mv.len() >= 2).then(|| power_law(&mv)),
            points,
        };
        report(SweepEvent::Series(&series));
        out.series.push(series);
    }
    out
}
