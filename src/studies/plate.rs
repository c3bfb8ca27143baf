//! A block hitting a reinforced concrete plate (the paper's section 4(2), Figs. 7-8): runs a
//! plate case, measures the impact, classifies the plate's failure ([`crate::validation::failure_mode`]) and
//! draws its faces with the failed particles black.
//!
//! A plate case has one free plate body (the target, a `plate` with its thickness along body z
//! and its front face at body +z) and one tetrapod moving toward its front face. The block is
//! moved along the plate normal so that it starts 1 mm from the plate at any resolution (the
//! case file's position is only the side it starts on), so the run spends no time in flight.

use crate::engine::Simulator;
use crate::geometry::tetrapod::TetrapodDims;
use crate::output::plot::{plate_faces_png, FaceDot, FacePanel};
use crate::physics::bond::status;
use crate::real::{mat_vec, rotation_matrix};
use crate::scene::{Scene, Shape};
use crate::validation::crack_mode::{classify_cracks, Crack, CrackClassification, PlateGeometry};
use crate::validation::failure_mode::{classify, Classification, FailurePoint, PlateLoad};
use serde::Serialize;

/// Interval of the classifier's history during a run \[s\].
pub const HISTORY_INTERVAL: f64 = 1e-3;

/// Overrides of a plate case: resolution (the coarse CI runs) and the plate's unknowns (the
/// sensitivity studies in VALIDATION.md).
#[derive(Clone, Debug, Default)]
pub struct PlateOptions {
    /// Particle diameter of the plate \[m\].
    pub plate_diameter: Option<f64>,
    /// Plate thickness \[m\] instead of the case's.
    pub thickness: Option<f64>,
    /// Reinforcement in two layers at this depth below each face \[m\] instead of the case's.
    pub rebar_cover: Option<f64>,
    /// Impact speed [m/s] instead of the case's, in the case's direction (a mode map).
    pub speed: Option<f64>,
    /// Turn of the plate's lattice about its normal \[degrees\] instead of the case's.
    pub lattice_angle_deg: Option<f64>,
    /// Particles of the block.
    pub block_particles: Option<usize>,
    /// End time \[s\] instead of the case's.
    pub end: Option<f64>,
    /// The backend that runs it (the run reads the state every step: on the GPU that is a
    /// read-back per step).
    pub backend: crate::engine::Backend,
    /// Set by a signal handler: the run stops at the next step with an error saying so.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// What a plate run gives.
#[derive(Clone, Debug, Serialize)]
pub struct PlateRun {
    /// The case's title.
    pub title: String,
    /// Collision velocity [m/s].
    pub velocity: f64,
    /// Where the block's reference point was placed (1 mm from the plate) \[m\].
    pub block_position: [f64; 3],
    /// Plate particles and bonds (all, and the reinforcement's).
    pub plate_particles: usize,
    /// Plate bonds that can fail.
    pub plate_bonds: usize,
    /// Reinforcement bonds.
    pub rebar_bonds: usize,
    /// Block particles.
    pub block_particles: usize,
    /// Plate particle diameter \[m\].
    pub plate_diameter: f64,
    /// Largest contact force on the block \[N\] (the sum of the forces on its particles).
    pub peak_force: f64,
    /// Time from first to last contact \[s\].
    pub contact_duration: f64,
    /// Block velocity along the plate normal at the end [m/s] (positive: rebounding).
    pub rebound_velocity: f64,
    /// Plate bonds by failure bit: tension, compression, shear, broken.
    pub failure_modes: [usize; 4],
    /// The classifier's verdict at the end.
    pub classification: Classification,
    /// The crack-geometry classifier's verdict at the end (`validation::crack_mode`, on the
    /// broken bonds at their initial positions).
    pub crack_classification: CrackClassification,
    /// The verdict every [`HISTORY_INTERVAL`] of simulated time: (time \[s\], verdict).
    pub history: Vec<(f64, Classification)>,
    /// Simulated time \[s\] and steps.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time of the simulation \[s\].
    pub wall_time_s: f64,
    /// Impact point in plate coordinates \[m\]: (right, up) as seen from the front, up being
    /// world +z projected onto the plate.
    pub impact_point: [f64; 2],
    /// Loaded-area radius and plate thickness \[m\] (for the images).
    pub load_radius: f64,
    /// Plate thickness \[m\].
    pub thickness: f64,
    /// Front-face particles.
    #[serde(skip)]
    pub front: Vec<FaceDot>,
    /// Back-face particles.
    #[serde(skip)]
    pub back: Vec<FaceDot>,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A plate's frame: its centre, front normal (body +z) and in-plane axes as seen from the front
/// ("up" is world +z projected onto the plate, or body x if the plate lies flat; "right" is
/// -n x up, the viewer looking along -n).
pub struct PlateFrame {
    /// The plate's centre \[m\].
    pub centre: [f64; 3],
    /// Unit normal of the front face.
    pub normal: [f64; 3],
    /// In-plane unit axes (right, up).
    pub axes: [[f64; 3]; 2],
}

impl PlateFrame {
    /// The frame of a plate body.
    pub fn of(b: &crate::scene::BodySpec) -> Self {
        let rot = rotation_matrix(b.axis, b.angle_deg.to_radians());
        let normal = mat_vec(&rot, [0.0, 0.0, 1.0]);
        let up = {
            let zn = normal[2];
            let u = [-zn * normal[0], -zn * normal[1], 1.0 - zn * normal[2]];
            let l = dot(u, u).sqrt();
            if l > 1e-6 {
                [u[0] / l, u[1] / l, u[2] / l]
            } else {
                mat_vec(&rot, [1.0, 0.0, 0.0])
            }
        };
        let right = [
            -(normal[1] * up[2] - normal[2] * up[1]),
            -(normal[2] * up[0] - normal[0] * up[2]),
            -(normal[0] * up[1] - normal[1] * up[0]),
        ];
        PlateFrame {
            centre: b.position,
            normal,
            axes: [right, up],
        }
    }

    fn rel(&self, x: [f64; 3]) -> [f64; 3] {
        [
            x[0] - self.centre[0],
            x[1] - self.centre[1],
            x[2] - self.centre[2],
        ]
    }

    /// Height of `x` above the mid-plane, along the front normal \[m\].
    pub fn height(&self, x: [f64; 3]) -> f64 {
        dot(self.rel(x), self.normal)
    }

    /// Depth of `x` below the front face of a plate of thickness `t` \[m\].
    pub fn depth(&self, x: [f64; 3], t: f64) -> f64 {
        0.5 * t - self.height(x)
    }

    /// In-plane coordinates (right, up) of `x` \[m\].
    pub fn in_plane(&self, x: [f64; 3]) -> [f64; 2] {
        let r = self.rel(x);
        [dot(r, self.axes[0]), dot(r, self.axes[1])]
    }
}

/// Moves the block along the plate normal until its nearest particle is 1 mm from the plate's
/// front particles (measured with the block first moved well clear, so a case written for
/// another resolution or plate cannot overlap).
pub fn place_block(
    s: &mut Scene,
    file: &str,
    plate_k: usize,
    block_k: usize,
) -> Result<(), String> {
    let frame = PlateFrame::of(&s.bodies[plate_k]);
    if frame.height(s.bodies[block_k].position) <= 0.0 {
        return Err(format!(
            "{file}: bodies[{block_k}].position: the block must start on the plate's front side (its body +z)"
        ));
    }
    let size = s.bodies[plate_k].size.expect("validated plate");
    let clear = 2.0 * (size[0] + size[1] + size[2]);
    for (x, n) in s.bodies[block_k].position.iter_mut().zip(frame.normal) {
        *x += clear * n;
    }
    let built = crate::setup::build(s, file).map_err(|e| e.to_string())?;
    let ps = &built.model.particles;
    let front = ps
        .iter()
        .filter(|p| p.body as usize == plate_k)
        .map(|p| frame.height(p.x) + p.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    let near = ps
        .iter()
        .filter(|p| p.body as usize == block_k)
        .map(|p| frame.height(p.x) - p.radius)
        .fold(f64::INFINITY, f64::min);
    debug_assert!(near > front, "moved clear of the plate");
    let shift = near - front - 1e-3;
    for (x, n) in s.bodies[block_k].position.iter_mut().zip(frame.normal) {
        *x -= shift * n;
    }
    Ok(())
}

/// Runs a plate case.
pub fn run_plate(mut s: Scene, file: &str, opt: PlateOptions) -> Result<PlateRun, String> {
    let plate_k = s
        .bodies
        .iter()
        .position(|b| b.shape == Shape::Plate && !b.fixed)
        .ok_or(format!(
            "{file}: bodies: a plate case needs a free plate body"
        ))?;
    let block_k = s
        .bodies
        .iter()
        .position(|b| b.shape == Shape::Tetrapod)
        .ok_or(format!("{file}: bodies: a plate case needs a tetrapod"))?;
    if let Some(d) = opt.plate_diameter {
        s.bodies[plate_k].diameter = Some(d);
    }
    if let (Some(t), Some(size)) = (opt.thickness, s.bodies[plate_k].size.as_mut()) {
        size[2] = t;
    }
    if let Some(a) = opt.lattice_angle_deg {
        s.bodies[plate_k].lattice_angle_deg = a;
    }
    if let Some(v) = opt.speed {
        let b = &mut s.bodies[block_k];
        let old = dot(b.velocity, b.velocity).sqrt();
        if !(v.is_finite() && v > 0.0) || old == 0.0 {
            return Err(format!(
                "{file}: bodies[{block_k}].velocity: a speed override needs a moving block and a positive speed (got {v} m/s)"
            ));
        }
        b.velocity = b.velocity.map(|c| c * v / old);
    }
    if let Some(c) = opt.rebar_cover {
        match s.bodies[plate_k].rebar.as_mut() {
            Some(r) => r.cover = Some(c),
            None => {
                return Err(format!(
                    "{file}: bodies[{plate_k}].rebar: the plate has no reinforcement to move to a cover"
                ))
            }
        }
    }
    if let Some(n) = opt.block_particles {
        s.bodies[block_k].particles = Some(n);
        s.bodies[block_k].diameter = None;
    }
    if let Some(t) = opt.end {
        s.time.end = t;
    }
    let frame = PlateFrame::of(&s.bodies[plate_k]);
    let size = s.bodies[plate_k].size.expect("validated plate");
    place_block(&mut s, file, plate_k, block_k)?;
    let built = crate::setup::build(&s, file).map_err(|e| e.to_string())?;
    let model = &built.model;
    let bv = s.bodies[block_k].velocity;
    let velocity = -dot(bv, frame.normal);
    if velocity <= 0.0 {
        return Err(format!(
            "{file}: bodies[{block_k}].velocity: the block must move toward the plate's front face"
        ));
    }
    let tip = match (
        &s.bodies[block_k].block_type,
        s.bodies[block_k].dimensions_mm,
    ) {
        (Some(t), _) => TetrapodDims::of_type(t).expect("validated"),
        (None, Some(d)) => TetrapodDims::from_mm(d),
        _ => unreachable!("validated"),
    }
    .r1;
    let in_plate: Vec<bool> = model
        .particles
        .iter()
        .map(|p| p.body as usize == plate_k)
        .collect();
    let in_block: Vec<usize> = (0..model.particles.len())
        .filter(|&i| model.particles[i].body as usize == block_k)
        .collect();
    let block_mass: f64 = in_block.iter().map(|&i| model.particles[i].mass).sum();
    let block_centre = {
        let mut c = [0.0; 3];
        for &i in &in_block {
            let p = &model.particles[i];
            for (k, ck) in c.iter_mut().enumerate() {
                *ck += p.mass * p.x[k] / block_mass;
            }
        }
        c
    };
    let impact = frame.in_plane(block_centre);
    let t = size[2];
    // Depth below the front face and in-plane offset from the impact point.
    let plate_coords = |x: [f64; 3]| {
        let (w, q) = (frame.depth(x, t), frame.in_plane(x));
        (w, [q[0] - impact[0], q[1] - impact[1]])
    };
    // The plate's concrete bonds (the rebar never fails) at their initial midpoints.
    let mut plate_bond_points = Vec::new();
    let mut rebar_bonds = 0usize;
    for (b, &(i, j, c)) in model.bonds.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        if !(in_plate[i] && in_plate[j]) {
            continue;
        }
        if !model.bond_classes[c as usize].fracture {
            rebar_bonds += 1;
            continue;
        }
        let (xi, xj) = (model.particles[i].x, model.particles[j].x);
        let mid = [
            0.5 * (xi[0] + xj[0]),
            0.5 * (xi[1] + xj[1]),
            0.5 * (xi[2] + xj[2]),
        ];
        let (depth, offset) = plate_coords(mid);
        plate_bond_points.push((b, FailurePoint { depth, offset }));
    }
    let plate_bonds = plate_bond_points.len();
    let d_p = built.bodies[plate_k].diameter;
    let load = PlateLoad {
        thickness: t,
        load_radius: tip,
        particle_diameter: d_p,
        plate_bonds,
    };
    // Through the one driver, without output files: the observer samples the block's contact
    // force every step and the verdict every HISTORY_INTERVAL, and keeps the final state.
    let mut obs = PlateObserver {
        in_block: &in_block,
        block_mass,
        plate_bond_points: &plate_bond_points,
        load: &load,
        peak: 0.0,
        t_on: f64::NAN,
        t_off: f64::NAN,
        history: Vec::new(),
        next_record: HISTORY_INTERVAL,
        status: Vec::new(),
        p_block: [0.0; 3],
    };
    let opts = crate::driver::RunOptions {
        precision: crate::driver::Precision::F64,
        threads: rayon::current_num_threads(),
        out: None,
        progress: false,
        backend: opt.backend,
        checkpoint_every: None,
        stop: opt.stop.clone(),
        scene_text: String::new(),
        scene_file: file.into(),

        overwrite: false,
    };
    // No output files: two records (start and end) are all the driver needs, and no landing
    // on intermediate record times changes the step sequence.
    let mut s = s;
    s.time.output_interval = s.time.end;
    let started = std::time::Instant::now();
    let summary =
        crate::driver::run_observed(&s, &built, &opts, &mut obs).map_err(|e| e.to_string())?;
    let wall_time_s = started.elapsed().as_secs_f64();
    let PlateObserver {
        peak,
        t_on,
        t_off,
        history,
        status: status_now,
        p_block,
        ..
    } = obs;
    let rebound_velocity = dot(p_block, frame.normal) / block_mass;
    let failed_points = |st: &[u8]| -> Vec<FailurePoint> {
        plate_bond_points
            .iter()
            .filter(|(b, _)| st[*b] & status::FAILED != 0)
            .map(|(_, p)| *p)
            .collect()
    };

    let classification = classify(&failed_points(&status_now), &load);
    // The cracks: broken concrete bonds at their initial contact points, normals in plate axes.
    let cracks: Vec<Crack> = plate_bond_points
        .iter()
        .filter(|(b, _)| status_now[*b] & status::BROKEN != 0)
        .map(|&(b, p)| {
            let (i, j, c) = model.bonds[b];
            let (xi, xj) = (model.particles[i as usize].x, model.particles[j as usize].x);
            let dx = [xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]];
            let n = [
                dot(dx, frame.axes[0]),
                dot(dx, frame.axes[1]),
                dot(dx, frame.normal),
            ];
            let l = dot(n, n).sqrt();
            Crack {
                offset: p.offset,
                depth: p.depth,
                normal: n.map(|c| c / l),
                area: model.bond_classes[c as usize].area,
            }
        })
        .collect();
    let crack_classification = classify_cracks(
        &cracks,
        &PlateGeometry {
            thickness: t,
            width: size[0].min(size[1]),
            load_radius: tip,
            particle_diameter: d_p,
        },
    );
    let mut modes = [0usize; 4];
    let mut failed_particle = vec![false; model.particles.len()];
    let mut broken_particle = vec![false; model.particles.len()];
    for &(b, _) in &plate_bond_points {
        let stat = status_now[b];
        status::count(&mut modes, stat);
        if stat & status::FAILED != 0 {
            let (i, j, _) = model.bonds[b];
            failed_particle[i as usize] = true;
            failed_particle[j as usize] = true;
        }
        if stat & status::BROKEN != 0 {
            let (i, j, _) = model.bonds[b];
            broken_particle[i as usize] = true;
            broken_particle[j as usize] = true;
        }
    }

    // The outermost lattice layer on each face.
    let depth_of: Vec<f64> = model
        .particles
        .iter()
        .map(|p| plate_coords(p.x).0)
        .collect();
    let plate_idx: Vec<usize> = (0..model.particles.len())
        .filter(|&i| in_plate[i])
        .collect();
    let w_min = plate_idx
        .iter()
        .map(|&i| depth_of[i])
        .fold(f64::INFINITY, f64::min);
    let w_max = plate_idx
        .iter()
        .map(|&i| depth_of[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let face = |w0: f64| -> Vec<FaceDot> {
        plate_idx
            .iter()
            .filter(|&&i| (depth_of[i] - w0).abs() < 0.25 * d_p)
            .map(|&i| {
                let p = &model.particles[i];
                FaceDot {
                    at: frame.in_plane(p.x),
                    radius: p.radius,
                    failed: failed_particle[i],
                    broken: broken_particle[i],
                    supported: p.fixed,
                }
            })
            .collect()
    };
    Ok(PlateRun {
        title: s.title.clone(),
        velocity,
        block_position: s.bodies[block_k].position,
        plate_particles: built.bodies[plate_k].particles,
        plate_bonds,
        rebar_bonds,
        block_particles: built.bodies[block_k].particles,
        plate_diameter: d_p,
        peak_force: peak,
        contact_duration: if t_on.is_nan() { 0.0 } else { t_off - t_on },
        rebound_velocity,
        failure_modes: modes,
        classification,
        crack_classification,
        history,
        time: summary.simulated_time,
        steps: summary.stats.steps,
        wall_time_s,
        impact_point: impact,
        load_radius: tip,
        thickness: t,
        front: face(w_min),
        back: face(w_max),
    })
}

/// What a plate run watches: the block's contact force every step (its peak and contact
/// duration), the verdict every [`HISTORY_INTERVAL`], and at the end the bond states and the
/// block's momentum.
struct PlateObserver<'a> {
    in_block: &'a [usize],
    block_mass: f64,
    plate_bond_points: &'a [(usize, FailurePoint)],
    load: &'a PlateLoad,
    peak: f64,
    t_on: f64,
    t_off: f64,
    history: Vec<(f64, Classification)>,
    next_record: f64,
    status: Vec<u8>,
    p_block: [f64; 3],
}

impl PlateObserver<'_> {
    fn failed_points(&self, st: &[u8]) -> Vec<FailurePoint> {
        self.plate_bond_points
            .iter()
            .filter(|(b, _)| st[*b] & status::FAILED != 0)
            .map(|(_, p)| *p)
            .collect()
    }
}

impl crate::driver::StepObserver<f64> for PlateObserver<'_> {
    fn after_step(&mut self, e: &dyn Simulator<f64>) -> bool {
        let st = e.state();
        if e.time() >= self.next_record {
            let status: Vec<u8> = st.bond_state.iter().map(|b| b.status).collect();
            self.history
                .push((e.time(), classify(&self.failed_points(&status), self.load)));
            self.next_record += HISTORY_INTERVAL;
        }
        let mut f = [0.0; 3];
        for &i in self.in_block {
            for (k, fk) in f.iter_mut().enumerate() {
                *fk += st.force[i][k];
            }
        }
        let mag = dot(f, f).sqrt();
        // In contact: above a thousandth of the block's weight (the internal bond forces cancel
        // to round-off, ~1e-19 N, before the contact).
        if mag > 1e-3 * 9.81 * self.block_mass {
            if self.t_on.is_nan() {
                self.t_on = e.time();
            }
            self.t_off = e.time();
            self.peak = self.peak.max(mag);
        }
        true
    }

    fn finish(&mut self, e: &dyn Simulator<f64>) {
        let st = e.state();
        self.status = st.bond_state.iter().map(|b| b.status).collect();
        for &i in self.in_block {
            for (k, pk) in self.p_block.iter_mut().enumerate() {
                *pk += st.mass[i] * st.v[i][k];
            }
        }
    }
}

impl PlateRun {
    /// Writes the front and back faces (the paper's Fig. 8) as one PNG: particles with a failed
    /// bond black, or with `broken_only` those with a broken bond (the open cracks).
    pub fn write_faces(&self, path: &std::path::Path, broken_only: bool) -> Result<(), String> {
        let c = &self.classification;
        let recolour = |dots: &[FaceDot]| -> Vec<FaceDot> {
            dots.iter()
                .map(|d| FaceDot {
                    failed: if broken_only { d.broken } else { d.failed },
                    ..*d
                })
                .collect()
        };
        let (front, back) = (recolour(&self.front), recolour(&self.back));
        let what = if broken_only {
            "particles with a broken bond black"
        } else {
            "failed particles black"
        };
        let panels = [
            FacePanel {
                caption: format!("front face (hit), {what}"),
                dots: &front,
                circle: (self.impact_point, self.load_radius),
            },
            FacePanel {
                caption: "back face, seen through the plate".into(),
                dots: &back,
                circle: (self.impact_point, self.load_radius + self.thickness),
            },
        ];
        let k = &self.crack_classification;
        let title = format!(
            "{} m/s: cracks read {} (crack area in the cone {:.0} %, on a line {:.0} %); failed bonds read {}",
            self.velocity,
            k.mode,
            100.0 * k.f_cone,
            100.0 * k.f_line,
            c.mode
        );
        plate_faces_png(path, &panels, &title)
    }
}
