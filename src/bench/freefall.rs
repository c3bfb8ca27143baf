//! The paper's performance case (section 3(2), Fig. 4): N 80t blocks of about 700 particles in a
//! straight row, falling onto a floor at the same time. Reports per-stage time, particle-steps/s
//! and bond-steps/s.

use crate::driver::Precision;
use crate::engine::gpu::{GpuEngine, GpuReal};
use crate::engine::{
    advance_uninterrupted, Engine, EngineError, Mutate, Query, Simulator, StageTimers, Until,
};
use crate::loads::{shadow_areas, Schedule, SurfaceLoad, Table};
use crate::real::Real;
use crate::scene::{BodySpec, PlaneSpec, Scene};
use serde::Serialize;

/// A free-fall scene of `n` 80t blocks in a row along x, 7 m apart, standing, their lowest
/// particle surfaces `gap` above the floor and falling at `speed`. (Until 2026-12-15 the
/// shape's lowest point was placed `gap` above the floor, which left the particles about 57 mm
/// above it: the benchmark's timed window then held no impact.)
pub fn freefall_scene(n: usize, particles: usize, gap: f64, speed: f64) -> Scene {
    let t = crate::geometry::tetrapod::TetrapodDims::of_type("80t").expect("80t");
    let z = t.h - t.leg_length() + gap;
    let mut s: Scene = toml::from_str("").expect("empty scene");
    s.title = format!("free fall of {n} 80t blocks");
    s.resolution.particles_per_block = particles;
    s.bodies = (0..n)
        .map(|k| BodySpec {
            velocity: [0.0, 0.0, -speed],
            lowest_surface: Some(gap),
            ..BodySpec::tetrapod(&format!("block{k}"), "80t", [7.0 * k as f64, 0.0, z])
        })
        .collect();
    s.planes = vec![PlaneSpec::new(Some("floor"), [0.0; 3], [0.0, 0.0, 1.0])];
    s
}

pub use crate::engine::Backend;

/// One benchmark measurement.
#[derive(Clone, Debug, Serialize)]
pub struct FreefallResult {
    /// Backend.
    pub backend: Backend,
    /// Device (CPU threads or the GPU adapter's name).
    pub device: String,
    /// Blocks.
    pub blocks: usize,
    /// Particles.
    pub particles: usize,
    /// Bonds.
    pub bonds: usize,
    /// Threads (CPU).
    pub threads: usize,
    /// Precision.
    pub precision: String,
    /// Timed steps.
    pub steps: u64,
    /// Seconds per stage in the paper's order: UpdateGrid, ForceParticles, MoveParticles,
    /// DetermineDt. On the GPU: the batched total split in the proportions of a stage-by-stage
    /// synchronised profile.
    pub stage_seconds: Vec<(String, f64)>,
    /// Total wall-clock time of the timed steps \[s\] (the median run).
    pub total_seconds: f64,
    /// Smallest and largest total over the repeats \[s\].
    pub total_min_max: (f64, f64),
    /// Repeats.
    pub repeats: usize,
    /// Sum of the four stage timers \[s\] (CPU; less than the total by the bookkeeping between
    /// stages).
    pub stage_sum_seconds: f64,
    /// Mean number of intact bonds per timed step (the bonds the kernels evaluate).
    pub intact_bonds: f64,
    /// Whether a wave load (a pressure profile on the blocks' exposed faces) was evaluated
    /// every step.
    pub load: bool,
    /// Particles the load reaches (positive tributary area).
    pub loaded_particles: usize,
    /// Particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Intact-bond-steps per second.
    pub bond_steps_per_s: f64,
    /// Bond-steps per second per thread (CPU) or per device (GPU).
    pub bond_steps_per_s_per_thread: f64,
}

/// A wave-like load for the benchmark: a pressure falling linearly from 1e5 Pa at z = 0 to 0 at
/// z = 10 m, pushing along +y (across the row, so every block shows its face) on the faces seen
/// from upstream, with a 1 s / 5 s periodic schedule (the breakwater case's shape, not its
/// values).
pub fn bench_load(model: &crate::engine::Model) -> SurfaceLoad {
    let x: Vec<[f64; 3]> = model.particles.iter().map(|p| p.x).collect();
    let r: Vec<f64> = model.particles.iter().map(|p| p.radius).collect();
    let cell = 0.25 * r.iter().cloned().fold(f64::INFINITY, f64::min);
    SurfaceLoad {
        name: "bench wave".into(),
        direction: [0.0, 1.0, 0.0],
        profile: Table {
            x: vec![0.0, 10.0],
            y: vec![1e5, 0.0],
        },
        schedule: Schedule {
            table: Table {
                x: vec![0.0, 0.5, 1.0, 5.0],
                y: vec![0.0, 1.0, 0.0, 0.0],
            },
            period: Some(5.0),
            start: 0.0,
        },
        area: shadow_areas(&x, &r, &vec![true; x.len()], [0.0, 1.0, 0.0], cell),
        flow: None,
    }
}

/// Runs the free-fall benchmark `repeat` times (each from the start: 10 untimed steps, then
/// `steps` timed ones) and returns the run with the median total time, with the smallest and
/// largest total. With `load`, [`bench_load`] is evaluated every step; `random_packing` fills
/// the blocks with the random packing.
#[allow(clippy::too_many_arguments)]
pub fn run_freefall(
    backend: Backend,
    blocks: usize,
    particles: usize,
    steps: u64,
    threads: usize,
    precision: Precision,
    repeat: usize,
    load: bool,
    random_packing: bool,
) -> Result<FreefallResult, EngineError> {
    // Lowest points 2 mm above the floor at 3 m/s: the timed window contains the impact.
    let mut scene = freefall_scene(blocks, particles, 0.002, 3.0);
    if random_packing {
        scene.resolution.packing = crate::scene::PackingKind::Random;
    }
    let built = crate::setup::build(&scene, "<freefall>")
        .map_err(|e| EngineError::Invalid(format!("the benchmark's scene: {e}")))?;
    let load = load.then(|| bench_load(&built.model));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let mut runs = Vec::new();
    for _ in 0..repeat.max(1) {
        let r = match (backend, precision) {
            (Backend::Cpu, Precision::F64) => {
                pool.install(|| timed_cpu::<f64>(&built.model, &load, blocks, steps, threads))?
            }
            (Backend::Cpu, Precision::F32) => {
                pool.install(|| timed_cpu::<f32>(&built.model, &load, blocks, steps, threads))?
            }
            (Backend::Gpu, Precision::F64) => {
                pool.install(|| timed_gpu::<f64>(&built.model, &load, blocks, steps))?
            }
            (Backend::Gpu, Precision::F32) => {
                pool.install(|| timed_gpu::<f32>(&built.model, &load, blocks, steps))?
            }
        };
        runs.push(r);
    }
    runs.sort_by(|a, b| a.total_seconds.total_cmp(&b.total_seconds));
    let range = (runs[0].total_seconds, runs[runs.len() - 1].total_seconds);
    let n = runs.len();
    let mut median = runs.swap_remove(n / 2);
    median.total_min_max = range;
    median.repeats = n;
    Ok(median)
}

fn stages(t: &StageTimers) -> Vec<(String, f64)> {
    vec![
        ("UpdateGrid".to_string(), t.update_grid.as_secs_f64()),
        (
            "ForceParticles".to_string(),
            t.force_particles.as_secs_f64(),
        ),
        ("MoveParticles".to_string(), t.move_particles.as_secs_f64()),
        ("DetermineDt".to_string(), t.determine_dt.as_secs_f64()),
    ]
}

#[allow(clippy::too_many_arguments)]
fn result(
    backend: Backend,
    device: String,
    blocks: usize,
    np: usize,
    nb: usize,
    threads: usize,
    precision: &str,
    steps: u64,
    stage_seconds: Vec<(String, f64)>,
    total: f64,
    intact_bonds: f64,
    load: Option<&SurfaceLoad>,
) -> FreefallResult {
    let bsps = intact_bonds * steps as f64 / total;
    let stage_sum_seconds = stage_seconds.iter().map(|(_, t)| t).sum();
    FreefallResult {
        backend,
        device,
        blocks,
        particles: np,
        bonds: nb,
        threads,
        precision: precision.to_string(),
        steps,
        stage_seconds,
        total_seconds: total,
        total_min_max: (total, total),
        repeats: 1,
        stage_sum_seconds,
        intact_bonds,
        load: load.is_some(),
        loaded_particles: load.map_or(0, |l| l.area.iter().filter(|a| **a > 0.0).count()),
        particle_steps_per_s: np as f64 * steps as f64 / total,
        bond_steps_per_s: bsps,
        bond_steps_per_s_per_thread: bsps / threads.max(1) as f64,
    }
}

fn timed_cpu<T: Real>(
    model: &crate::engine::Model,
    load: &Option<SurfaceLoad>,
    blocks: usize,
    steps: u64,
    threads: usize,
) -> Result<FreefallResult, EngineError> {
    let mut e = Engine::<T>::new(model)?;
    if let Some(l) = load {
        e.add_load(l.clone())?;
    }
    advance_uninterrupted(&mut e, Until::Steps(10), None)?;
    let before = e.timers();
    // The intact bonds summed over the steps' starts, for the bond-steps: the count before the
    // first, then after each but the last.
    let mut intact = if steps > 0 { e.n_intact_bonds() } else { 0 };
    let t0 = std::time::Instant::now();
    let mut counted = 0u64;
    let mut count = |s: &dyn Simulator<T>| {
        counted += 1;
        if counted < steps {
            intact += s.n_bonds() - s.bond_counts().1;
        }
        true
    };
    advance_uninterrupted(&mut e, Until::Steps(steps), Some(&mut count))?;
    let total = t0.elapsed().as_secs_f64();
    let after = e.timers();
    let diff = StageTimers {
        update_grid: after.update_grid - before.update_grid,
        force_particles: after.force_particles - before.force_particles,
        move_particles: after.move_particles - before.move_particles,
        determine_dt: after.determine_dt - before.determine_dt,
        wall: after.wall - before.wall,
        steps,
        energy_steps: after.energy_steps - before.energy_steps,
        energy_wall: after.energy_wall - before.energy_wall,
    };
    Ok(result(
        Backend::Cpu,
        format!("CPU, {threads} thread(s)"),
        blocks,
        e.n_particles(),
        e.n_bonds(),
        threads,
        T::NAME,
        steps,
        stages(&diff),
        total,
        intact as f64 / steps.max(1) as f64,
        load.as_ref(),
    ))
}

fn timed_gpu<T: GpuReal>(
    model: &crate::engine::Model,
    load: &Option<SurfaceLoad>,
    blocks: usize,
    steps: u64,
) -> Result<FreefallResult, EngineError> {
    let mut g = GpuEngine::<T>::new(model)?;
    if let Some(l) = load {
        g.add_load(l.clone())?;
    }
    advance_uninterrupted(&mut g, Until::Steps(10), None)?;
    // Batched rate: all steps in few command buffers, no synchronisation between stages; the
    // intact bonds are counted per batch (the counters are read back after each).
    let t0 = std::time::Instant::now();
    let (mut left, mut intact) = (steps, 0usize);
    while left > 0 {
        let k = left.min(g.batch as u64);
        intact += g.n_intact_bonds() * k as usize;
        advance_uninterrupted(&mut g, Until::Steps(k), None)?;
        left -= k;
    }
    let total = t0.elapsed().as_secs_f64();
    // Stage proportions from a synchronised profile of a few steps.
    let prof = g.stage_profile(steps.clamp(1, 20))?;
    let sum = prof.total().as_secs_f64().max(1e-12);
    let split: Vec<(String, f64)> = stages(&prof)
        .into_iter()
        .map(|(n, t)| (n, t / sum * total))
        .collect();
    Ok(result(
        Backend::Gpu,
        g.adapter().name.clone(),
        blocks,
        g.n_particles(),
        g.n_bonds(),
        1,
        T::NAME,
        steps,
        split,
        total,
        intact as f64 / steps.max(1) as f64,
        load.as_ref(),
    ))
}
