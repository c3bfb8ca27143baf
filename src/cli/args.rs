//! The command line's choices (`--backend`, `--precision`, `--bonds`, `--orientations`) as clap
//! value enums, and what each means to the library. The sub-commands' option structs
//! (`run::RunArgs`, `sweep::SweepArgs`, ...) are declared once, with their help, as clap
//! `Args`; these enums keep clap out of the engine and the studies.

use crate::driver::Precision;
use crate::engine::{Backend, BondMode};
use crate::studies::wall::Orientation;

/// Backend choices on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendArg {
    /// rayon on the CPU cores.
    Cpu,
    /// wgpu compute kernels (Vulkan).
    Gpu,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Self {
        match b {
            BackendArg::Cpu => Backend::Cpu,
            BackendArg::Gpu => Backend::Gpu,
        }
    }
}

/// Precision choices on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PrecisionArg {
    /// Double precision (the paper's choice).
    F64,
    /// Single precision.
    F32,
}

impl From<PrecisionArg> for Precision {
    fn from(p: PrecisionArg) -> Self {
        match p {
            PrecisionArg::F64 => Self::F64,
            PrecisionArg::F32 => Self::F32,
        }
    }
}

/// Which part of the block meets the wall (`sweep`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OrientationArg {
    /// One leg pointing at the wall: its flat tip face hits.
    Tip,
    /// The standing block meets the wall with its flank.
    Side,
}

impl From<OrientationArg> for Orientation {
    fn from(o: OrientationArg) -> Self {
        match o {
            OrientationArg::Tip => Self::Tip,
            OrientationArg::Side => Self::Side,
        }
    }
}

/// Bond law choices on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BondModeArg {
    /// Eqs 5-13: the bonds soften and break.
    Fracture,
    /// Linear elastic bonds that never break (to separate contact stiffness from damage).
    Elastic,
}

impl From<BondModeArg> for BondMode {
    fn from(b: BondModeArg) -> Self {
        match b {
            BondModeArg::Fracture => Self::Fracture,
            BondModeArg::Elastic => Self::Elastic,
        }
    }
}
