//! The breakwater study: realisations of a `[breakwater]` scene, each packed from its own seed
//! and then run under the periodic wave load through the one driver, with what the paper's
//! section 5 looks at recorded as it runs: the wave force and the caisson wall's load over
//! time, per-block damage, displacement and rocking, impacts between blocks and against the
//! caisson, and how each damaged block failed (Fig. 10: a block dropping onto another; Fig. 11:
//! a block rocking against the caisson).
//!
//! Impacts: two bodies' contact that begins (absent at the previous sample) with a relative
//! speed of their centres of mass above [`IMPACT_SPEED`]; its peak force is the largest contact
//! force between the pair until they part. Contacts present from the packed start are resting
//! contacts, not impacts. Samples are taken every [`SAMPLE_INTERVAL`] of simulated time (an
//! 80t block's impact lasts a few milliseconds, so its peak is sampled to a few per cent).
//!
//! A damaged block's cause: each sample where its failed bonds grow is put down to the impact
//! it is in with the largest force now: with the caisson wall, "rocking against the caisson";
//! with a block below it (lower centre of mass) while it moves down, "dropping onto a block";
//! with another block otherwise, "hit by a block"; with no impact open, "under the wave load";
//! before the wave's loads start (`[wave]`'s and `[morison]`'s `start`), "settling before the
//! wave". The caisson wall's failed bonds are put down likewise: while a block's impact on it
//! is open ("rocking against the caisson", Fig. 11), before the wave (settling), or else to the
//! wave's load.
//!
//! The settling apart from the wave's response: a block's displacement, rotation and rocking
//! are measured from its pose when the wave's loads start; its motion from the packed start
//! until then is its settling, reported apart (`settling_displacement_m`, ...).

use super::pack::{pack, PackOptions, PackResult};
use crate::driver::{run_observed, RunError, RunOptions, StepObserver};
use crate::engine::{BlockFrame, Simulator};
use crate::scene::breakwater::WALL;
use crate::scene::Scene;
use crate::setup::Built;
use std::collections::BTreeMap;
use std::path::Path;

/// Sampling interval of the study \[s\].
pub const SAMPLE_INTERVAL: f64 = 5e-4;
/// Smallest relative speed of a contact's start for it to count as an impact [m/s].
pub const IMPACT_SPEED: f64 = 0.05;
/// Interval of the time-series rows \[s\].
pub const SERIES_INTERVAL: f64 = 0.01;

/// Causes of a block's failures (see the module doc).
pub const CAUSES: [&str; 5] = [
    "dropping onto a block",
    "rocking against the caisson",
    "hit by a block",
    "under the wave load",
    "settling before the wave",
];

/// The index in [`CAUSES`] of failures while dropping onto a block (Fig. 10).
pub const CAUSE_DROPPING: usize = 0;
/// The index in [`CAUSES`] of failures in the settling before the wave.
pub const CAUSE_SETTLING: usize = 4;

/// One impact.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Impact {
    /// Start time \[s\].
    pub time: f64,
    /// Body names.
    pub a: String,
    /// The other body.
    pub b: String,
    /// Against the caisson wall.
    pub against_caisson: bool,
    /// Relative speed of the centres of mass at the start [m/s].
    pub speed: f64,
    /// Largest contact force \[N\].
    pub peak_force: f64,
}

/// One block's record.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct BlockRecord {
    /// Name.
    pub name: String,
    /// Failed bonds at the end.
    pub failed: u32,
    /// Broken bonds at the end.
    pub broken: u32,
    /// Largest displacement of the centre of mass from its place when the wave's loads start
    /// (the packed start where they start at once) \[m\].
    pub max_displacement: f64,
    /// Largest rotation from its orientation when the wave's loads start \[deg\].
    pub max_rotation_deg: f64,
    /// Rocking amplitude: half the range of the rotation about the breakwater's axis (y)
    /// under the wave \[deg\].
    pub rocking_deg: f64,
    /// Largest displacement from the packed start before the wave's loads start: the
    /// settling \[m\].
    pub settling_displacement: f64,
    /// Largest rotation from the packed start before the wave's loads start \[deg\].
    pub settling_rotation_deg: f64,
    /// Impacts it took part in.
    pub impacts: u32,
    /// Failed bonds put down to each cause ([`CAUSES`]).
    pub failures_by_cause: [u32; 5],
    /// The cause with the most failures (empty if none failed).
    pub how: String,
    /// When it turned deformable \[s\]: 0 for a block deformable from the start, the release
    /// time of one rigid until loaded, None for one that stayed rigid.
    pub deformable_from: Option<f64>,
}

impl BlockRecord {
    /// Bonds failed after the settling: those a study puts down to the wave (or, in a control
    /// without it, to the slope's own collapse).
    pub fn failed_after_settling(&self) -> u32 {
        self.failed
            .saturating_sub(self.failures_by_cause[CAUSE_SETTLING])
    }
}

/// One row of the time series.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct SeriesRow {
    /// Time \[s\].
    pub time: f64,
    /// The wave force on everything, along x \[N\].
    pub wave_force: f64,
    /// The caisson wall's load along x: the wave on it and the blocks' contacts \[N\].
    pub wall_force: f64,
    /// Of that, from the blocks \[N\].
    pub wall_block_force: f64,
    /// The caisson wall's overturning moment about the caisson's landward heel (the base's
    /// level, `caisson_width` behind the wall's seaward face), from the same forces: positive
    /// turns the caisson landward \[N m\]. Goda's M_P times the slice's width, where only the
    /// wave acts; his uplift's M_U (the DEM has no caisson base) is not in it.
    pub wall_moment: f64,
    /// Of that, from the blocks \[N m\].
    pub wall_block_moment: f64,
    /// The caisson's reaction: the force its rigid body takes from the wall, along x \[N\].
    pub caisson_reaction: f64,
    /// Failed bonds in the blocks / in the wall.
    pub failed_blocks: u32,
    /// Failed bonds in the wall.
    pub failed_wall: u32,
}

/// A realisation's results.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Realisation {
    /// Seed.
    pub seed: u64,
    /// Packing time \[s\] and whether it came to rest.
    pub packing_time: f64,
    /// The packing came to rest.
    pub packed_at_rest: bool,
    /// Per block.
    pub blocks: Vec<BlockRecord>,
    /// Failed and broken bonds in the caisson wall.
    pub wall_failed: u32,
    /// Broken bonds in the wall.
    pub wall_broken: u32,
    /// Of the wall's failed bonds, those that failed while a block's impact on it was open
    /// (a block rocking or thrown against it, Fig. 11).
    pub wall_failed_impact: u32,
    /// Of the wall's failed bonds, those that failed before the wave's loads started.
    pub wall_failed_settling: u32,
    /// When the wave's loads start \[s\] (the earliest `start` of `[wave]` and `[morison]`).
    pub wave_start: f64,
    /// Impacts.
    pub impacts: Vec<Impact>,
    /// Time series.
    pub series: Vec<SeriesRow>,
    /// Peak wave force \[N\] and peak wall load \[N\].
    pub peak_wave_force: f64,
    /// Peak wall load \[N\].
    pub peak_wall_force: f64,
    /// Peak reaction of the caisson's body \[N\].
    pub peak_caisson_reaction: f64,
    /// The largest |overturning moment| of the wall's load about the caisson's heel \[N m\].
    pub peak_wall_moment: f64,
    /// Blocks that split: two or more pieces of intact bonds, each of at least 10 % of the
    /// block's particles.
    pub split_blocks: Vec<String>,
    /// Wall-clock seconds: packing, run.
    pub seconds: (f64, f64),
    /// The run's step statistics (steps, dt range, what limited dt).
    pub stats: crate::engine::RunStats,
    /// The energy dissipated over the run (damping, fracture, friction), the energy balance's
    /// remainder E_start + W_ext - E_end \[J\]: the one sign of every output and test (positive
    /// is dissipated, negative would be energy created).
    pub energy_dissipated: f64,
}

struct Episode {
    impact: Option<usize>,
}

struct Observer {
    frame: BlockFrame,
    names: Vec<String>,
    wall: usize,
    is_block: Vec<bool>,
    next_sample: f64,
    next_row: f64,
    start: Option<Vec<crate::engine::BlockState>>,
    open: BTreeMap<(u32, u32), Episode>,
    impacts: Vec<Impact>,
    records: Vec<BlockRecord>,
    rot_y: Vec<(f64, f64)>,
    last_failed: Vec<u32>,
    series: Vec<SeriesRow>,
    wall_particles: std::ops::Range<usize>,
    caisson_plane: Option<usize>,
    /// The caisson's landward heel, on the y axis: (x, 0, z) \[m\].
    heel: [f64; 3],
    last_z: Vec<f64>,
    dots: Vec<crate::output::plot::FaceDot>,
    split: Vec<String>,
    /// Per body: its clump (rigid or rigid until loaded), if any.
    clump_of_body: Vec<Option<usize>>,
    /// When the wave's loads start \[s\].
    wave_start: f64,
    /// The bodies when the wave's loads started (the reference of the wave's response).
    settled: Option<Vec<crate::engine::BlockState>>,
    /// The wall's failed bonds at the last sample, and those put down to impacts and to the
    /// settling.
    wall_last_failed: u32,
    wall_failed_impact: u32,
    wall_failed_settling: u32,
}

impl Observer {
    fn sample(&mut self, sim: &dyn Simulator<f64>) {
        let t = sim.time();
        let blocks = sim.blocks(&self.frame);
        let start = self.start.get_or_insert_with(|| blocks.clone()).clone();
        let contacts = sim.body_contacts();
        let first = self.open.is_empty() && self.impacts.is_empty() && self.series.is_empty();
        // Episodes: close the pairs no longer in contact, open new ones.
        let now: BTreeMap<(u32, u32), f64> = contacts
            .iter()
            .map(|c| {
                let f = c.force_on_a;
                ((c.a, c.b), (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt())
            })
            .collect();
        self.open.retain(|k, _| now.contains_key(k));
        for (&(a, b), &force) in &now {
            let (ai, bi) = (a as usize, b as usize);
            let rel = {
                let (va, vb) = (blocks[ai].velocity, blocks[bi].velocity);
                ((va[0] - vb[0]).powi(2) + (va[1] - vb[1]).powi(2) + (va[2] - vb[2]).powi(2)).sqrt()
            };
            let e = self.open.entry((a, b)).or_insert_with(|| {
                let impact = (!first && rel >= IMPACT_SPEED).then(|| {
                    self.impacts.push(Impact {
                        time: t,
                        a: self.names[ai].clone(),
                        b: self.names[bi].clone(),
                        against_caisson: ai == self.wall || bi == self.wall,
                        speed: rel,
                        peak_force: 0.0,
                    });
                    for k in [ai, bi] {
                        if self.is_block[k] {
                            self.records[k].impacts += 1;
                        }
                    }
                    self.impacts.len() - 1
                });
                Episode { impact }
            });
            if let Some(k) = e.impact {
                self.impacts[k].peak_force = self.impacts[k].peak_force.max(force);
            }
        }
        let releases = sim.clump_releases();
        let waved = t + 1e-12 >= self.wave_start;
        if waved && self.settled.is_none() {
            self.settled = Some(blocks.clone());
        }
        let reference: &[crate::engine::BlockState] = self.settled.as_deref().unwrap_or(&start);
        // The wall's new failures: before the wave, during a block's impact on it, or else.
        let wall_now = blocks[self.wall].failed;
        let wall_grew = wall_now.saturating_sub(self.wall_last_failed);
        if wall_grew > 0 {
            let w = self.wall as u32;
            if !waved {
                self.wall_failed_settling += wall_grew;
            } else if self
                .open
                .iter()
                .any(|(&(a, b), e)| e.impact.is_some() && (a == w || b == w))
            {
                self.wall_failed_impact += wall_grew;
            }
        }
        self.wall_last_failed = wall_now;
        // Per block: motion, rocking, damage and its cause.
        for (k, b) in blocks.iter().enumerate() {
            self.records[k].deformable_from = match self.clump_of_body[k] {
                None => Some(0.0),
                Some(c) => releases.get(c).copied().flatten(),
            };
            self.records[k].failed = b.failed;
            self.records[k].broken = b.broken;
            if !self.is_block[k] {
                continue;
            }
            // From the pose when the wave started (the packed start before it).
            let s0 = &reference[k];
            let d = (0..3)
                .map(|c| (b.centroid[c] - s0.centroid[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            let r = &mut self.records[k];
            // Rotation from the reference: q q0^-1 (both from the block's built frame).
            let q0 = s0.orientation;
            let q0i = [q0[0], -q0[1], -q0[2], -q0[3]];
            let q = crate::real::quat_mul(b.orientation, q0i);
            let rv = crate::real::quat_to_rotation_vector(q);
            let angle = (rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2])
                .sqrt()
                .to_degrees();
            if waved {
                r.max_displacement = r.max_displacement.max(d);
                r.max_rotation_deg = r.max_rotation_deg.max(angle);
                let ry = rv[1].to_degrees();
                let (lo, hi) = &mut self.rot_y[k];
                *lo = lo.min(ry);
                *hi = hi.max(ry);
                r.rocking_deg = 0.5 * (*hi - *lo);
            } else {
                r.settling_displacement = r.settling_displacement.max(d);
                r.settling_rotation_deg = r.settling_rotation_deg.max(angle);
            }
            let grew = b.failed.saturating_sub(self.last_failed[k]);
            if grew > 0 {
                // The open impact with the largest force now.
                let mut best: Option<(f64, usize)> = None;
                for (&(a, bb), e) in &self.open {
                    if e.impact.is_none() || (a as usize != k && bb as usize != k) {
                        continue;
                    }
                    let other = if a as usize == k { bb } else { a } as usize;
                    let f = now[&(a, bb)];
                    if best.is_none_or(|(bf, _)| f > bf) {
                        best = Some((f, other));
                    }
                }
                let cause = match best {
                    _ if !waved => 4,
                    Some((_, o)) if o == self.wall => 1,
                    Some((_, o)) => {
                        let moving_down = b.centroid[2] < self.last_z[k];
                        if blocks[o].centroid[2] < b.centroid[2] && moving_down {
                            0
                        } else {
                            2
                        }
                    }
                    None => 3,
                };
                r.failures_by_cause[cause] += grew;
            }
            self.last_failed[k] = b.failed;
            self.last_z[k] = b.centroid[2];
            r.failed = b.failed;
            r.broken = b.broken;
        }
        if t + 1e-12 >= self.next_row {
            self.next_row += SERIES_INTERVAL;
            let f = sim.applied_forces();
            let wave: f64 = f.iter().map(|v| v[0]).sum();
            let wave_wall: f64 = f[self.wall_particles.clone()].iter().map(|v| v[0]).sum();
            // The y component of (r - heel) x F: (z - z_h) F_x - (x - x_h) F_z.
            let h = self.heel;
            let moment_y = |r: [f64; 3], f: [f64; 3]| (r[2] - h[2]) * f[0] - (r[0] - h[0]) * f[2];
            let st = sim.state();
            let wave_moment: f64 = self
                .wall_particles
                .clone()
                .map(|i| moment_y(st.x[i], f[i]))
                .sum();
            // The blocks' contacts on the wall, as the force and moment on the wall; the moment
            // about the origin taken to the heel: M_h = M_0 - h x F.
            let (mut from_blocks, mut block_moment) = (0.0, 0.0);
            for c in &contacts {
                let sign = if c.a as usize == self.wall {
                    1.0
                } else if c.b as usize == self.wall {
                    -1.0
                } else {
                    continue;
                };
                let (fc, m0) = (c.force_on_a, c.moment_on_a);
                from_blocks += sign * fc[0];
                block_moment += sign * (m0[1] - (h[2] * fc[0] - h[0] * fc[2]));
            }
            self.series.push(SeriesRow {
                time: t,
                wave_force: wave,
                wall_force: wave_wall + from_blocks,
                wall_block_force: from_blocks,
                wall_moment: wave_moment + block_moment,
                wall_block_moment: block_moment,
                caisson_reaction: self.caisson_plane.map_or(0.0, |k| sim.wall_forces()[k][0]),
                failed_blocks: blocks
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| self.is_block[*k])
                    .map(|(_, b)| b.failed)
                    .sum(),
                failed_wall: blocks[self.wall].failed,
            });
        }
    }
}

impl StepObserver<f64> for Observer {
    fn after_step(&mut self, sim: &dyn Simulator<f64>) -> bool {
        if sim.time() + 1e-12 >= self.next_sample {
            self.next_sample += SAMPLE_INTERVAL;
            self.sample(sim);
        }
        true
    }

    fn finish(&mut self, sim: &dyn Simulator<f64>) {
        self.sample(sim);
        // The cross-section: every particle projected on x-z, failed ones black, the wall blue.
        let st = sim.state();
        let (failed, broken) = crate::engine::blocks::particle_damage(&st);
        self.dots = (0..st.x.len())
            .map(|i| crate::output::plot::FaceDot {
                at: [st.x[i][0], st.x[i][2]],
                radius: st.radius[i],
                failed: failed[i] != 0,
                broken: broken[i] > 0,
                supported: self.wall_particles.contains(&i) && failed[i] == 0,
            })
            .collect();
        // Split blocks: pieces of the intact-bond graph, per body.
        let n = st.x.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for (k, bs) in st.bond_state.iter().enumerate() {
            if bs.status & crate::physics::bond::status::BROKEN == 0 {
                let (a, b) = (
                    root(&mut parent, st.bond_i[k] as usize),
                    root(&mut parent, st.bond_j[k] as usize),
                );
                parent[a.max(b)] = a.min(b);
            }
        }
        for (body, idx) in self.frame.particles.iter().enumerate() {
            if !self.is_block[body] || idx.is_empty() {
                continue;
            }
            let mut sizes: BTreeMap<usize, usize> = BTreeMap::new();
            for &i in idx {
                *sizes.entry(root(&mut parent, i)).or_default() += 1;
            }
            let big = sizes.values().filter(|&&c| 10 * c >= idx.len()).count();
            if big >= 2 {
                self.split.push(self.names[body].clone());
            }
        }
    }
}

/// The scene without what `[breakwater]` expands into (the file as written).
pub fn unexpanded(s: &Scene) -> Scene {
    let mut s = s.clone();
    s.bodies.retain(|b| {
        !(b.name.as_deref() == Some(WALL)
            || b.name.as_deref().is_some_and(|n| n.starts_with("block_")))
    });
    s.planes.retain(|p| {
        !p.name
            .as_deref()
            .is_some_and(|n| crate::scene::breakwater::PLANES.contains(&n))
    });
    s.packed_file = None;
    s
}

/// When the scene's wave loads start \[s\]: the earliest `start` of its `[wave]` and
/// `[morison]` tables (0 without either: everything from the start is the response).
pub fn wave_start(s: &Scene) -> f64 {
    // The tables were checked when the scene was read.
    let goda = crate::loads::wave::spec(&s.loads)
        .ok()
        .flatten()
        .map(|w| w.start);
    let flow = crate::loads::morison::spec(&s.loads)
        .ok()
        .flatten()
        .map(|m| m.start);
    match (goda, flow) {
        (Some(a), Some(b)) => a.min(b),
        (a, b) => a.or(b).unwrap_or(0.0),
    }
}

/// The caisson's landward heel (x, 0, z): `caisson_width` (default: the Goda wave's B, else
/// Goda's default) behind the wall's seaward face (at x = 0), on the mound's top.
fn heel_of(s: &Scene) -> [f64; 3] {
    let wave_b = crate::loads::wave::spec(&s.loads)
        .ok()
        .flatten()
        .map(|w| w.goda.b);
    let b = s
        .breakwater
        .as_ref()
        .and_then(|bw| bw.caisson_width)
        .or(wave_b)
        .unwrap_or(crate::physics::goda::DEFAULT_CAISSON_WIDTH);
    let z = s
        .planes
        .iter()
        .find(|p| p.name.as_deref() == Some(crate::scene::breakwater::MOUND))
        .map_or(0.0, |p| p.point[2]);
    [b, 0.0, z]
}

/// Packs and runs one realisation of `raw` with `seed` into `dir`: the packed state
/// (`packed.json`), the realisation's own scene file (`scene.toml`, which loads it: a checkpoint
/// of the run restarts from that file), the driver's outputs and the study's CSV files and
/// plots. `opts.out`, `scene_text` and `scene_file` are replaced.
pub fn realisation(
    raw: &Scene,
    file: &str,
    seed: u64,
    dir: &Path,
    opts: &RunOptions,
) -> Result<Realisation, RunError> {
    realisation_settling_until(raw, file, seed, dir, opts, wave_start(raw))
}

/// [`realisation`] with the settling taken to end at `wave_start` \[s\] instead of where the
/// scene's wave loads start: a control run without the wave (`studies::damage`) measures
/// from where its wave would have started.
pub fn realisation_settling_until(
    raw: &Scene,
    file: &str,
    seed: u64,
    dir: &Path,
    opts: &RunOptions,
    wave_start: f64,
) -> Result<Realisation, RunError> {
    let t0 = std::time::Instant::now();
    let out_err = |p: &Path| {
        let path = p.display().to_string();
        move |source| RunError::Output {
            path,
            cause: source,
        }
    };
    // The realisation's folder is its own from the packed state on.
    let _claim = crate::output::folder::Claim::take(dir, crate::driver::claim_mode(opts, false))?;
    let mut s = unexpanded(raw);
    s.seed = seed;
    if let Some(b) = s.breakwater.as_mut() {
        b.packed = None;
    }
    crate::scene::expand_breakwater(&mut s, file)?;
    let packed: PackResult = pack(&s, file, PackOptions::default()).map_err(RunError::Options)?;
    let t_pack = t0.elapsed().as_secs_f64();
    std::fs::create_dir_all(dir).map_err(out_err(dir))?;
    let p = dir.join("packed.json");
    let json = serde_json::to_vec_pretty(&packed.state).expect("serialises");
    crate::output::csv::write_atomic(&p, &json).map_err(out_err(&p))?;
    // The realisation's scene: the file's own, with its seed and its packed state.
    let mut own = unexpanded(raw);
    own.seed = seed;
    if let Some(b) = own.breakwater.as_mut() {
        b.packed = Some("packed.json".into());
    }
    // The co-simulation's files are relative to the original scene file, not to this copy.
    if let Some(c) = own.cosim.as_mut() {
        let folder = Path::new(file).parent().unwrap_or(Path::new(""));
        for (key, table) in c.partners.iter_mut() {
            if let Some(model) = crate::cosim::partner_model(key) {
                model.rebase(table, folder);
            }
        }
    }
    let text = format!(
        "# Realisation of {file} with seed {seed}, written by breakwater run.\n{}",
        crate::scene::to_toml(&own)
            .map_err(|e| RunError::Options(format!("scene to TOML: {e}")))?
    );
    let scene_path = dir.join("scene.toml");
    crate::output::csv::write_atomic(&scene_path, text.as_bytes()).map_err(out_err(&scene_path))?;
    let s = crate::scene::load(&scene_path)?;
    let built: Built = crate::setup::build(&s, &scene_path.display().to_string())?;
    let opts = RunOptions {
        out: Some(dir.to_path_buf()),
        scene_text: text,
        scene_file: scene_path.display().to_string(),
        ..opts.clone()
    };
    let names: Vec<String> = built.bodies.iter().map(|b| b.name.clone()).collect();
    let wall = names.iter().position(|n| n == WALL).expect("the wall");
    let is_block: Vec<bool> = names.iter().map(|n| n.starts_with("block_")).collect();
    let wb = &built.bodies[wall];
    let mut obs = Observer {
        frame: BlockFrame::new(&built.model, built.bodies.len()),
        records: names
            .iter()
            .map(|n| BlockRecord {
                name: n.clone(),
                ..Default::default()
            })
            .collect(),
        rot_y: vec![(0.0, 0.0); names.len()],
        last_failed: vec![0; names.len()],
        last_z: vec![f64::INFINITY; names.len()],
        names,
        wall,
        is_block,
        next_sample: 0.0,
        next_row: 0.0,
        start: None,
        open: BTreeMap::new(),
        impacts: vec![],
        series: vec![],
        wall_particles: wb.first_particle..wb.first_particle + wb.particles,
        caisson_plane: s
            .planes
            .iter()
            .position(|p| p.name.as_deref() == Some(crate::scene::breakwater::CAISSON_BODY)),
        heel: heel_of(&s),
        dots: vec![],
        split: vec![],
        clump_of_body: built
            .bodies
            .iter()
            .map(|b| {
                built
                    .model
                    .clumps
                    .iter()
                    .position(|c| c.first as usize == b.first_particle && b.particles > 0)
            })
            .collect(),
        wave_start,
        settled: None,
        wall_last_failed: 0,
        wall_failed_impact: 0,
        wall_failed_settling: 0,
    };
    let t1 = std::time::Instant::now();
    let summary = run_observed(&s, &built, &opts, &mut obs)?;
    let t_run = t1.elapsed().as_secs_f64();
    let balance = |e: &crate::engine::Energy| e.total() - e.external_work;
    let energy_dissipated = balance(&summary.energy_start) - balance(&summary.energy_end);
    let mut blocks: Vec<BlockRecord> = obs
        .records
        .iter()
        .zip(&obs.is_block)
        .filter(|(_, b)| **b)
        .map(|(r, _)| {
            let mut r = r.clone();
            let (k, n) = r
                .failures_by_cause
                .iter()
                .enumerate()
                .max_by_key(|(_, n)| **n)
                .expect("five");
            r.how = if *n > 0 {
                CAUSES[k].into()
            } else {
                String::new()
            };
            r
        })
        .collect();
    blocks.sort_by(|a, b| a.name.cmp(&b.name));
    let wall_rec = &obs.records[wall];
    let r = Realisation {
        seed,
        packing_time: packed.state.time,
        packed_at_rest: packed.at_rest,
        wall_failed: wall_rec.failed,
        wall_broken: wall_rec.broken,
        wall_failed_impact: obs.wall_failed_impact,
        wall_failed_settling: obs.wall_failed_settling,
        wave_start: obs.wave_start,
        peak_wave_force: obs
            .series
            .iter()
            .map(|r| r.wave_force.abs())
            .fold(0.0, f64::max),
        peak_wall_force: obs
            .series
            .iter()
            .map(|r| r.wall_force.abs())
            .fold(0.0, f64::max),
        peak_caisson_reaction: obs
            .series
            .iter()
            .map(|r| r.caisson_reaction.abs())
            .fold(0.0, f64::max),
        peak_wall_moment: obs
            .series
            .iter()
            .map(|r| r.wall_moment.abs())
            .fold(0.0, f64::max),
        blocks,
        impacts: obs.impacts,
        series: obs.series,
        split_blocks: obs.split.clone(),
        seconds: (t_pack, t_run),
        stats: summary.stats.clone(),
        energy_dissipated,
    };
    crate::output::plot::plate_faces_png(
        &dir.join("cross_section.png"),
        &[crate::output::plot::FacePanel {
            caption:
                "x (seaward to landward) against z; failed particles black, the caisson wall blue"
                    .into(),
            dots: &obs.dots,
            circle: ([0.0, 0.0], 0.0),
        }],
        &format!("seed {seed}: the breakwater at t = {:.2} s", s.time.end),
    )
    .map_err(|e| RunError::Output {
        path: dir.join("cross_section.png").display().to_string(),
        cause: std::io::Error::other(e),
    })?;
    write_realisation(dir, &r).map_err(|(path, source)| RunError::Output {
        path,
        cause: source,
    })?;
    Ok(r)
}

fn csv_of<T: serde::Serialize>(rows: &[T], header: &str, row: impl Fn(&T) -> String) -> String {
    let mut s = format!("{header}\n");
    for r in rows {
        s.push_str(&row(r));
        s.push('\n');
    }
    s
}

fn write_realisation(dir: &Path, r: &Realisation) -> Result<(), (String, std::io::Error)> {
    let put = |name: &str, text: String| {
        let p = dir.join(name);
        crate::output::csv::write_atomic(&p, text.as_bytes())
            .map_err(|e| (p.display().to_string(), e))
    };
    put(
        "blocks.csv",
        csv_of(
            &r.blocks,
            "block,failed_bonds,broken_bonds,max_displacement_m,max_rotation_deg,rocking_deg,impacts,failed_dropping,failed_rocking,failed_hit,failed_wave,how,deformable_from_s,failed_settling,settling_displacement_m,settling_rotation_deg",
            |b| {
                format!(
                    "{},{},{},{:.4},{:.3},{:.3},{},{},{},{},{},{},{},{},{:.4},{:.3}",
                    b.name,
                    b.failed,
                    b.broken,
                    b.max_displacement,
                    b.max_rotation_deg,
                    b.rocking_deg,
                    b.impacts,
                    b.failures_by_cause[0],
                    b.failures_by_cause[1],
                    b.failures_by_cause[2],
                    b.failures_by_cause[3],
                    b.how,
                    b.deformable_from.map_or(String::new(), |t| format!("{t:.5}")),
                    b.failures_by_cause[4],
                    b.settling_displacement,
                    b.settling_rotation_deg
                )
            },
        ),
    )?;
    put(
        "impacts.csv",
        csv_of(
            &r.impacts,
            "time_s,a,b,against_caisson,speed_m_s,peak_force_N",
            |i| {
                format!(
                    "{:.5},{},{},{},{:.4},{:.5e}",
                    i.time, i.a, i.b, i.against_caisson, i.speed, i.peak_force
                )
            },
        ),
    )?;
    put(
        "forces.csv",
        csv_of(
            &r.series,
            "time_s,wave_force_x_N,wall_force_x_N,wall_force_from_blocks_x_N,caisson_reaction_x_N,failed_bonds_blocks,failed_bonds_wall,wall_moment_heel_y_Nm,wall_moment_from_blocks_y_Nm",
            |s| {
                format!(
                    "{:.9e},{:.6e},{:.6e},{:.6e},{:.6e},{},{},{:.6e},{:.6e}",
                    s.time,
                    s.wave_force,
                    s.wall_force,
                    s.wall_block_force,
                    s.caisson_reaction,
                    s.failed_blocks,
                    s.failed_wall,
                    s.wall_moment,
                    s.wall_block_moment
                )
            },
        ),
    )?;
    let series = vec![
        (
            "wave force on the structure (x)".to_string(),
            r.series
                .iter()
                .map(|s| (s.time, s.wave_force / 1e6))
                .collect(),
        ),
        (
            "load on the caisson wall (x)".to_string(),
            r.series
                .iter()
                .map(|s| (s.time, s.wall_force / 1e6))
                .collect(),
        ),
        (
            "of it from the blocks".to_string(),
            r.series
                .iter()
                .map(|s| (s.time, s.wall_block_force / 1e6))
                .collect(),
        ),
        (
            "the caisson's reaction (x)".to_string(),
            r.series
                .iter()
                .map(|s| (s.time, s.caisson_reaction / 1e6))
                .collect(),
        ),
    ];
    let io = |e: String| {
        (
            dir.join("*.png").display().to_string(),
            std::io::Error::other(e),
        )
    };
    crate::output::plot::series_png(
        &dir.join("forces.png"),
        &series,
        &format!("seed {}: wave force and the caisson wall's load", r.seed),
        "time [s]",
        "force [MN]",
    )
    .map_err(io)?;
    let labels: Vec<String> = r.blocks.iter().map(|b| b.name.clone()).collect();
    let values: Vec<f64> = r.blocks.iter().map(|b| b.failed as f64).collect();
    crate::output::plot::bars_png(
        &dir.join("block_damage.png"),
        &labels,
        &values,
        &format!(
            "seed {}: failed bonds per block (wall: {})",
            r.seed, r.wall_failed
        ),
        "failed bonds",
    )
    .map_err(io)?;
    Ok(())
}
