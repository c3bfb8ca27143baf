//! VTK particle frames for ParaView: one PolyData file (.vtp, XML, ASCII) per frame with
//! colour-ready point data (failed, block id, speed, broken bonds, radius for glyph scaling),
//! and a .pvd collection listing them with their times. Every file is written atomically.

use super::csv::write_atomic;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A series of VTK frames in `dir/frames/` with `dir/frames.pvd`.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct VtkSeries {
    dir: PathBuf,
    /// (time, file name relative to `dir`) per frame written.
    pub frames: Vec<(f64, String)>,
}

/// Particle data of one frame (flat xyz arrays).
pub struct VtkFrame<'a> {
    /// Time \[s\].
    pub time: f64,
    /// Positions.
    pub x: &'a [f64],
    /// Velocities.
    pub v: &'a [f64],
    /// Radii.
    pub radius: &'a [f64],
    /// Block index.
    pub block: &'a [u32],
    /// Failed flag.
    pub failed: &'a [u8],
    /// Broken bonds.
    pub broken: &'a [u32],
}

impl VtkSeries {
    /// A new series in `dir` (creates `dir/frames`).
    pub fn new(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join("frames"))?;
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            frames: Vec::new(),
        })
    }

    /// Writes one frame and rewrites the collection.
    pub fn write(&mut self, f: &VtkFrame<'_>) -> std::io::Result<()> {
        let n = f.radius.len();
        let name = format!("frames/frame_{:06}.vtp", self.frames.len());
        let mut s = String::with_capacity(200 * n + 1000);
        s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
        let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">");
        s.push_str(
            "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
        );
        for c in f.x.chunks(3) {
            let _ = writeln!(s, "{:.9e} {:.9e} {:.9e}", c[0], c[1], c[2]);
        }
        s.push_str("</DataArray>\n</Points>\n<PointData Scalars=\"failed\">\n");
        s.push_str("<DataArray type=\"UInt8\" Name=\"failed\" format=\"ascii\">\n");
        for v in f.failed {
            let _ = write!(s, "{v} ");
        }
        s.push_str(
            "\n</DataArray>\n<DataArray type=\"Int32\" Name=\"block_id\" format=\"ascii\">\n",
        );
        for v in f.block {
            let _ = write!(s, "{v} ");
        }
        s.push_str(
            "\n</DataArray>\n<DataArray type=\"Int32\" Name=\"broken_bonds\" format=\"ascii\">\n",
        );
        for v in f.broken {
            let _ = write!(s, "{v} ");
        }
        s.push_str(
            "\n</DataArray>\n<DataArray type=\"Float64\" Name=\"speed\" format=\"ascii\">\n",
        );
        for c in f.v.chunks(3) {
            let _ = write!(
                s,
                "{:.6e} ",
                (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
            );
        }
        s.push_str(
            "\n</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n",
        );
        for r in f.radius {
            let _ = write!(s, "{r:.6e} ");
        }
        s.push_str("\n</DataArray>\n</PointData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
        for i in 0..n {
            let _ = write!(s, "{i} ");
        }
        s.push_str(
            "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n",
        );
        for i in 0..n {
            let _ = write!(s, "{} ", i + 1);
        }
        s.push_str("\n</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
        write_atomic(&self.dir.join(&name), s.as_bytes())?;
        self.frames.push((f.time, name));
        let mut pvd = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
        for (t, file) in &self.frames {
            let _ = writeln!(
                pvd,
                "<DataSet timestep=\"{t:.9e}\" part=\"0\" file=\"{file}\"/>"
            );
        }
        pvd.push_str("</Collection>\n</VTKFile>\n");
        write_atomic(&self.dir.join("frames.pvd"), pvd.as_bytes())
    }
}
