//! The GPU backend: the four stages as WGSL compute kernels on wgpu (Vulkan), f64 and f32 from
//! one kernel source. A peer of the CPU [`Engine`](super::Engine): both start from the same
//! [`Prepared`] model and implement [`Simulator`](crate::engine::Simulator).
//!
//! The state lives on the GPU between steps. A batch of steps is recorded into one command
//! buffer; the host reads back a few counters after each batch (to know whether the run landed
//! on its end time, or hit a non-finite value or a full contact table), and the full state only
//! when asked for it (output frames, energy, snapshots, tests). Nothing is read back per step:
//! the time step is reduced and applied on the GPU, and loads are evaluated there.
//!
//! Kernels per step (`kernels.wgsl`): `begin_step`; UpdateGrid = `grid_count`, `grid_scan`,
//! `grid_fill` after `grid_clear` (a hashed cell grid sorted by counting sort with u32 atomics,
//! rebuilt every step as in the paper); ForceParticles = `apply_loads` (when loads exist),
//! `bonds_elastic` or `bonds_fracture` (one thread per bond, writing its force; no float
//! atomics) and `particle_forces` (one thread per particle: gathers its bonds, searches the 27
//! cells for contacts, keeps tangential history in per-particle slots); DetermineDt =
//! `determine_dt` (one workgroup reduces the per-particle and per-bond limits and sets dt);
//! MoveParticles = `move_particles`. Buffers and parameter slots: [`layout`].
//!
//! Rigid clumps are not on the GPU yet: such a model gets [`EngineError::Unsupported`].

mod contacts;
pub mod layout;

use super::model::{BondMode, DtControl};
use super::prepared::Prepared;
use super::simulator::{Backend, Mutate, Query, SimSnapshot, Step};
use super::snapshot::GpuSnapshot;
use super::state::{BondState, StateView};
use super::{guard, DtLimit, Energy, EngineError, Model, RunStats, StageTimers};
use crate::loads::SurfaceLoad;
use crate::real::{Real, V3};
use layout::*;
use std::borrow::Cow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// A precision the GPU kernels are generated for.
pub trait GpuReal: Real + bytemuck::Pod {
    /// The WGSL prelude (type alias, x^N, time accumulation).
    const PRELUDE: &'static str;
    /// Whether the adapter must support `Features::SHADER_F64`.
    const NEEDS_F64: bool;
    /// `engine::build` in this precision (a concrete function, so that the engines are
    /// compiled in this crate only).
    fn build_engine(
        model: &crate::engine::Model,
        backend: crate::engine::Backend,
    ) -> Result<Box<dyn crate::engine::Simulator<Self>>, EngineError>;
}

impl GpuReal for f64 {
    const PRELUDE: &'static str = include_str!("prelude_f64.wgsl");
    const NEEDS_F64: bool = true;
    fn build_engine(
        model: &crate::engine::Model,
        backend: crate::engine::Backend,
    ) -> Result<Box<dyn crate::engine::Simulator<f64>>, EngineError> {
        crate::engine::build_in::<f64>(model, backend)
    }
}

impl GpuReal for f32 {
    const PRELUDE: &'static str = include_str!("prelude_f32.wgsl");
    const NEEDS_F64: bool = false;
    fn build_engine(
        model: &crate::engine::Model,
        backend: crate::engine::Backend,
    ) -> Result<Box<dyn crate::engine::Simulator<f32>>, EngineError> {
        crate::engine::build_in::<f32>(model, backend)
    }
}

/// An open GPU device.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter description.
    pub info: wgpu::AdapterInfo,
}

impl GpuContext {
    /// Opens the first Vulkan adapter (high performance preferred); `f64` requires
    /// `SHADER_F64`.
    pub fn open(f64_needed: bool) -> Result<Self, EngineError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| EngineError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let mut offered = adapter.features();
        // A diagnostic switch: pretend the adapter lacks f64 (to see the message, and test it).
        if std::env::var("BREAKWATER_GPU_MASK_F64").as_deref() == Ok("1") {
            offered.remove(wgpu::Features::SHADER_F64);
        }
        check_f64(&info.name, offered, f64_needed)?;
        let features = if f64_needed {
            wgpu::Features::SHADER_F64
        } else {
            wgpu::Features::empty()
        };
        // Take the adapter's limits: the kernels bind more storage buffers than WebGPU's
        // default of 8.
        let limits = adapter.limits();
        let need = layout::BINDINGS.len() as u32;
        if limits.max_storage_buffers_per_shader_stage < need {
            return Err(EngineError::Device(format!(
                "adapter \"{}\" allows {} storage buffers per shader stage; the kernels need {need}",
                info.name, limits.max_storage_buffers_per_shader_stage
            )));
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("breakwater"),
            required_features: features,
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| EngineError::Device(e.to_string()))?;
        Ok(GpuContext {
            device,
            queue,
            info,
        })
    }
}

/// Refuses f64 on an adapter that does not offer `SHADER_F64`, with the message users see.
pub fn check_f64(
    adapter: &str,
    offered: wgpu::Features,
    f64_needed: bool,
) -> Result<(), EngineError> {
    if f64_needed && !offered.contains(wgpu::Features::SHADER_F64) {
        return Err(EngineError::NoF64(adapter.to_string()));
    }
    Ok(())
}

struct Pipelines {
    begin: wgpu::ComputePipeline,
    grid_clear: wgpu::ComputePipeline,
    grid_count: wgpu::ComputePipeline,
    grid_scan: wgpu::ComputePipeline,
    grid_fill: wgpu::ComputePipeline,
    loads: wgpu::ComputePipeline,
    probe: wgpu::ComputePipeline,
    bonds: Option<wgpu::ComputePipeline>,
    particles: wgpu::ComputePipeline,
    dt: wgpu::ComputePipeline,
    moves: wgpu::ComputePipeline,
    energy_terms: wgpu::ComputePipeline,
    wall_force_terms: wgpu::ComputePipeline,
    reduce: wgpu::ComputePipeline,
}

/// Counters and state scalars read back after a batch.
#[derive(Clone, Copy, Debug, Default)]
pub struct GpuCounters {
    /// Simulated time \[s\].
    pub time: f64,
    /// Last dt \[s\].
    pub dt: f64,
    /// Smallest dt \[s\].
    pub dt_min: f64,
    /// Largest dt \[s\].
    pub dt_max: f64,
    /// Steps taken.
    pub steps: u64,
    /// Bonds failed.
    pub failed: usize,
    /// Bonds broken.
    pub broken: usize,
    /// Steps per limit: elastic, tensile, contact, maximum, fixed, landing.
    pub limited_by: [u64; 6],
    /// What limited the last step (index into `limited_by`).
    pub last_limit: usize,
    /// Fixed-dt violations.
    pub fixed_dt_violations: u64,
    /// Elastic limit sqrt(m/K) of the stiffest particle at the last step \[s\].
    pub elastic: f64,
    halted: bool,
    flags: u32,
    first_bad: u32,
}

/// Limits in the order of the kernels' `SIMU_LIMITED` slots.
const LIMITS: [DtLimit; 6] = [
    DtLimit::Elastic,
    DtLimit::Tensile,
    DtLimit::Contact,
    DtLimit::Maximum,
    DtLimit::Fixed,
    DtLimit::Landing,
];

/// The DEM engine on a GPU.
pub struct GpuEngine<T: GpuReal> {
    ctx: GpuContext,
    pipes: Pipelines,
    bgl: wgpu::BindGroupLayout,
    bind: wgpu::BindGroup,
    /// One buffer per entry of [`layout::BINDINGS`].
    bufs: Vec<wgpu::Buffer>,
    /// The model's constant arrays (radii, masses, bonds, classes, laws, walls) on the host, for
    /// the state view and the host-side energy and wall-force sums.
    host: Prepared<T>,
    pu: Vec<u32>,
    n: u32,
    m: u32,
    n_buckets: u32,
    contacts: bool,
    loads: Vec<SurfaceLoad>,
    external_set: bool,
    counters: GpuCounters,
    timers: StageTimers,
    /// Steps recorded per command buffer.
    pub batch: u32,
}

fn groups(n: u32) -> u32 {
    n.div_ceil(256).max(1)
}

fn flat3<T: Copy>(v: &[[T; 3]]) -> Vec<T> {
    v.iter().flat_map(|a| a.iter().copied()).collect()
}

fn unflat3<T: Copy>(v: &[T]) -> Vec<[T; 3]> {
    v.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
}

/// The `ldat` buffer's contents for a list of loads over `n` particles (see [`layout`]).
fn load_data<T: GpuReal>(loads: &[SurfaceLoad], n: usize) -> Result<Vec<T>, EngineError> {
    let mut d: Vec<f64> = vec![loads.len() as f64];
    d.extend(std::iter::repeat_n(0.0, loads.len()));
    for (k, l) in loads.iter().enumerate() {
        d[1 + k] = d.len() as f64;
        d.extend_from_slice(&l.direction);
        if let Some(f) = &l.flow {
            // A flow load: no profile (0 points marks it), the schedule, the wave's and the
            // Morison law's constants, then area, volume and attenuation per particle.
            d.push(0.0);
            d.push(l.schedule.table.x.len() as f64);
            d.push(l.schedule.period.unwrap_or(0.0));
            d.push(l.schedule.start);
            d.extend_from_slice(&l.schedule.table.x);
            d.extend_from_slice(&l.schedule.table.y);
            let w = &f.wave;
            d.extend_from_slice(&[
                0.5 * w.height,
                w.k,
                w.omega,
                w.depth,
                w.reflection,
                w.wall_x,
                f.level,
                f.rho,
                f.c_d,
                f.c_m,
                1.0 / (w.k * w.depth).sinh(),
                f.stream.as_ref().map_or(0.0, |s| s.velocity.len() as f64),
                f.stream.as_ref().map_or(0.0, |s| s.mean_current),
            ]);
            if let Some(s) = &f.stream {
                // The stream function's own k and omega replace the linear ones.
                let at = d.len() - 13;
                d[at + 1] = s.k;
                d[at + 2] = s.omega();
                d.extend_from_slice(&s.velocity);
                d.extend_from_slice(&s.elevation);
            }
            d.extend_from_slice(&l.area[..n]);
            d.extend_from_slice(&f.volume[..n]);
            d.extend_from_slice(&f.attenuation[..n]);
            continue;
        }
        d.push(l.profile.x.len() as f64);
        d.push(l.schedule.table.x.len() as f64);
        d.push(l.schedule.period.unwrap_or(0.0));
        d.push(l.schedule.start);
        for t in [&l.profile, &l.schedule.table] {
            d.extend_from_slice(&t.x);
            d.extend_from_slice(&t.y);
        }
        d.extend_from_slice(&l.area[..n]);
    }
    // Offsets and sizes are stored as reals: exact below 2^24 in f32.
    if d.len() as f64 >= 16_777_216.0 {
        return Err(EngineError::Load(format!(
            "the loads need {} reals on the GPU; at most 2^24 are addressable",
            d.len()
        )));
    }
    Ok(d.into_iter().map(T::c).collect())
}

impl<T: GpuReal> GpuEngine<T> {
    /// Opens the default adapter and uploads the model.
    pub fn new(model: &Model) -> Result<Self, EngineError> {
        let ctx = GpuContext::open(T::NEEDS_F64)?;
        Self::with_context(ctx, model)
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &wgpu::AdapterInfo {
        &self.ctx.info
    }

    /// Uploads the model to an open device.
    pub fn with_context(ctx: GpuContext, model: &Model) -> Result<Self, EngineError> {
        if !model.clumps.is_empty() {
            return Err(EngineError::Unsupported("rigid blocks (clumps)".into()));
        }
        let host = Prepared::<T>::new(model)?;
        let p = &host.p;
        let n = p.len() as u32;
        let m = host.bonds.len() as u32;
        let c = T::c;
        let r_max = p.radius.iter().fold(T::zero(), |a, &b| a.max(b));
        let skin = c(host.skin_factor) * c(2.0) * r_max;
        let (dt_fixed, safety, tensile, contact, dt_max) = match host.dt_control {
            DtControl::Fixed(dt) => (dt, 0.5, 0.05, 0.02, dt),
            DtControl::Adaptive {
                elastic_safety,
                tensile_fraction,
                contact_fraction,
                dt_max,
            } => (
                0.0,
                elastic_safety,
                tensile_fraction,
                contact_fraction,
                dt_max,
            ),
        };
        let (gb, gc) = host.damping_factors;
        let mut pr = vec![T::zero(); PR_LEN];
        pr[PR_SKIN] = skin;
        pr[PR_INV_CELL] = T::one() / (c(2.0) * r_max + skin);
        pr[PR_GRAVITY..PR_GRAVITY + 3].copy_from_slice(&host.gravity);
        pr[PR_ELASTIC_SAFETY] = c(safety);
        pr[PR_TENSILE_FRACTION] = c(tensile);
        pr[PR_CONTACT_FRACTION] = c(contact);
        pr[PR_DT_MAX] = c(dt_max);
        pr[PR_FIXED_DT] = c(dt_fixed);
        pr[PR_HERTZ_TIME] = c(if host.hertz_time.is_finite() {
            host.hertz_time
        } else {
            0.0
        });
        pr[PR_GB2] = c(gb * gb);
        pr[PR_GC2] = c(gc * gc);
        let n_buckets = (2 * n).max(2).next_power_of_two();
        let slots_k = 24u32;
        let bond_mode = match host.effects.bonds {
            BondMode::None => 0,
            BondMode::Elastic => 1,
            BondMode::Fracture => 2,
        };
        let contacts = host.effects.contacts;
        let mut pu = vec![0u32; PU_LEN];
        pu[PU_N] = n;
        pu[PU_BONDS] = m;
        pu[PU_BUCKETS] = n_buckets;
        pu[PU_WALLS] = host.walls.len() as u32;
        pu[PU_MATERIALS] = host.n_materials as u32;
        pu[PU_BOND_MODE] = bond_mode;
        pu[PU_CONTACTS] = contacts as u32;
        pu[PU_SLOTS_K] = slots_k;
        let big = c(if T::NEEDS_F64 { 1e300 } else { 3.0e38 });
        let mut sim = vec![T::zero(); SIM_LEN];
        sim[SIM_T_END] = big;
        sim[SIM_DT_MIN] = big;
        let mut simu = vec![0u32; SIMU_LEN];
        simu[SIMU_FIRST_BAD] = u32::MAX;
        simu[SIMU_FIRST_FAST] = u32::MAX;
        let pprop: Vec<T> = (0..p.len())
            .flat_map(|i| [p.radius[i], p.mass[i], p.inv_mass[i], p.inv_inertia[i]])
            .collect();
        let b = &host.bonds;
        let bij: Vec<u32> = (0..b.len())
            .flat_map(|k| [b.i[k], b.j[k], b.class[k]])
            .collect();
        let mut badj = b.adj_start.clone();
        badj.extend_from_slice(&b.adj);
        let cls: Vec<T> = host
            .classes
            .iter()
            .flat_map(|q| {
                let f: [T; CLS_FIELDS] = [
                    q.l0,
                    q.f_c,
                    q.q_c,
                    q.n_c,
                    q.f_t,
                    q.q_t,
                    q.n_t,
                    q.k_s,
                    q.c0,
                    q.tan_phi0,
                    q.alpha_y,
                    q.q_sf,
                    q.x_break_c,
                    q.x_break_t,
                    q.q_u,
                    q.c_n,
                    q.c_s,
                    q.zeta,
                    if q.fracture { T::one() } else { T::zero() },
                    if q.rate_effect { T::one() } else { T::zero() },
                    if q.tension_cap { T::one() } else { T::zero() },
                ];
                f
            })
            .collect();
        // The pair laws, then the (wall, material) laws.
        let laws: Vec<T> = host
            .laws
            .iter()
            .chain(&host.wall_laws)
            .flat_map(|l| [l.e, l.nu, l.mu, l.zeta, l.r_ref])
            .collect();
        let walls: Vec<T> = host
            .walls
            .iter()
            .flat_map(|w| [w.point, w.normal].concat())
            .collect();
        let nw = host.walls.len().max(1);
        let np = p.len();
        let mut red: Vec<T> = vec![T::zero(); 2 * np + b.len()];
        for (i, v) in p.v.iter().enumerate() {
            red[np + i] = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        }
        // The reductions' rows, then their sums per workgroup (PU_RA_SUMS).
        let scratch_rows = ((10 + E_TERMS) * np).max(3 * np * nw);
        pu[PU_RA_SUMS] = scratch_rows as u32;
        let tb = |v: &[T]| bytemuck::cast_slice::<T, u8>(v).to_vec();
        let ub = |v: &[u32]| bytemuck::cast_slice::<u32, u8>(v).to_vec();
        let zt = |len: usize| tb(&vec![T::zero(); len]);
        let zu = |len: usize| ub(&vec![0u32; len]);
        let contents = |name: &str| -> Vec<u8> {
            match name {
                "pr" => tb(&pr),
                "pu" => ub(&pu),
                "sim" => tb(&sim),
                "simu" => ub(&simu),
                "pos" => tb(&flat3(&p.x)),
                "vel" => tb(&flat3(&p.v)),
                "omg" => tb(&flat3(&p.w)),
                "frc" | "trq" | "fext" | "fapp" => zt(3 * np),
                "wext" => zt(np),
                "ldat" => zt(1),
                "pprop" => tb(&pprop),
                "pmat" => ub(&p.material),
                "bij" => ub(&bij),
                "bst" => zt(BST * b.len()),
                "bstat" => zu(b.len()),
                "bout" => zt(6 * b.len()),
                "badj" => ub(&badj),
                "cls" => tb(&cls),
                "laws" => tb(&laws),
                "walls" => tb(&walls),
                "wall_xi" => zt(3 * np * nw),
                "gcount" => zu(n_buckets as usize),
                "gstart" => zu(n_buckets as usize + 1),
                "gitems" => zu(np),
                "sid" => zu(2 * np * slots_k as usize),
                "sxi" => zt(6 * np * slots_k as usize),
                "scount" => zu(2 * np),
                "red" => tb(&red),
                "scratch" => zt(scratch_rows + groups(n) as usize * E_TERMS.max(3 * nw)),
                other => unreachable!("binding {other} has no initial contents"),
            }
        };
        let dev = &ctx.device;
        let bufs: Vec<wgpu::Buffer> = BINDINGS
            .iter()
            .map(|bd| storage(dev, bd.name, contents(bd.name)))
            .collect();
        let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = BINDINGS
            .iter()
            .enumerate()
            .map(|(k, bd)| wgpu::BindGroupLayoutEntry {
                binding: k as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage {
                        read_only: bd.read_only,
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("breakwater"),
            entries: &layout_entries,
        });
        let bind = bind_group(dev, &bgl, &bufs);
        let pipeline_layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("breakwater"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let source = format!(
            "{}\n{}\n{}",
            T::PRELUDE,
            wgsl_declarations(),
            include_str!("kernels.wgsl")
        );
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("breakwater kernels"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipe = |entry: &str| {
            dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let pipes = Pipelines {
            begin: pipe("begin_step"),
            grid_clear: pipe("grid_clear"),
            grid_count: pipe("grid_count"),
            grid_scan: pipe("grid_scan"),
            grid_fill: pipe("grid_fill"),
            loads: pipe("apply_loads"),
            probe: pipe("probe_laws"),
            bonds: match bond_mode {
                1 => Some(pipe("bonds_elastic")),
                2 => Some(pipe("bonds_fracture")),
                _ => None,
            },
            particles: pipe("particle_forces"),
            dt: pipe("determine_dt"),
            moves: pipe("move_particles"),
            energy_terms: pipe("energy_terms"),
            wall_force_terms: pipe("wall_force_terms"),
            reduce: pipe("reduce_columns"),
        };
        if let Some(err) = pollster::block_on(scope.pop()) {
            return Err(EngineError::Device(format!("kernel compilation: {err}")));
        }
        Ok(GpuEngine {
            ctx,
            pipes,
            bgl,
            bind,
            bufs,
            host,
            pu,
            n,
            m,
            n_buckets,
            contacts,
            loads: Vec::new(),
            external_set: false,
            counters: GpuCounters::default(),
            timers: StageTimers::default(),
            batch: 200,
        })
    }

    /// Evaluates the kernels' pure laws on a table of rows (the `probe_laws` kernel: a kind
    /// and 11 arguments per row, 8 results; `table` is the piecewise-linear table of kind 6).
    /// For the parity tests against `physics` and `loads`; it overwrites the load and
    /// reduction buffers, so the engine must not be stepped afterwards.
    #[doc(hidden)]
    pub fn probe_laws(&mut self, rows: &[[f64; 12]], table: (&[f64], &[f64])) -> Vec<[T; 8]> {
        let mut d: Vec<f64> = vec![rows.len() as f64];
        d.extend(rows.iter().flatten());
        d.push(table.0.len() as f64);
        d.extend_from_slice(table.0);
        d.extend_from_slice(table.1);
        let data: Vec<T> = d.into_iter().map(T::c).collect();
        let k = binding("ldat");
        self.bufs[k] = storage(
            &self.ctx.device,
            "ldat",
            bytemuck::cast_slice::<T, u8>(&data).to_vec(),
        );
        let need = (8 * rows.len() * std::mem::size_of::<T>()) as u64;
        let r = binding("red");
        if self.bufs[r].size() < need {
            self.bufs[r] = storage(&self.ctx.device, "red", vec![0u8; need as usize]);
        }
        self.bind = bind_group(&self.ctx.device, &self.bgl, &self.bufs);
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.bind, &[]);
            pass.set_pipeline(&self.pipes.probe);
            pass.dispatch_workgroups(groups(rows.len() as u32), 1, 1);
        }
        self.ctx.queue.submit([enc.finish()]);
        let out: Vec<T> = self.read("red", 8 * rows.len());
        out.chunks(8)
            .map(|c| [c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
            .collect()
    }

    fn buf(&self, name: &str) -> &wgpu::Buffer {
        &self.bufs[binding(name)]
    }

    fn record_stage(&self, pass: &mut wgpu::ComputePass<'_>, stage: usize) {
        pass.set_bind_group(0, &self.bind, &[]);
        match stage {
            0 => {
                pass.set_pipeline(&self.pipes.begin);
                pass.dispatch_workgroups(1, 1, 1);
                if self.contacts {
                    pass.set_pipeline(&self.pipes.grid_clear);
                    pass.dispatch_workgroups(groups(self.n_buckets), 1, 1);
                    pass.set_pipeline(&self.pipes.grid_count);
                    pass.dispatch_workgroups(groups(self.n), 1, 1);
                    pass.set_pipeline(&self.pipes.grid_scan);
                    pass.dispatch_workgroups(1, 1, 1);
                    pass.set_pipeline(&self.pipes.grid_fill);
                    pass.dispatch_workgroups(groups(self.n), 1, 1);
                }
            }
            1 => {
                if !self.loads.is_empty() {
                    pass.set_pipeline(&self.pipes.loads);
                    pass.dispatch_workgroups(groups(self.n), 1, 1);
                }
                if let Some(b) = &self.pipes.bonds {
                    pass.set_pipeline(b);
                    pass.dispatch_workgroups(groups(self.m), 1, 1);
                }
                pass.set_pipeline(&self.pipes.particles);
                pass.dispatch_workgroups(groups(self.n), 1, 1);
            }
            2 => {
                pass.set_pipeline(&self.pipes.dt);
                pass.dispatch_workgroups(1, 1, 1);
            }
            _ => {
                pass.set_pipeline(&self.pipes.moves);
                pass.dispatch_workgroups(groups(self.n), 1, 1);
            }
        }
    }

    fn submit_steps(&self, steps: u32) {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            for _ in 0..steps {
                for stage in 0..4 {
                    self.record_stage(&mut pass, stage);
                }
            }
        }
        self.ctx.queue.submit([enc.finish()]);
    }

    fn wait(&self) {
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("device poll");
    }

    /// `size` bytes of `buf` from byte `offset` (a multiple of 4).
    fn read_bytes_at(&self, buf: &wgpu::Buffer, offset: u64, size: u64) -> Vec<u8> {
        let size = size.max(4).div_ceil(4) * 4;
        let staging = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(buf, offset, &staging, 0, size);
        self.ctx.queue.submit([enc.finish()]);
        staging.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        self.wait();
        let data = staging
            .slice(..)
            .get_mapped_range()
            .expect("mapped")
            .to_vec();
        staging.unmap();
        data
    }

    fn read<U: bytemuck::Pod>(&self, name: &str, count: usize) -> Vec<U> {
        self.read_range(name, 0, count)
    }

    /// `count` elements of buffer `name` from element `first`.
    fn read_range<U: bytemuck::Pod>(&self, name: &str, first: usize, count: usize) -> Vec<U> {
        let size = std::mem::size_of::<U>();
        let bytes =
            self.read_bytes_at(self.buf(name), (first * size) as u64, (count * size) as u64);
        bytemuck::pod_collect_to_vec::<u8, U>(&bytes)[..count].to_vec()
    }

    fn read3(&self, name: &str) -> Vec<[T; 3]> {
        unflat3(&self.read::<T>(name, 3 * self.n as usize))
    }

    fn refresh_counters(&mut self) -> Result<(), EngineError> {
        let sim: Vec<T> = self.read("sim", SIM_LEN);
        let u: Vec<u32> = self.read("simu", SIMU_LEN);
        let c = &mut self.counters;
        c.time = sim[SIM_TIME].f64() + sim[SIM_TIME_LO].f64();
        c.dt = sim[SIM_DT].f64();
        c.dt_min = sim[SIM_DT_MIN].f64();
        c.dt_max = sim[SIM_DT_MAX_SEEN].f64();
        c.halted = u[SIMU_HALTED] != 0;
        c.steps = u[SIMU_STEPS] as u64;
        c.failed = u[SIMU_FAILED] as usize;
        c.broken = u[SIMU_BROKEN] as usize;
        c.flags = u[SIMU_FLAGS];
        c.last_limit = (u[SIMU_LAST_LIMIT] as usize).min(5);
        for k in 0..6 {
            c.limited_by[k] = u[SIMU_LIMITED + k] as u64;
        }
        c.fixed_dt_violations = u[SIMU_FIXED_VIOLATIONS] as u64;
        c.first_bad = u[SIMU_FIRST_BAD];
        c.elastic = sim[SIM_ELASTIC].f64();
        let c = *c;
        if c.flags & (2 | 8) != 0 {
            // The kernels halted after the step that went bad: report it at its start, as
            // the CPU does.
            let (time, step) = (c.time - c.dt, c.steps.saturating_sub(1));
            let limit = LIMITS[c.last_limit];
            let cause = guard::likely_cause(&self.host.dt_control, c.dt, limit, c.elastic);
            if c.flags & 2 != 0 {
                return Err(EngineError::NonFinite {
                    time,
                    step,
                    particle: c.first_bad as usize,
                    cause,
                });
            }
            // The particle that moved farthest in its radii, as the CPU names it (the kernels
            // flag every particle past the limit).
            let p = &self.host.p;
            let (i, ratio) = self
                .read3("vel")
                .iter()
                .enumerate()
                .filter(|(i, _)| p.inv_mass[*i] != T::zero())
                .map(|(i, v)| {
                    let speed = v.iter().map(|c| c.f64() * c.f64()).sum::<f64>().sqrt();
                    (
                        i,
                        guard::step_displacement_ratio(speed, c.dt, p.radius[i].f64()),
                    )
                })
                .fold((u[SIMU_FIRST_FAST] as usize, 0.0), |a, b| {
                    if b.1 > a.1 {
                        b
                    } else {
                        a
                    }
                });
            let r = p.radius[i].f64();
            return Err(EngineError::Unstable {
                time,
                step,
                particle: i,
                what: format!(
                    "moved {:.3e} m in one step of {:.3e} s, {ratio:.2} of its radius (the limit is {})",
                    ratio * r,
                    c.dt,
                    guard::STEP_DISPLACEMENT_LIMIT
                ),
                cause,
            });
        }
        if c.flags & 4 != 0 {
            return Err(EngineError::SlotOverflow(self.pu[PU_SLOTS_K] as usize));
        }
        Ok(())
    }

    /// Sets the end time and clears the halt flags.
    fn set_end(&mut self, t_end: f64) {
        let size = std::mem::size_of::<T>() as u64;
        let t: [T; 1] = [T::c(t_end)];
        let q = &self.ctx.queue;
        q.write_buffer(
            self.buf("sim"),
            SIM_T_END as u64 * size,
            bytemuck::cast_slice(&t),
        );
        let zero = [0u32];
        for slot in [SIMU_HALTED, SIMU_HALT_PENDING] {
            q.write_buffer(
                self.buf("simu"),
                slot as u64 * 4,
                bytemuck::cast_slice(&zero),
            );
        }
    }

    /// Takes `steps` steps (no end time), in batches of [`GpuEngine::batch`].
    fn run_steps(&mut self, steps: u64) -> Result<(), EngineError> {
        self.set_end(f64::MAX);
        let t0 = Instant::now();
        let mut left = steps;
        while left > 0 {
            let k = left.min(self.batch as u64) as u32;
            self.submit_steps(k);
            left -= k as u64;
            self.refresh_counters()?;
        }
        self.book(t0);
        Ok(())
    }

    /// Books a batch's wall time (the stages are not timed one by one in a batch: see
    /// [`GpuEngine::stage_profile`]).
    fn book(&mut self, t0: Instant) {
        self.timers.wall += t0.elapsed();
        self.timers.steps = self.counters.steps;
    }

    /// Takes `steps` steps, each stage submitted and waited for on its own, and returns the
    /// per-stage wall-clock times (UpdateGrid, ForceParticles, DetermineDt, MoveParticles).
    /// Synchronising after every stage costs a little; the batched rate is in `steps`.
    pub fn stage_profile(&mut self, steps: u64) -> Result<StageTimers, EngineError> {
        self.set_end(f64::MAX);
        let mut t = StageTimers::default();
        for _ in 0..steps {
            let mut times = [std::time::Duration::ZERO; 4];
            let t_step = Instant::now();
            for (stage, slot) in times.iter_mut().enumerate() {
                let t0 = Instant::now();
                let mut enc = self.ctx.device.create_command_encoder(&Default::default());
                {
                    let mut pass = enc.begin_compute_pass(&Default::default());
                    self.record_stage(&mut pass, stage);
                }
                self.ctx.queue.submit([enc.finish()]);
                self.wait();
                *slot = t0.elapsed();
            }
            t.add(times[0], times[1], times[3], times[2]);
            t.wall += t_step.elapsed();
        }
        self.refresh_counters()?;
        Ok(t)
    }

    /// Puts the time at `t` when it is within the rounding of a sum of steps of it (as the CPU
    /// engine does after an advance).
    fn snap_time(&mut self, t: f64) {
        if self.counters.time != t {
            let v: [T; 2] = [T::c(t), T::c(t - T::c(t).f64())];
            let size = std::mem::size_of::<T>() as u64;
            self.ctx.queue.write_buffer(
                self.buf("sim"),
                SIM_TIME as u64 * size,
                bytemuck::cast_slice(&v),
            );
            self.counters.time = v[0].f64() + v[1].f64();
        }
    }

    /// Counters after the last batch.
    pub fn counters(&self) -> &GpuCounters {
        &self.counters
    }

    /// Bonds not broken (the bonds a step evaluates).
    pub fn n_intact_bonds(&self) -> usize {
        self.m as usize - self.counters.broken
    }

    /// Rewrites the parameter words (loads and external forces switch kernels on and off).
    fn write_pu(&self) {
        self.ctx
            .queue
            .write_buffer(self.buf("pu"), 0, bytemuck::cast_slice(&self.pu));
    }

    /// Uploads the loads' table and rebinds (its buffer changes size with them), and switches
    /// the load kernel and the external work on or off.
    fn bind_loads(&mut self) -> Result<(), EngineError> {
        let data = load_data::<T>(&self.loads, self.n as usize)?;
        let k = binding("ldat");
        self.bufs[k] = storage(
            &self.ctx.device,
            "ldat",
            bytemuck::cast_slice::<T, u8>(&data).to_vec(),
        );
        self.bind = bind_group(&self.ctx.device, &self.bgl, &self.bufs);
        self.pu[PU_LOADS] = self.loads.len() as u32;
        self.pu[PU_EXTERNAL] = (self.external_set || !self.loads.is_empty()) as u32;
        self.write_pu();
        Ok(())
    }

    /// [`GpuEngine::bind_loads`] after the loads changed; without loads the applied force is
    /// the plain one again.
    fn upload_loads(&mut self) -> Result<(), EngineError> {
        self.bind_loads()?;
        if self.loads.is_empty() {
            // Without loads `apply_loads` does not run: the applied force is the plain one.
            let mut enc = self.ctx.device.create_command_encoder(&Default::default());
            let size = self.buf("fext").size();
            enc.copy_buffer_to_buffer(self.buf("fext"), 0, self.buf("fapp"), 0, size);
            self.ctx.queue.submit([enc.finish()]);
        }
        Ok(())
    }

    /// Runs the `apply_loads` kernel alone, so that `fapp` holds the applied force at the
    /// current positions and time (the next step recomputes the same before it uses it). The
    /// halt flags a finished advance leaves (the kernels skip their work while halted) are
    /// lifted for the dispatch and put back.
    fn evaluate_loads(&self) {
        let slots = [SIMU_HALTED, SIMU_HALT_PENDING];
        let words: Vec<u32> = self.read("simu", slots[0].max(slots[1]) + 1);
        let q = &self.ctx.queue;
        let set = |slot: usize, value: u32| {
            q.write_buffer(
                self.buf("simu"),
                slot as u64 * 4,
                bytemuck::cast_slice(&[value]),
            )
        };
        for s in slots {
            set(s, 0);
        }
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.bind, &[]);
            pass.set_pipeline(&self.pipes.loads);
            pass.dispatch_workgroups(groups(self.n), 1, 1);
        }
        q.submit([enc.finish()]);
        for s in slots {
            set(s, words[s]);
        }
    }

    /// Runs `terms` (a kernel writing `cols` terms per particle into scratch from `base`),
    /// then `reduce_columns`, and adds the workgroups' sums on the host (in f64, in workgroup
    /// order): the `cols` column sums.
    fn reduce(
        &self,
        terms: &wgpu::ComputePipeline,
        cols: usize,
        base: usize,
        parity: u32,
    ) -> Vec<f64> {
        let rows = self.n;
        // The reduction's arguments in their parameter slots (read-only to the kernels, so
        // the reduction's loop bounds are uniform).
        let args = [rows, cols as u32, base as u32, self.pu[PU_RA_SUMS], parity];
        self.ctx.queue.write_buffer(
            self.buf("pu"),
            PU_RA_ROWS as u64 * 4,
            bytemuck::cast_slice(&args),
        );
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &self.bind, &[]);
            pass.set_pipeline(terms);
            pass.dispatch_workgroups(groups(rows), 1, 1);
            pass.set_pipeline(&self.pipes.reduce);
            pass.dispatch_workgroups(groups(rows), 1, 1);
        }
        self.ctx.queue.submit([enc.finish()]);
        let g = groups(rows) as usize;
        let sums = self.pu[PU_RA_SUMS] as usize;
        let partial: Vec<T> = self.read_range("scratch", sums, g * cols);
        (0..cols)
            .map(|c| (0..g).map(|k| partial[k * cols + c].f64()).sum())
            .collect()
    }

    /// Copies every read-write buffer into a new one (on the device).
    fn backup(&self) -> Vec<(usize, wgpu::Buffer)> {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        let copies: Vec<(usize, wgpu::Buffer)> = BINDINGS
            .iter()
            .enumerate()
            .filter(|(_, b)| !b.read_only && !b.scratch)
            .map(|(k, b)| {
                let size = self.bufs[k].size();
                let copy = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(b.name),
                    size,
                    usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                enc.copy_buffer_to_buffer(&self.bufs[k], 0, &copy, 0, size);
                (k, copy)
            })
            .collect();
        self.ctx.queue.submit([enc.finish()]);
        copies
    }

    fn put_back(&self, copies: &[(usize, wgpu::Buffer)]) {
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        for (k, copy) in copies {
            enc.copy_buffer_to_buffer(copy, 0, &self.bufs[*k], 0, copy.size());
        }
        self.ctx.queue.submit([enc.finish()]);
        self.wait();
    }

    fn bond_states(&self) -> Vec<BondState<T>> {
        let m = self.m as usize;
        let bst: Vec<T> = self.read("bst", BST * m);
        let stat: Vec<u32> = self.read("bstat", m);
        (0..m)
            .map(|b| BondState {
                q_e: [bst[BST * b], bst[BST * b + 1], bst[BST * b + 2]],
                q_sp: bst[BST * b + 3],
                q_sy: bst[BST * b + 4],
                q_tmax: bst[BST * b + 5],
                rate_max: bst[BST * b + 6],
                // Bit 16 (JUST_BROKEN) is the kernels' bookkeeping, not a status.
                status: (stat[b] & 0x0F) as u8,
            })
            .collect()
    }
}

fn storage(dev: &wgpu::Device, label: &str, mut bytes: Vec<u8>) -> wgpu::Buffer {
    while bytes.len() < 16 {
        bytes.push(0);
    }
    dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &bytes,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
    })
}

fn bind_group(
    dev: &wgpu::Device,
    bgl: &wgpu::BindGroupLayout,
    bufs: &[wgpu::Buffer],
) -> wgpu::BindGroup {
    dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("breakwater"),
        layout: bgl,
        entries: &bufs
            .iter()
            .enumerate()
            .map(|(k, b)| wgpu::BindGroupEntry {
                binding: k as u32,
                resource: b.as_entire_binding(),
            })
            .collect::<Vec<_>>(),
    })
}

impl<T: GpuReal> Step<T> for GpuEngine<T> {
    fn time(&self) -> f64 {
        self.counters.time
    }

    fn last_dt(&self) -> (f64, DtLimit) {
        (self.counters.dt, LIMITS[self.counters.last_limit])
    }

    fn step(&mut self) -> Result<(), EngineError> {
        self.run_steps(1)
    }

    fn steps(&mut self, n: u64) -> Result<(), EngineError> {
        self.run_steps(n)
    }

    fn step_toward(&mut self, t: f64) -> Result<(), EngineError> {
        if super::reached(self.counters.time, t) {
            return Ok(());
        }
        self.set_end(t);
        let t0 = Instant::now();
        self.submit_steps(1);
        self.refresh_counters()?;
        self.book(t0);
        Ok(())
    }

    fn advance_to_or_stop(&mut self, t: f64, stop: &AtomicBool) -> Result<bool, EngineError> {
        if super::reached(self.counters.time, t) {
            self.snap_time(t);
            return Ok(true);
        }
        self.set_end(t);
        let t0 = Instant::now();
        // A stop is honoured between batches: the GPU halts only at a batch's end.
        let done = loop {
            if stop.load(Ordering::Relaxed) {
                break false;
            }
            let before = self.counters.time;
            self.submit_steps(self.batch);
            self.refresh_counters()?;
            if self.counters.halted {
                break true;
            }
            // A batch that did not advance the time would repeat forever (a vanished dt).
            if self.counters.time.is_nan() || self.counters.time <= before {
                return Err(EngineError::NoProgress {
                    time: self.counters.time,
                    dt: self.counters.dt,
                    limit: format!("{:?}", LIMITS[self.counters.last_limit]).to_lowercase(),
                });
            }
        };
        self.book(t0);
        if done {
            self.snap_time(t);
        }
        Ok(done)
    }
}

impl<T: GpuReal> Query<T> for GpuEngine<T> {
    fn backend(&self) -> Backend {
        Backend::Gpu
    }

    fn device(&self) -> String {
        format!("{} ({:?})", self.ctx.info.name, self.ctx.info.device_type)
    }

    fn state(&self) -> StateView<'_, T> {
        let h = &self.host;
        StateView {
            x: Cow::Owned(self.read3("pos")),
            v: Cow::Owned(self.read3("vel")),
            w: Cow::Owned(self.read3("omg")),
            radius: Cow::Borrowed(&h.p.radius),
            mass: Cow::Borrowed(&h.p.mass),
            body: Cow::Borrowed(&h.p.body),
            force: Cow::Owned(self.read3("frc")),
            bond_i: Cow::Borrowed(&h.bonds.i),
            bond_j: Cow::Borrowed(&h.bonds.j),
            bond_state: Cow::Owned(self.bond_states()),
        }
    }

    fn energy(&self) -> Result<Energy, EngineError> {
        // The probe step runs on the live buffers, which are copied aside first and put back
        // after; `&self` is kept because the host-side state does not change. The kernels
        // compute and sum the terms (`energy_terms`, `reduce_columns`); the host adds the
        // workgroups' sums.
        let copies = self.backup();
        let n = self.n as usize;
        let size = std::mem::size_of::<T>() as u64;
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        // x_n, v_n, w_n, wext_n into scratch, in that order.
        let mut at = 0;
        for (name, len) in [("pos", 3 * n), ("vel", 3 * n), ("omg", 3 * n), ("wext", n)] {
            let bytes = len as u64 * size;
            enc.copy_buffer_to_buffer(self.buf(name), 0, self.buf("scratch"), at, bytes);
            at += bytes;
        }
        self.ctx.queue.submit([enc.finish()]);
        let q = &self.ctx.queue;
        q.write_buffer(
            self.buf("sim"),
            SIM_T_END as u64 * size,
            bytemuck::cast_slice(&[T::c(f64::MAX)]),
        );
        for slot in [SIMU_HALTED, SIMU_HALT_PENDING] {
            q.write_buffer(
                self.buf("simu"),
                slot as u64 * 4,
                bytemuck::cast_slice(&[0u32]),
            );
        }
        self.submit_steps(1);
        // The parity the probe step wrote its contact slots in.
        let parity = (self.counters.steps & 1) as u32;
        let sums = self.reduce(&self.pipes.energy_terms, E_TERMS, 10 * n, parity);
        self.put_back(&copies);
        Ok(Energy {
            time: self.counters.time,
            kinetic: sums[0],
            gravity: sums[1],
            external_work: sums[2],
            bond_elastic: sums[3],
            contact_elastic: sums[4],
        })
    }

    fn bond_counts(&self) -> (usize, usize) {
        (self.counters.failed, self.counters.broken)
    }

    fn failure_modes(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for st in self.bond_states() {
            crate::physics::bond::status::count(&mut c, st.status);
        }
        c
    }

    fn n_particles(&self) -> usize {
        self.n as usize
    }

    fn n_bonds(&self) -> usize {
        self.m as usize
    }

    fn wall_forces(&self) -> Vec<[f64; 3]> {
        let nw = self.host.walls.len();
        if !self.contacts || nw == 0 {
            return vec![[0.0; 3]; nw];
        }
        // What the kernels compute and sum (`wall_force_terms`, `reduce_columns`).
        let sums = self.reduce(&self.pipes.wall_force_terms, 3 * nw, 0, 0);
        (0..nw)
            .map(|k| [sums[3 * k], sums[3 * k + 1], sums[3 * k + 2]])
            .collect()
    }

    fn body_contacts(&self) -> Vec<crate::engine::BodyContact> {
        if !self.contacts || self.counters.steps == 0 {
            return Vec::new();
        }
        let n = self.n as usize;
        let k = self.pu[PU_SLOTS_K] as usize;
        let slots = contacts::Slots {
            sid: self.read("sid", 2 * n * k),
            sxi: unflat3(&self.read::<T>("sxi", 6 * n * k)),
            scount: self.read("scount", 2 * n),
            // The parity the last step wrote.
            parity: ((self.counters.steps - 1) & 1) as usize,
            slots: k,
        };
        contacts::body_contacts(
            &self.host,
            &self.read3("pos"),
            &self.read3("vel"),
            &self.read3("omg"),
            &slots,
        )
    }

    fn wall_points(&self) -> Vec<[f64; 3]> {
        self.host
            .walls
            .iter()
            .map(|w| w.point.map(|c| c.f64()))
            .collect()
    }

    fn applied_forces(&self) -> Vec<V3<f64>> {
        // What the kernel computes, not a host recomputation: with loads, `apply_loads` runs
        // alone at the current positions and time (as the next step's will); without, the
        // applied force is the plain one, already in `fapp`.
        if !self.loads.is_empty() {
            self.evaluate_loads();
        }
        self.read3("fapp")
            .into_iter()
            .map(|f| f.map(|c| c.f64()))
            .collect()
    }

    fn snapshot(&self) -> SimSnapshot<T> {
        let buffers = BINDINGS
            .iter()
            .enumerate()
            .filter(|(_, b)| !b.read_only && !b.scratch)
            .map(|(k, b)| {
                let words = (self.bufs[k].size() / 4) as usize;
                (b.name.to_string(), self.read::<u32>(b.name, words))
            })
            .collect();
        SimSnapshot::Gpu(GpuSnapshot {
            precision: T::NAME.into(),
            buffers,
            loads: self.loads.clone(),
            external_set: self.external_set,
        })
    }

    fn stats(&self) -> RunStats {
        let c = &self.counters;
        RunStats {
            steps: c.steps,
            dt_min: c.dt_min,
            dt_max: c.dt_max,
            limited_by: LIMITS
                .iter()
                .zip(c.limited_by)
                .filter(|(_, v)| *v > 0)
                .map(|(l, v)| (format!("{l:?}"), v))
                .collect(),
            fixed_dt_violations: c.fixed_dt_violations,
            // The GPU rebuilds its cell grid every step.
            grid_rebuilds: c.steps,
        }
    }

    fn timers(&self) -> StageTimers {
        self.timers
    }

    fn elastic_limit(&self) -> f64 {
        if self.counters.steps == 0 {
            f64::INFINITY
        } else {
            self.counters.elastic
        }
    }
}

impl<T: GpuReal> Mutate<T> for GpuEngine<T> {
    fn set_wall_point(&mut self, index: usize, point: [f64; 3]) -> Result<(), EngineError> {
        super::simulator::check_wall_point(index, self.host.walls.len(), point)?;
        let w = &mut self.host.walls[index];
        w.point = point.map(T::c);
        // The buffer holds point (3) and normal (3) per wall.
        let row: Vec<T> = [w.point, w.normal].concat();
        let offset = (6 * index * std::mem::size_of::<T>()) as u64;
        self.ctx
            .queue
            .write_buffer(self.buf("walls"), offset, bytemuck::cast_slice(&row));
        Ok(())
    }

    fn set_velocities(&mut self, particles: &[usize], v: [f64; 3]) -> Result<(), EngineError> {
        let p = &self.host.p;
        super::simulator::check_kinematic(
            particles,
            self.n as usize,
            |i| p.inv_mass[i] == T::zero() && p.clump[i] == super::state::NO_CLUMP,
            v,
        )?;
        let row = v.map(T::c);
        for &i in particles {
            let offset = (3 * i * std::mem::size_of::<T>()) as u64;
            self.ctx
                .queue
                .write_buffer(self.buf("vel"), offset, bytemuck::cast_slice(&row));
        }
        Ok(())
    }

    fn set_external_forces(&mut self, f: &[V3<T>]) -> Result<(), EngineError> {
        if f.len() != self.n as usize {
            return Err(EngineError::Load(format!(
                "{} external forces for {} particles",
                f.len(),
                self.n
            )));
        }
        if let Some(i) = f.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
            return Err(EngineError::Load(format!(
                "external force on particle {i} is not finite"
            )));
        }
        let flat = flat3(f);
        let q = &self.ctx.queue;
        q.write_buffer(self.buf("fext"), 0, bytemuck::cast_slice(&flat));
        if self.loads.is_empty() {
            q.write_buffer(self.buf("fapp"), 0, bytemuck::cast_slice(&flat));
        }
        self.external_set = true;
        self.pu[PU_EXTERNAL] = 1;
        self.write_pu();
        Ok(())
    }

    fn add_load(&mut self, load: SurfaceLoad) -> Result<(), EngineError> {
        load.check(self.n as usize, &load.name)
            .map_err(EngineError::Load)?;
        self.loads.push(load);
        self.upload_loads()
    }

    fn clear_loads(&mut self) {
        self.loads.clear();
        self.upload_loads()
            .expect("an empty load table always fits");
    }

    fn restore(&mut self, s: SimSnapshot<T>) -> Result<(), EngineError> {
        let s = match s {
            SimSnapshot::Gpu(s) => s,
            SimSnapshot::Cpu(_) => {
                return Err(EngineError::Restore(
                    "the snapshot is of the CPU backend, this engine runs on the GPU".into(),
                ))
            }
        };
        if s.precision != T::NAME {
            return Err(EngineError::Restore(format!(
                "the snapshot is {}, the engine {}",
                s.precision,
                T::NAME
            )));
        }
        for (name, words) in &s.buffers {
            let k = BINDINGS
                .iter()
                .position(|b| b.name == name && !b.read_only && !b.scratch)
                .ok_or_else(|| EngineError::Restore(format!("unknown GPU buffer {name}")))?;
            if words.len() as u64 * 4 != self.bufs[k].size() {
                return Err(EngineError::Restore(format!(
                    "GPU buffer {name} has {} words, this model's {} (the snapshot is of another model)",
                    words.len(),
                    self.bufs[k].size() / 4
                )));
            }
        }
        for (name, words) in &s.buffers {
            self.ctx
                .queue
                .write_buffer(self.buf(name), 0, bytemuck::cast_slice(words));
        }
        self.loads = s.loads;
        self.external_set = s.external_set;
        // The applied forces came back with the buffers.
        self.bind_loads()?;
        self.refresh_counters()
    }
}
