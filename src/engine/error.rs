//! Why an engine cannot start or stopped: one error type for both backends.

/// Why the engine cannot run or stopped.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// A position or velocity became NaN or infinite.
    #[error("numerical blow-up at t = {time:.6e} s (step {step}): particle {particle} has a non-finite position or velocity; likely cause: {cause}")]
    NonFinite {
        /// Simulated time (on the GPU: the end of the batch of steps that went bad).
        time: f64,
        /// Step number.
        step: u64,
        /// First bad particle.
        particle: usize,
        /// The likely cause, in words (`guard::likely_cause`).
        cause: String,
    },
    /// A step went beyond a physical bound (see `engine::guard`): the run is unstable.
    #[error("numerical instability at t = {time:.6e} s (step {step}): particle {particle} {what}; likely cause: {cause}")]
    Unstable {
        /// Simulated time (on the GPU: the end of the batch of steps that went bad).
        time: f64,
        /// Step number.
        step: u64,
        /// The particle that went beyond the bound.
        particle: usize,
        /// What it did, in words.
        what: String,
        /// The likely cause, in words (`guard::likely_cause`).
        cause: String,
    },
    /// The time step vanished: the run cannot advance (it would sit at one time forever).
    #[error("the time step vanished at t = {time:.6e} s: the {limit} limit gives dt = {dt:.3e} s, too small to advance the time (a speed, stiffness or load out of range: check the bodies' velocities, the materials and the loads)")]
    NoProgress {
        /// Simulated time.
        time: f64,
        /// The step the limit gave \[s\].
        dt: f64,
        /// Which limit, in words.
        limit: String,
    },
    /// The model cannot be run.
    #[error("invalid model: {0}")]
    Invalid(String),
    /// A fixed time step above a stability limit of the model's laws.
    #[error("fixed time step {dt:.3e} s is above {law} = {limit:.3e} s")]
    FixedDtUnstable {
        /// The requested step \[s\].
        dt: f64,
        /// The limit \[s\].
        limit: f64,
        /// Which limit, in words.
        law: String,
    },
    /// A snapshot that does not belong to this engine.
    #[error("cannot restore: {0}")]
    Restore(String),
    /// A load that cannot be applied to this model.
    #[error("load: {0}")]
    Load(String),
    /// No Vulkan adapter.
    #[error("no GPU adapter found through Vulkan ({0}); install a Vulkan driver (on Debian: libvulkan1 and mesa-vulkan-drivers give lavapipe, a CPU implementation) or run with --backend cpu")]
    NoAdapter(String),
    /// f64 asked for on an adapter without it.
    #[error("the GPU adapter \"{0}\" does not support double precision in shaders (wgpu Features::SHADER_F64); run with --precision f32, or --backend cpu")]
    NoF64(String),
    /// The device could not be created or a kernel failed to compile.
    #[error("GPU device error: {0}")]
    Device(String),
    /// A model feature the backend does not have.
    #[error("the GPU backend does not support {0} yet; run with --backend cpu")]
    Unsupported(String),
    /// More contacts at one particle than the GPU contact table holds.
    #[error("more than {0} contacts at one particle: the GPU contact table is full (equal spheres touch at most 12; check for overlapping bodies)")]
    SlotOverflow(usize),
}

impl EngineError {
    /// The particle an instability names (a non-finite state or a bound passed), if any.
    pub fn unstable_particle(&self) -> Option<usize> {
        match self {
            EngineError::NonFinite { particle, .. } | EngineError::Unstable { particle, .. } => {
                Some(*particle)
            }
            _ => None,
        }
    }
}
