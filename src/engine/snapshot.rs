//! The engines' complete mutable state as plain data, for checkpoints (the CPU's arrays and the
//! GPU's buffers; each backend fills and reads its own, in `cpu::snapshot` and `gpu`): restoring it into an engine built from
//! the same model continues the run bit for bit (the neighbour list and every spring history are
//! part of it, so nothing is rebuilt differently).

use super::{DtLimit, RunStats};
use crate::loads::SurfaceLoad;
use crate::real::V3;
use serde::{Deserialize, Serialize};

/// Serializable bond state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BondSnap<T> {
    pub(crate) q_e: Vec<V3<T>>,
    pub(crate) q_sp: Vec<T>,
    pub(crate) q_sy: Vec<T>,
    pub(crate) q_tmax: Vec<T>,
    pub(crate) rate_max: Vec<T>,
    pub(crate) status: Vec<u8>,
}

/// Everything that changes during a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Snapshot<T> {
    /// Precision name, checked on restore.
    pub precision: String,
    pub(crate) x: Vec<V3<T>>,
    pub(crate) v: Vec<V3<T>>,
    pub(crate) w: Vec<V3<T>>,
    pub(crate) f_ext: Vec<V3<T>>,
    pub(crate) loads: Vec<SurfaceLoad>,
    pub(crate) bonds: BondSnap<T>,
    pub(crate) grid_pairs: Vec<(u32, u32)>,
    pub(crate) grid_xi: Vec<V3<T>>,
    pub(crate) grid_x_ref: Vec<V3<T>>,
    pub(crate) grid_skin: T,
    pub(crate) grid_max_disp2: T,
    pub(crate) grid_built: bool,
    pub(crate) wall_xi: Vec<V3<T>>,
    pub(crate) clump_x: Vec<V3<T>>,
    pub(crate) clump_v: Vec<V3<T>>,
    pub(crate) clump_q: Vec<[T; 4]>,
    pub(crate) clump_l: Vec<V3<T>>,
    pub(crate) clump_w: Vec<V3<T>>,
    /// When each clump turned deformable (rigid until loaded); absent in older checkpoints.
    #[serde(default)]
    pub(crate) clump_released_at: Vec<Option<f64>>,
    /// Simulated time \[s\].
    pub time: f64,
    pub(crate) dt_drift: T,
    pub(crate) dt_last: f64,
    pub(crate) dt_limit: DtLimit,
    pub(crate) external_work: f64,
    pub(crate) external_forces_set: bool,
    pub(crate) stats: RunStats,
    pub(crate) topology_changed: bool,
    pub(crate) n_failed: usize,
    pub(crate) n_broken: usize,
    pub(crate) v_max: f64,
}

/// The GPU engine's complete mutable state: every read-write buffer as raw words, and the
/// host's settings (loads, whether plain external forces were set).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct GpuSnapshot {
    /// Precision name, checked on restore.
    pub precision: String,
    pub(crate) buffers: Vec<(String, Vec<u32>)>,
    pub(crate) loads: Vec<SurfaceLoad>,
    pub(crate) external_set: bool,
}
