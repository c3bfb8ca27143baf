//! Benchmarks (performance is measured here, never asserted in tests).

pub mod freefall;
