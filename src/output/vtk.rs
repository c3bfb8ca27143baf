//! VTK particle frames for ParaView: one PolyData file (.vtp, XML, ASCII) per frame with
//! colour-ready point data (failed, block id, speed, broken bonds, radius for glyph scaling),
//! and a .pvd collection listing them with their times. With each frame its crack surface: one
//! square per failed or broken bond, at the bond's contact point, normal to the bond, of the
//! bond's area, with cell data `broken` (0/1, threshold on it to see the cracks that opened),
//! `mode` (failure bits: tension 1, compression 2, shear 4, broken 8) and `block_id`, in
//! `frames/cracks_*.vtp` listed by `cracks.pvd`. Every file is written atomically.

use super::csv::write_atomic;
use crate::engine::cracks::BondCrack;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A series of VTK frames in `dir/frames/` with `dir/frames.pvd`.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct VtkSeries {
    dir: PathBuf,
    /// (time, file name relative to `dir`) per frame written.
    pub frames: Vec<(f64, String)>,
    /// (time, file name) per crack surface written (absent in checkpoints before cracks).
    #[serde(default)]
    pub crack_frames: Vec<(f64, String)>,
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
    /// Failed and broken bonds.
    pub cracks: &'a [BondCrack],
}

impl VtkSeries {
    /// A new series in `dir` (creates `dir/frames`).
    pub fn new(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join("frames"))?;
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            frames: Vec::new(),
            crack_frames: Vec::new(),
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
        write_atomic(
            &self.dir.join("frames.pvd"),
            collection(&self.frames).as_bytes(),
        )?;
        let name = format!("frames/cracks_{:06}.vtp", self.crack_frames.len());
        write_atomic(&self.dir.join(&name), crack_surface(f.cracks).as_bytes())?;
        self.crack_frames.push((f.time, name));
        write_atomic(
            &self.dir.join("cracks.pvd"),
            collection(&self.crack_frames).as_bytes(),
        )
    }
}

/// A .pvd collection of (time, file) entries.
fn collection(entries: &[(f64, String)]) -> String {
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (t, file) in entries {
        let _ = writeln!(
            pvd,
            "<DataSet timestep=\"{t:.9e}\" part=\"0\" file=\"{file}\"/>"
        );
    }
    pvd.push_str("</Collection>\n</VTKFile>\n");
    pvd
}

/// Two unit vectors spanning the plane normal to the unit vector `n`.
fn tangents(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    // The coordinate axis least aligned with n keeps the cross product well conditioned.
    let k = (0..3)
        .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let u = cross(n, e);
    let l = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    let u = u.map(|c| c / l);
    (u, cross(n, u))
}

/// The crack surface: one square per crack, side sqrt(area), centred at its contact point and
/// normal to the bond.
fn crack_surface(cracks: &[BondCrack]) -> String {
    let n = cracks.len();
    let mut s = String::with_capacity(400 * n + 1000);
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{n}\">", 4 * n);
    s.push_str(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for c in cracks {
        let (u, v) = tangents(c.normal);
        let h = 0.5 * c.area.sqrt();
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p: [f64; 3] = [0, 1, 2].map(|k| c.position[k] + h * (a * u[k] + b * v[k]));
            let _ = writeln!(s, "{:.9e} {:.9e} {:.9e}", p[0], p[1], p[2]);
        }
    }
    s.push_str("</DataArray>\n</Points>\n<CellData Scalars=\"broken\">\n");
    s.push_str("<DataArray type=\"UInt8\" Name=\"broken\" format=\"ascii\">\n");
    for c in cracks {
        let _ = write!(s, "{} ", c.broken() as u8);
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"mode\" format=\"ascii\">\n");
    for c in cracks {
        let _ = write!(s, "{} ", c.status);
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int32\" Name=\"block_id\" format=\"ascii\">\n");
    for c in cracks {
        let _ = write!(s, "{} ", c.block);
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Float64\" Name=\"area\" format=\"ascii\">\n");
    for c in cracks {
        let _ = write!(s, "{:.6e} ", c.area);
    }
    s.push_str("\n</DataArray>\n</CellData>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..4 * n {
        let _ = write!(s, "{i} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{} ", 4 * (i + 1));
    }
    s.push_str("\n</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    s
}
