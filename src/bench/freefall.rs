//! The paper's performance case (section 3(2), Fig. 4): N 80t blocks of about 700 particles in a
//! straight row, falling onto a floor at the same time. Reports per-stage time, particle-steps/s
//! and bond-steps/s.

use crate::engine::Engine;
use crate::real::Real;
use crate::run::Precision;
use crate::scene::{self, BodySpec, PlaneSpec, Scene, Shape};
use serde::Serialize;

/// A free-fall scene of `n` 80t blocks in a row along x, 7 m apart, standing, their lowest
/// points `gap` above the floor and falling at `speed`.
pub fn freefall_scene(n: usize, particles: usize, gap: f64, speed: f64) -> Scene {
    let t = crate::geometry::tetrapod::TetrapodDims::of_type("80t").expect("80t");
    let z = t.h - t.leg_length() + gap;
    let mut s: Scene = toml::from_str("").expect("empty scene");
    s.title = format!("free fall of {n} 80t blocks");
    s.resolution.particles_per_block = particles;
    s.bodies = (0..n)
        .map(|k| BodySpec {
            name: Some(format!("block{k}")),
            shape: Shape::Tetrapod,
            block_type: Some("80t".into()),
            dimensions_mm: None,
            size: None,
            position: [7.0 * k as f64, 0.0, z],
            axis: [0.0, 0.0, 1.0],
            angle_deg: 0.0,
            velocity: [0.0, 0.0, -speed],
            angular_velocity: [0.0; 3],
            material: "concrete".into(),
            fixed: false,
            rigid: false,
            diameter: None,
            particles: None,
        })
        .collect();
    s.planes = vec![PlaneSpec {
        name: Some("floor".into()),
        point: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
    }];
    s
}

/// One benchmark measurement.
#[derive(Clone, Debug, Serialize)]
pub struct FreefallResult {
    /// Blocks.
    pub blocks: usize,
    /// Particles.
    pub particles: usize,
    /// Bonds.
    pub bonds: usize,
    /// Threads.
    pub threads: usize,
    /// Precision.
    pub precision: String,
    /// Timed steps.
    pub steps: u64,
    /// Seconds per stage (UpdateGrid, ForceParticles, MoveParticles, DetermineDt).
    pub stage_seconds: Vec<(String, f64)>,
    /// Sum of the stages [s].
    pub total_seconds: f64,
    /// Particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Bond-steps per second.
    pub bond_steps_per_s: f64,
    /// Bond-steps per second per thread.
    pub bond_steps_per_s_per_thread: f64,
}

/// Runs the free-fall benchmark `repeat` times (each from the start: 10 untimed steps, then
/// `steps` timed ones) and returns the run with the median total time.
pub fn run_freefall(
    blocks: usize,
    particles: usize,
    steps: u64,
    threads: usize,
    precision: Precision,
    repeat: usize,
) -> FreefallResult {
    // Lowest points 2 mm above the floor at 3 m/s: the timed window contains the impact.
    let scene = freefall_scene(blocks, particles, 0.002, 3.0);
    let built = scene::build(&scene, "<freefall>").expect("benchmark scene builds");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let mut runs: Vec<FreefallResult> = (0..repeat.max(1))
        .map(|_| {
            pool.install(|| match precision {
                Precision::F64 => timed::<f64>(&built.model, blocks, steps, threads),
                Precision::F32 => timed::<f32>(&built.model, blocks, steps, threads),
            })
        })
        .collect();
    runs.sort_by(|a, b| a.total_seconds.total_cmp(&b.total_seconds));
    let mid = runs.len() / 2;
    runs.swap_remove(mid)
}

fn timed<T: Real>(
    model: &crate::engine::Model,
    blocks: usize,
    steps: u64,
    threads: usize,
) -> FreefallResult {
    let mut e = Engine::<T>::new(model).expect("benchmark model is valid");
    for _ in 0..10 {
        e.step().expect("stable");
    }
    let before = *e.timers();
    for _ in 0..steps {
        e.step().expect("stable");
    }
    let after = *e.timers();
    let st = |a: std::time::Duration, b: std::time::Duration| (a - b).as_secs_f64();
    let stage_seconds = vec![
        (
            "UpdateGrid".to_string(),
            st(after.update_grid, before.update_grid),
        ),
        (
            "ForceParticles".to_string(),
            st(after.force_particles, before.force_particles),
        ),
        (
            "MoveParticles".to_string(),
            st(after.move_particles, before.move_particles),
        ),
        (
            "DetermineDt".to_string(),
            st(after.determine_dt, before.determine_dt),
        ),
    ];
    let total: f64 = stage_seconds.iter().map(|s| s.1).sum();
    let (np, nb) = (e.n_particles(), e.n_bonds());
    let bsps = nb as f64 * steps as f64 / total;
    FreefallResult {
        blocks,
        particles: np,
        bonds: nb,
        threads,
        precision: T::NAME.to_string(),
        steps,
        stage_seconds,
        total_seconds: total,
        particle_steps_per_s: np as f64 * steps as f64 / total,
        bond_steps_per_s: bsps,
        bond_steps_per_s_per_thread: bsps / threads as f64,
    }
}
