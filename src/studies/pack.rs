//! The packing computation: a breakwater's blocks, placed in the air above the mound, dropped
//! as rigid clumps (no bonds, the rigid-body time step) onto the mound, against the fixed
//! caisson wall and the side walls, until they are at rest. Two phases: first a horizontal
//! push toward the caisson of `compaction` g on every block (above the friction limit, so the
//! blocks slide and pile against the wall, as a crane places them against it), until at rest;
//! then gravity alone, until at rest again; both in the scene's water where it has `[water]`
//! (its buoyancy, so that the packed state is at rest under the run's loads). The settled poses are the packed
//! state that `run` starts from (with the blocks deformable, their bonds unstressed in the
//! settled configuration, which is exact for a rigid body).

use crate::engine::{self, Backend, BondMode, EngineError};
use crate::scene::breakwater::{BlockPose, PackedState, WALL};
use crate::scene::Scene;

/// How a packing ends.
#[derive(Clone, Copy, Debug)]
pub struct PackOptions {
    /// Largest simulated time \[s\] (the compaction phase takes at most half of it). 20 s:
    /// blocks in water settle under their submerged weight (0.55 of the dry one for concrete
    /// of 2300 kg/m^3 in sea water), more slowly; seeds 3 and 5 of the default came to rest
    /// only after 7.7 and 12.2 s.
    pub max_time: f64,
    /// At rest when the blocks' kinetic energy per unit mass is below this \[J/kg\] (1e-4:
    /// an rms speed of 1.4 cm/s).
    pub rest_energy: f64,
    /// Checked every this many simulated seconds.
    pub window: f64,
    /// At rest only after this long below `rest_energy` without a break \[s\] (a block
    /// starting to topple off an edge has little kinetic energy at first).
    pub hold: f64,
    /// The compaction phase's push toward the caisson (+x), in g (0: no compaction phase).
    pub compaction: f64,
}

impl Default for PackOptions {
    fn default() -> Self {
        PackOptions {
            max_time: 20.0,
            rest_energy: 1e-4,
            window: 0.05,
            hold: 0.5,
            compaction: 0.6,
        }
    }
}

/// What a packing gives.
#[derive(Clone, Debug)]
pub struct PackResult {
    /// The packed state.
    pub state: PackedState,
    /// Whether it came to rest before `max_time`.
    pub at_rest: bool,
    /// Steps taken.
    pub steps: u64,
    /// Kinetic energy per unit block mass at the end \[J/kg\].
    pub specific_kinetic: f64,
}

/// The packing scene of a breakwater scene: blocks rigid, the wall fixed, no wave, no bonds,
/// no packed state; the scene's water (`[water]`, its buoyancy) kept, since the blocks are
/// placed in the water they then stand in: packed dry, they wedge under their dry weight and,
/// when the run starts, the buoyancy unloads their contacts by 44 % below the water level and
/// turns the blocks cut by the surface, and wedged blocks slide before the wave comes.
pub fn packing_scene(s: &Scene) -> Result<Scene, String> {
    if s.breakwater.is_none() {
        return Err("the scene has no [breakwater] table: there are no blocks to pack".into());
    }
    let mut p = s.clone();
    p.packed_file = None;
    p.loads
        .retain(|l| l.model.table() == crate::loads::water::TABLE);
    p.effects.gravity = true;
    p.effects.contacts = true;
    p.effects.bonds = BondMode::None;
    for b in &mut p.bodies {
        if b.name.as_deref() == Some(WALL) {
            b.fixed = true;
        } else if b.name.as_deref().is_some_and(|n| n.starts_with("block_")) {
            b.rigid = true;
            b.deform_at = None;
        }
    }
    Ok(p)
}

/// Packs a breakwater scene's blocks on the CPU in f64 (deterministic: the same scene and seed
/// give the same packed state bit for bit).
pub fn pack(s: &Scene, file: &str, opts: PackOptions) -> Result<PackResult, String> {
    pack_or_stop(s, file, opts, None)
}

/// The message of a packing stopped by `stop` (SIGINT, SIGTERM).
pub const INTERRUPTED: &str = "interrupted";

/// [`pack`], checking `stop` after every window of `opts.window` simulated seconds: once it is
/// set, the packing ends with the error [`INTERRUPTED`] and no state.
pub fn pack_or_stop(
    s: &Scene,
    file: &str,
    opts: PackOptions,
    stop: Option<&std::sync::atomic::AtomicBool>,
) -> Result<PackResult, String> {
    let scene = packing_scene(s)?;
    let built = crate::setup::build(&scene, file).map_err(|e| e.to_string())?;
    let mut sim = engine::build::<f64>(&built.model, Backend::Cpu).map_err(|e| e.to_string())?;
    // The water's buoyancy (the only load the packing scene keeps).
    let water: Vec<&dyn crate::loads::model::ActiveLoad> =
        built.loads.iter().map(|l| &**l).collect();
    crate::driver::refresh_loads(&mut *sim, &water).map_err(|e| e.to_string())?;
    let blocks: Vec<(String, std::ops::Range<usize>)> = built
        .bodies
        .iter()
        .filter(|b| b.name.starts_with("block_"))
        .map(|b| {
            (
                b.name.clone(),
                b.first_particle..b.first_particle + b.particles,
            )
        })
        .collect();
    let is_block: Vec<bool> = built
        .model
        .particles
        .iter()
        .map(|p| built.bodies[p.body as usize].name.starts_with("block_"))
        .collect();
    let block_mass: f64 = built
        .bodies
        .iter()
        .filter(|b| b.name.starts_with("block_"))
        .map(|b| b.mass)
        .sum();
    let mut at_rest = false;
    let mut specific = f64::INFINITY;
    let mut t = 0.0;
    // Settles until at rest (see PackOptions) or `until`; returns whether at rest.
    let settle = |sim: &mut Box<dyn crate::engine::Simulator<f64>>,
                  t: &mut f64,
                  until: f64,
                  specific: &mut f64|
     -> Result<bool, String> {
        let start = *t;
        let mut quiet_since: Option<f64> = None;
        while *t < until {
            *t = (*t + opts.window).min(until);
            engine::advance_uninterrupted(&mut **sim, engine::Until::Time(*t), None)
                .map_err(|e: EngineError| e.to_string())?;
            if stop.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
                return Err(format!(
                    "{INTERRUPTED} at {:.2} s simulated of the packing",
                    *t
                ));
            }
            *specific = sim.energy().map_err(|e| e.to_string())?.kinetic / block_mass;
            // The blocks start at rest in the air: the first half second is never "at rest".
            if *t - start >= 0.5 && *specific < opts.rest_energy {
                let since = *quiet_since.get_or_insert(*t);
                if *t - since >= opts.hold - 1e-9 {
                    return Ok(true);
                }
            } else {
                quiet_since = None;
            }
        }
        Ok(false)
    };
    if opts.compaction > 0.0 {
        let g = scene.effects.g;
        let push: Vec<[f64; 3]> = built
            .model
            .particles
            .iter()
            .zip(&is_block)
            .map(|(p, &b)| {
                if b {
                    [opts.compaction * g * p.mass, 0.0, 0.0]
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        sim.set_external_forces(&push).map_err(|e| e.to_string())?;
        settle(&mut sim, &mut t, 0.5 * opts.max_time, &mut specific)?;
        sim.set_external_forces(&vec![[0.0; 3]; push.len()])
            .map_err(|e| e.to_string())?;
    }
    if settle(&mut sim, &mut t, opts.max_time, &mut specific)? {
        at_rest = true;
    }
    let st = sim.state();
    let poses = blocks
        .iter()
        .map(|(name, range)| {
            let before: Vec<[f64; 3]> = built.model.particles[range.clone()]
                .iter()
                .map(|p| p.x)
                .collect();
            let after: Vec<[f64; 3]> = st.x[range.clone()].to_vec();
            let (rotation, translation) = rigid_transform(&before, &after);
            BlockPose {
                name: name.clone(),
                rotation,
                translation,
            }
        })
        .collect();
    Ok(PackResult {
        state: PackedState {
            seed: s.seed,
            time: sim.time(),
            kinetic: specific * block_mass,
            blocks: poses,
        },
        at_rest,
        steps: sim.stats().steps,
        specific_kinetic: specific,
    })
}

/// The rotation R and translation t with after = R before + t for a rigidly moved point set,
/// from orthonormal frames on three of its points (the first, the farthest from it, and the
/// farthest from their line): exact to round-off for a rigid motion.
pub fn rigid_transform(before: &[[f64; 3]], after: &[[f64; 3]]) -> ([[f64; 3]; 3], [f64; 3]) {
    use crate::real::{cross, dot, norm, sub};
    let a = 0;
    let far = |from: &dyn Fn(usize) -> f64| {
        (0..before.len())
            .max_by(|&i, &j| from(i).total_cmp(&from(j)))
            .expect("points")
    };
    let b = far(&|i| norm(sub(before[i], before[a])));
    let e = |p: &[[f64; 3]]| {
        let u = sub(p[b], p[a]);
        u.map(|c| c / norm(u))
    };
    let u0 = e(before);
    let c = far(&|i| norm(cross(u0, sub(before[i], before[a]))));
    let frame = |p: &[[f64; 3]]| {
        let e1 = e(p);
        let w = sub(p[c], p[a]);
        let w = sub(w, e1.map(|x| x * dot(w, e1)));
        let e2 = w.map(|x| x / norm(w));
        [e1, e2, cross(e1, e2)]
    };
    let (f0, f1) = (frame(before), frame(after));
    // R = F1 F0^T with the frames' vectors as columns: R_ij = sum_k f1[k]_i f0[k]_j.
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| f1[k][i] * f0[k][j]).sum();
        }
    }
    let rb = crate::real::mat_vec(&r, before[a]);
    (r, [0, 1, 2].map(|k| after[a][k] - rb[k]))
}
