//! Outputs: NetCDF (CF) for analysis, the time-series CSV and the run summary.

pub mod csv;
pub mod folder;
pub mod netcdf;
pub mod plot;
pub mod summary;
pub mod vtk;
