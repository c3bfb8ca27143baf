//! Outputs: the time-series CSV (NetCDF and VTK follow in their own issue) and the run summary.

pub mod csv;
pub mod summary;
