//! The GPU backend: the four stages as WGSL compute kernels on wgpu (Vulkan), f64 and f32 from
//! one kernel source.
//!
//! The state lives on the GPU between steps. A batch of steps is recorded into one command
//! buffer; the host reads back a few counters after each batch (to know whether the run landed
//! on its end time, or hit a non-finite value or a full contact table), and the full state only
//! when asked for it (output frames, tests). Nothing is read back per step: the time step is
//! reduced and applied on the GPU.
//!
//! Kernels per step (`kernels.wgsl`): `begin_step`; UpdateGrid = `grid_count`, `grid_scan`,
//! `grid_fill` after `grid_clear` (a hashed cell grid sorted by counting sort with u32 atomics, rebuilt every step
//! as in the paper); ForceParticles = `bonds_elastic` or `bonds_fracture` (one thread per bond,
//! writing its force; no float atomics) and `particle_forces` (one thread per particle: gathers
//! its bonds, searches the 27 cells for contacts, keeps tangential history in per-particle
//! slots); DetermineDt = `determine_dt` (one workgroup reduces the per-particle and per-bond
//! limits and sets dt); MoveParticles = `move_particles`.
//!
//! The model is first built as a CPU [`Engine`] (same derived constants: bond classes, pair
//! laws, damping factors, Hertz time constant), then uploaded. Rigid clumps are not on the GPU
//! yet: such a model gets [`GpuError::Unsupported`].

use super::model::{BondMode, DtControl};
use super::{Engine, StageTimers};
use crate::engine::Model;
use crate::real::Real;
use std::time::Instant;
use wgpu::util::DeviceExt;

/// A precision the GPU kernels are generated for.
pub trait GpuReal: Real + bytemuck::Pod {
    /// The WGSL prelude (type alias, x^N, time accumulation).
    const PRELUDE: &'static str;
    /// Whether the adapter must support `Features::SHADER_F64`.
    const NEEDS_F64: bool;
}

impl GpuReal for f64 {
    const PRELUDE: &'static str = include_str!("prelude_f64.wgsl");
    const NEEDS_F64: bool = true;
}

impl GpuReal for f32 {
    const PRELUDE: &'static str = include_str!("prelude_f32.wgsl");
    const NEEDS_F64: bool = false;
}

/// Why the GPU backend cannot run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No Vulkan adapter.
    #[error("no GPU adapter found through Vulkan ({0}); install a Vulkan driver (on Debian: libvulkan1 and mesa-vulkan-drivers give lavapipe, a CPU implementation) or run with --backend cpu")]
    NoAdapter(String),
    /// f64 asked for on an adapter without it.
    #[error("the GPU adapter \"{0}\" does not support double precision in shaders (wgpu Features::SHADER_F64); run with --precision f32, or --backend cpu")]
    NoF64(String),
    /// The device could not be created or a kernel failed to compile.
    #[error("GPU device error: {0}")]
    Device(String),
    /// A model feature the GPU backend does not have.
    #[error("the GPU backend does not support {0} yet; run with --backend cpu")]
    Unsupported(String),
    /// A position or velocity became non-finite.
    #[error("numerical instability on the GPU near t = {time:.6e} s: particle {particle} has a non-finite position or velocity; lower the time step safety factor")]
    NonFinite {
        /// Time of the batch end.
        time: f64,
        /// First bad particle.
        particle: usize,
    },
    /// More contacts at one particle than the contact table holds.
    #[error("more than {0} contacts at one particle: the GPU contact table is full (equal spheres touch at most 12; check for overlapping bodies)")]
    SlotOverflow(usize),
    /// A model check failed.
    #[error(transparent)]
    Engine(#[from] super::EngineError),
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
    pub fn open(f64_needed: bool) -> Result<Self, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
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
        // Take the adapter's limits: the kernels bind 28 storage buffers (WebGPU's default is 8).
        let limits = adapter.limits();
        if limits.max_storage_buffers_per_shader_stage < 28 {
            return Err(GpuError::Device(format!(
                "adapter \"{}\" allows {} storage buffers per shader stage; the kernels need 28",
                info.name, limits.max_storage_buffers_per_shader_stage
            )));
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("breakwater"),
            required_features: features,
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(GpuContext {
            device,
            queue,
            info,
        })
    }
}

/// Refuses f64 on an adapter that does not offer `SHADER_F64`, with the message users see.
pub fn check_f64(adapter: &str, offered: wgpu::Features, f64_needed: bool) -> Result<(), GpuError> {
    if f64_needed && !offered.contains(wgpu::Features::SHADER_F64) {
        return Err(GpuError::NoF64(adapter.to_string()));
    }
    Ok(())
}

struct Pipelines {
    begin: wgpu::ComputePipeline,
    grid_clear: wgpu::ComputePipeline,
    grid_count: wgpu::ComputePipeline,
    grid_scan: wgpu::ComputePipeline,
    grid_fill: wgpu::ComputePipeline,
    bonds: Option<wgpu::ComputePipeline>,
    particles: wgpu::ComputePipeline,
    dt: wgpu::ComputePipeline,
    moves: wgpu::ComputePipeline,
}

/// Buffers read back or rewritten by the host.
struct Buffers {
    sim: wgpu::Buffer,
    simu: wgpu::Buffer,
    pos: wgpu::Buffer,
    vel: wgpu::Buffer,
    omg: wgpu::Buffer,
    frc: wgpu::Buffer,
    fext: wgpu::Buffer,
    bstat: wgpu::Buffer,
}

/// Counters and state scalars read back after a batch.
#[derive(Clone, Copy, Debug, Default)]
pub struct GpuCounters {
    /// Simulated time \[s\].
    pub time: f64,
    /// Last dt \[s\].
    pub dt: f64,
    /// Smallest and largest dt \[s\].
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
    /// Fixed-dt violations.
    pub fixed_dt_violations: u64,
    halted: bool,
    flags: u32,
    first_bad: u32,
}

/// Particle and bond state read back from the GPU.
#[derive(Clone, Debug)]
pub struct GpuState<T> {
    /// Positions.
    pub x: Vec<[T; 3]>,
    /// Velocities (half step).
    pub v: Vec<[T; 3]>,
    /// Angular velocities.
    pub w: Vec<[T; 3]>,
    /// Last gathered forces.
    pub force: Vec<[T; 3]>,
    /// Bond status bits.
    pub bond_status: Vec<u8>,
}

/// The DEM engine on a GPU.
pub struct GpuEngine<T: GpuReal> {
    ctx: GpuContext,
    pipes: Pipelines,
    bind: wgpu::BindGroup,
    buf: Buffers,
    n: u32,
    m: u32,
    n_buckets: u32,
    contacts: bool,
    counters: GpuCounters,
    timers: StageTimers,
    /// Steps recorded per command buffer.
    pub batch: u32,
    _t: std::marker::PhantomData<T>,
}

fn groups(n: u32) -> u32 {
    n.div_ceil(256).max(1)
}

fn flat3<T: Copy>(v: &[[T; 3]]) -> Vec<T> {
    v.iter().flat_map(|a| a.iter().copied()).collect()
}

impl<T: GpuReal> GpuEngine<T> {
    /// Opens the default adapter and uploads the model.
    pub fn new(model: &Model) -> Result<Self, GpuError> {
        let ctx = GpuContext::open(T::NEEDS_F64)?;
        Self::with_context(ctx, model)
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &wgpu::AdapterInfo {
        &self.ctx.info
    }

    /// Uploads the model to an open device.
    pub fn with_context(ctx: GpuContext, model: &Model) -> Result<Self, GpuError> {
        if !model.clumps.is_empty() {
            return Err(GpuError::Unsupported("rigid blocks (clumps)".into()));
        }
        let host = Engine::<T>::new(model)?;
        let p = &host.p;
        let n = p.len() as u32;
        let m = host.bonds.len() as u32;
        let dev = &ctx.device;
        let c = T::c;
        let r_max = p.radius.iter().fold(T::zero(), |a, &b| a.max(b));
        let skin = c(model.skin_factor) * c(2.0) * r_max;
        let inv_cell = T::one() / (c(2.0) * r_max + skin);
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
        let hertz = if host.hertz_time.is_finite() {
            host.hertz_time
        } else {
            0.0
        };
        let pr: Vec<T> = vec![
            skin,
            inv_cell,
            host.gravity[0],
            host.gravity[1],
            host.gravity[2],
            c(safety),
            c(tensile),
            c(contact),
            c(dt_max),
            c(dt_fixed),
            c(hertz),
            c(gb * gb),
            c(gc * gc),
        ];
        let n_buckets = (2 * n).max(2).next_power_of_two();
        let slots_k = 24u32;
        let bond_mode = match host.effects.bonds {
            BondMode::None => 0,
            BondMode::Elastic => 1,
            BondMode::Fracture => 2,
        };
        let contacts = host.effects.contacts;
        let pu: Vec<u32> = vec![
            n,
            m,
            n_buckets,
            host.walls.len() as u32,
            host.n_materials as u32,
            bond_mode,
            contacts as u32,
            slots_k,
        ];
        let big = if T::NEEDS_F64 { 1e300 } else { 3.0e38 };
        let sim: Vec<T> = vec![
            c(0.0),
            c(0.0),
            c(big),
            c(0.0),
            c(0.0),
            c(0.0),
            c(big),
            c(0.0),
        ];
        let simu: Vec<u32> = {
            let mut v = vec![0u32; 16];
            v[13] = u32::MAX;
            v
        };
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
                [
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
                    q.c_n,
                    q.c_s,
                    q.zeta,
                    if q.fracture { T::one() } else { T::zero() },
                ]
            })
            .collect();
        let laws: Vec<T> = host
            .laws
            .iter()
            .flat_map(|l| [l.e, l.nu, l.mu, l.zeta])
            .collect();
        let walls: Vec<T> = host
            .walls
            .iter()
            .flat_map(|w| {
                [
                    w.point[0],
                    w.point[1],
                    w.point[2],
                    w.normal[0],
                    w.normal[1],
                    w.normal[2],
                ]
            })
            .collect();
        let nw = host.walls.len().max(1);
        let mut red: Vec<T> = vec![T::zero(); 2 * p.len() + b.len()];
        for (i, v) in p.v.iter().enumerate() {
            red[p.len() + i] = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        }
        let zeros_t = |len: usize| vec![T::zero(); len.max(4)];
        let zeros_u = |len: usize| vec![0u32; len.max(4)];
        let storage = |label: &str, bytes: &[u8]| {
            let mut v = bytes.to_vec();
            while v.len() < 16 {
                v.push(0);
            }
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: &v,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
            })
        };
        let bytes = |v: &[T]| bytemuck::cast_slice::<T, u8>(v).to_vec();
        let ubytes = |v: &[u32]| bytemuck::cast_slice::<u32, u8>(v).to_vec();
        let bufs: Vec<wgpu::Buffer> = vec![
            storage("pr", &bytes(&pr)),
            storage("pu", &ubytes(&pu)),
            storage("sim", &bytes(&sim)),
            storage("simu", &ubytes(&simu)),
            storage("pos", &bytes(&flat3(&p.x))),
            storage("vel", &bytes(&flat3(&p.v))),
            storage("omg", &bytes(&flat3(&p.w))),
            storage("frc", &bytes(&zeros_t(3 * p.len()))),
            storage("trq", &bytes(&zeros_t(3 * p.len()))),
            storage("fext", &bytes(&flat3(&p.f_ext))),
            storage("pprop", &bytes(&pprop)),
            storage("pmat", &ubytes(&p.material)),
            storage("bij", &ubytes(&bij)),
            storage("bst", &bytes(&zeros_t(5 * b.len()))),
            storage("bstat", &ubytes(&zeros_u(b.len()))),
            storage("bout", &bytes(&zeros_t(6 * b.len()))),
            storage("badj", &ubytes(&badj)),
            storage("cls", &bytes(&cls)),
            storage("laws", &bytes(&laws)),
            storage("walls", &bytes(&walls)),
            storage("wall_xi", &bytes(&zeros_t(3 * p.len() * nw))),
            storage("gcount", &ubytes(&zeros_u(n_buckets as usize))),
            storage("gstart", &ubytes(&zeros_u(n_buckets as usize + 1))),
            storage("gitems", &ubytes(&zeros_u(p.len()))),
            storage("sid", &ubytes(&zeros_u(2 * p.len() * slots_k as usize))),
            storage("sxi", &bytes(&zeros_t(6 * p.len() * slots_k as usize))),
            storage("scount", &ubytes(&zeros_u(2 * p.len()))),
            storage("red", &bytes(&red)),
        ];
        let read_only = [0usize, 1, 9, 10, 11, 12, 16, 17, 18, 19];
        let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = (0..bufs.len())
            .map(|k| wgpu::BindGroupLayoutEntry {
                binding: k as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage {
                        read_only: read_only.contains(&k),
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
        let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("breakwater"),
            layout: &bgl,
            entries: &bufs
                .iter()
                .enumerate()
                .map(|(k, b)| wgpu::BindGroupEntry {
                    binding: k as u32,
                    resource: b.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        });
        let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("breakwater"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let source = format!("{}\n{}", T::PRELUDE, include_str!("kernels.wgsl"));
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("breakwater kernels"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipe = |entry: &str| {
            dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&layout),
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
            bonds: match bond_mode {
                1 => Some(pipe("bonds_elastic")),
                2 => Some(pipe("bonds_fracture")),
                _ => None,
            },
            particles: pipe("particle_forces"),
            dt: pipe("determine_dt"),
            moves: pipe("move_particles"),
        };
        if let Some(err) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(format!("kernel compilation: {err}")));
        }
        let mut it = bufs.into_iter();
        let mut take = |k: usize| it.nth(k).expect("buffer");
        // Buffer order above: 2 sim, 3 simu, 4 pos, 5 vel, 6 omg, 7 frc, 9 fext, 14 bstat.
        let sim_b = take(2);
        let simu_b = take(0);
        let pos_b = take(0);
        let vel_b = take(0);
        let omg_b = take(0);
        let frc_b = take(0);
        let fext_b = take(1);
        let bstat_b = take(4);
        Ok(GpuEngine {
            ctx,
            pipes,
            bind,
            buf: Buffers {
                sim: sim_b,
                simu: simu_b,
                pos: pos_b,
                vel: vel_b,
                omg: omg_b,
                frc: frc_b,
                fext: fext_b,
                bstat: bstat_b,
            },
            n,
            m,
            n_buckets,
            contacts,
            counters: GpuCounters::default(),
            timers: StageTimers::default(),
            batch: 200,
            _t: std::marker::PhantomData,
        })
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

    fn read_bytes(&self, buf: &wgpu::Buffer, size: u64) -> Vec<u8> {
        let size = size.max(4).div_ceil(4) * 4;
        let staging = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(buf, 0, &staging, 0, size);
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

    fn read<U: bytemuck::Pod>(&self, buf: &wgpu::Buffer, count: usize) -> Vec<U> {
        let bytes = self.read_bytes(buf, (count * std::mem::size_of::<U>()) as u64);
        bytemuck::pod_collect_to_vec::<u8, U>(&bytes)[..count].to_vec()
    }

    fn refresh_counters(&mut self) -> Result<(), GpuError> {
        let sim: Vec<T> = self.read(&self.buf.sim, 8);
        let u: Vec<u32> = self.read(&self.buf.simu, 16);
        let c = &mut self.counters;
        c.time = sim[0].f64() + sim[1].f64();
        c.dt = sim[3].f64();
        c.dt_min = sim[6].f64();
        c.dt_max = sim[7].f64();
        c.halted = u[0] != 0;
        c.steps = u[1] as u64;
        c.failed = u[2] as usize;
        c.broken = u[3] as usize;
        c.flags = u[4];
        for k in 0..6 {
            c.limited_by[k] = u[6 + k] as u64;
        }
        c.fixed_dt_violations = u[12] as u64;
        c.first_bad = u[13];
        if c.flags & 2 != 0 {
            return Err(GpuError::NonFinite {
                time: c.time,
                particle: c.first_bad as usize,
            });
        }
        if c.flags & 4 != 0 {
            return Err(GpuError::SlotOverflow(24));
        }
        Ok(())
    }

    /// Sets the end time and clears the halt flags.
    fn set_end(&mut self, t_end: f64) {
        let t: [T; 1] = [T::c(t_end)];
        self.ctx.queue.write_buffer(
            &self.buf.sim,
            2 * std::mem::size_of::<T>() as u64,
            bytemuck::cast_slice(&t),
        );
        let zero = [0u32];
        self.ctx
            .queue
            .write_buffer(&self.buf.simu, 0, bytemuck::cast_slice(&zero));
        self.ctx
            .queue
            .write_buffer(&self.buf.simu, 14 * 4, bytemuck::cast_slice(&zero));
    }

    /// Advances to time `t_end` exactly (the last step is shortened on the GPU).
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), GpuError> {
        if t_end - self.counters.time <= 1e-12 * t_end.abs().max(1e-300) {
            return Ok(());
        }
        self.set_end(t_end);
        let t0 = Instant::now();
        loop {
            self.submit_steps(self.batch);
            self.refresh_counters()?;
            if self.counters.halted {
                break;
            }
        }
        self.add_batched_time(t0);
        Ok(())
    }

    /// Takes `steps` steps (no end time).
    pub fn steps(&mut self, steps: u64) -> Result<(), GpuError> {
        self.set_end(f64::MAX);
        let t0 = Instant::now();
        let mut left = steps;
        while left > 0 {
            let k = left.min(self.batch as u64) as u32;
            self.submit_steps(k);
            left -= k as u64;
            self.refresh_counters()?;
        }
        self.add_batched_time(t0);
        Ok(())
    }

    fn add_batched_time(&mut self, t0: Instant) {
        // Batched steps cannot be split by stage without synchronising; they are booked as a
        // whole under ForceParticles-free "total" by `stage_profile`, here under the sum only.
        let dt = t0.elapsed();
        self.timers.force_particles += dt;
    }

    /// Takes `steps` steps, each stage submitted and waited for on its own, and returns the
    /// per-stage wall-clock times (UpdateGrid, ForceParticles, DetermineDt, MoveParticles).
    /// Synchronising after every stage costs a little; the batched rate is in `steps`.
    pub fn stage_profile(&mut self, steps: u64) -> Result<StageTimers, GpuError> {
        self.set_end(f64::MAX);
        let mut t = StageTimers::default();
        for _ in 0..steps {
            let mut times = [std::time::Duration::ZERO; 4];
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
        }
        self.refresh_counters()?;
        Ok(t)
    }

    /// Counters after the last batch.
    pub fn counters(&self) -> &GpuCounters {
        &self.counters
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.counters.time
    }

    /// Failed and broken bond counts.
    pub fn bond_counts(&self) -> (usize, usize) {
        (self.counters.failed, self.counters.broken)
    }

    /// Number of particles.
    pub fn n_particles(&self) -> usize {
        self.n as usize
    }

    /// Number of bonds.
    pub fn n_bonds(&self) -> usize {
        self.m as usize
    }

    /// Reads the particle and bond state back.
    pub fn read_state(&self) -> GpuState<T> {
        let n = self.n as usize;
        let v3 = |b: &wgpu::Buffer| -> Vec<[T; 3]> {
            let flat: Vec<T> = self.read(b, 3 * n);
            flat.chunks(3).map(|c| [c[0], c[1], c[2]]).collect()
        };
        let status: Vec<u32> = self.read(&self.buf.bstat, self.m as usize);
        GpuState {
            x: v3(&self.buf.pos),
            v: v3(&self.buf.vel),
            w: v3(&self.buf.omg),
            force: v3(&self.buf.frc),
            // Bit 16 (JUST_BROKEN) is the kernels' bookkeeping, not a status.
            bond_status: status.iter().map(|s| (*s & 0x0F) as u8).collect(),
        }
    }

    /// Sets the external force on every particle \[N\] (uploaded now, applied from the next step).
    pub fn set_external_forces(&mut self, f: &[[T; 3]]) {
        assert_eq!(f.len(), self.n as usize, "one force per particle");
        self.ctx
            .queue
            .write_buffer(&self.buf.fext, 0, bytemuck::cast_slice(&flat3(f)));
    }

    /// Wall-clock time spent in batched steps so far (booked under ForceParticles; use
    /// [`GpuEngine::stage_profile`] for the split).
    pub fn timers(&self) -> &StageTimers {
        &self.timers
    }
}
