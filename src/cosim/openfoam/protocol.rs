//! The file protocol between breakwater and a fluid solver, written out so that another solver
//! can speak it (README, "Coupling your own OpenFOAM case").
//!
//! The exchange folder (`<case>/breakwater/`) holds two named pipes and the fluid's files:
//! 1. At the end of window `k` (k = 1, 2, ...; window k ends at `t0 + k * window`) the fluid
//!    writes its wall pressures to `fluid.tmp` and renames it to `fluid_<k>.dat` (so a reader
//!    never sees half a file). The file starts with the line
//!    `# breakwater exchange: window <k> time <t>` and then has one line per wall face:
//!    `x y z p` (m, m, m, Pa gauge), the OpenFOAM `surfaces` function object's `raw` format
//!    (comment lines start with `#`).
//! 2. It opens the pipe `release` for reading (before step 3, so the master's release never
//!    waits on it), writes the line `<k> <t>` into the pipe `ready`, and blocks reading one line
//!    from `release`.
//! 3. The master reads the line from `ready`, checks k and t against its own window, reads
//!    `fluid_<k>.dat`, advances the structure to `t`, and writes `<k> <t>` into `release`: the
//!    fluid goes on to window k + 1. The master keeps `exchange.csv` (one line per window:
//!    the window, both times, the faces, the patch force, the seconds it waited).
//!
//! Neither side polls: each blocks on a pipe. The master waits with a timeout and watches the
//! fluid's process, so a fluid that dies or stalls stops the run with the end of its log.

use std::path::Path;

/// The name of the exchange folder inside the working copy.
pub const FOLDER: &str = "breakwater";
/// The pipe the fluid announces a window's end in.
pub const READY: &str = "ready";
/// The pipe the master releases the fluid through.
pub const RELEASE: &str = "release";

/// The fluid's side of the handshake for OpenFOAM: run by its `systemCall` function object
/// at every window's end, after the `surfaces` (pressure) and `forces` function objects.
/// POSIX sh; `$1` is the surfaces function object's name.
pub const SYNC_SCRIPT: &str = r##"#!/bin/sh
# breakwater's window handshake (src/cosim/openfoam/protocol.rs): OpenFOAM's systemCall runs it
# at every coupling window's end. It hands the wall pressures over and waits for the release.
# Under MPI every rank runs it; rank 0 speaks for all (the others wait for it in the next time
# step's communication).
[ "${OMPI_COMM_WORLD_RANK:-${PMI_RANK:-0}}" = "0" ] || exit 0
# Shell builtins where they serve (each program started costs a fork and an exec): two
# programs (mv, rm) per window.
ex=breakwater
name=$1
k=0
[ -f $ex/window ] && read k < $ex/window
k=$((k + 1))
set -- postProcessing/$name/*/
if [ $# -ne 1 ] || [ ! -d "$1" ]; then
    echo "breakwater sync: expected one time folder in postProcessing/$name, found: $*" >&2
    echo "$k error" > $ex/ready
    exit 1
fi
d=${1%/}
t=${d##*/}
{
    echo "# breakwater exchange: window $k time $t"
    for f in "$d"/*.raw; do
        while IFS= read -r line; do echo "$line"; done < "$f"
    done
} > $ex/fluid.tmp || exit 1
mv $ex/fluid.tmp $ex/fluid_$k.dat
rm -rf "$d"
echo $k > $ex/window
exec 3<>$ex/release
echo "$k $t" > $ex/ready
read reply <&3
"##;

/// One window's wall pressures from the fluid: the face centres and their pressures.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidExchange {
    /// The window's index (1 for the first).
    pub window: u64,
    /// The fluid's time \[s\].
    pub time: f64,
    /// Face centres \[m\].
    pub centres: Vec<[f64; 3]>,
    /// Face pressures \[Pa\].
    pub pressure: Vec<f64>,
}

/// Parses an exchange file (see the module's documentation); the error names the file and
/// the line.
pub fn read_exchange(path: &Path) -> Result<FluidExchange, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse_exchange(&text).map_err(|m| format!("{}: {m}", path.display()))
}

/// Parses an exchange file's text.
pub fn parse_exchange(text: &str) -> Result<FluidExchange, String> {
    let mut lines = text.lines();
    let head = lines.next().unwrap_or("");
    let rest = head
        .strip_prefix("# breakwater exchange: window ")
        .ok_or_else(|| {
            format!("line 1 must be \"# breakwater exchange: window K time T\" (got \"{head}\")")
        })?;
    let (k, t) = rest
        .split_once(" time ")
        .ok_or_else(|| format!("line 1 has no time (got \"{head}\")"))?;
    let window: u64 = k
        .trim()
        .parse()
        .map_err(|_| format!("line 1: the window \"{k}\" is not a whole number"))?;
    let time: f64 = t
        .trim()
        .parse()
        .map_err(|_| format!("line 1: the time \"{t}\" is not a number"))?;
    let mut centres = Vec::new();
    let mut pressure = Vec::new();
    for (n, line) in lines.enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("line {}: \"{line}\" is not four numbers", n + 2))?;
        if v.len() != 4 || v.iter().any(|x| !x.is_finite()) {
            return Err(format!(
                "line {}: \"{line}\" must be four finite numbers x y z p",
                n + 2
            ));
        }
        centres.push([v[0], v[1], v[2]]);
        pressure.push(v[3]);
    }
    if centres.is_empty() {
        return Err("no face lines (x y z p)".into());
    }
    Ok(FluidExchange {
        window,
        time,
        centres,
        pressure,
    })
}

/// The faces as a profile over height: elevations `z - swl` ascending, faces at the same
/// height (within 1e-9 of the patch's height range) averaged.
pub fn profile(ex: &FluidExchange, swl: f64) -> (Vec<f64>, Vec<f64>) {
    let mut faces: Vec<(f64, f64)> = ex
        .centres
        .iter()
        .zip(&ex.pressure)
        .map(|(c, p)| (c[2], *p))
        .collect();
    faces.sort_by(|a, b| a.0.total_cmp(&b.0));
    let range = faces.last().map_or(0.0, |l| l.0) - faces.first().map_or(0.0, |f| f.0);
    let tol = 1e-9 * range.max(1.0);
    let (mut z, mut p, mut n) = (Vec::<f64>::new(), Vec::<f64>::new(), Vec::<f64>::new());
    for (fz, fp) in faces {
        match z.last() {
            Some(&last) if (fz - last).abs() <= tol => {
                let k = z.len() - 1;
                n[k] += 1.0;
                p[k] += (fp - p[k]) / n[k];
            }
            _ => {
                z.push(fz);
                p.push(fp);
                n.push(1.0);
            }
        }
    }
    (z.iter().map(|z| z - swl).collect(), p)
}

/// The still water's pressure at elevation `z` above the still water level: `rho g (-z)`
/// below it, 0 above \[Pa\].
pub fn still_water_pressure(z: f64, rho: f64, g: f64) -> f64 {
    rho * g * (-z).max(0.0)
}

/// The heights of a profile's faces: each face reaches halfway to its neighbours, the end
/// faces as far again beyond their centres \[m\].
pub fn face_heights(z: &[f64]) -> Vec<f64> {
    let n = z.len();
    (0..n)
        .map(|i| match (i, n) {
            (_, 1) => 0.0,
            (0, _) => z[1] - z[0],
            (i, n) if i == n - 1 => z[n - 1] - z[n - 2],
            (i, _) => 0.5 * (z[i + 1] - z[i - 1]),
        })
        .collect()
}

/// The still water's force per metre on the faces of a profile at elevations `z`:
/// the sum of [`still_water_pressure`] times [`face_heights`] \[N/m\] (what OpenFOAM's
/// `forces` gives for still water on the same faces, to the discretisation).
pub fn still_water_force(z: &[f64], rho: f64, g: f64) -> f64 {
    z.iter()
        .zip(face_heights(z))
        .map(|(z, dz)| still_water_pressure(*z, rho, g) * dz)
        .sum()
}

/// The last line of an OpenFOAM `forces` function object's `force.dat` at `time` (within
/// `tol`): the pressure force (the second vector) \[N\].
pub fn pressure_force_at(force_dat: &str, time: f64, tol: f64) -> Option<[f64; 3]> {
    force_dat.lines().rev().find_map(|line| {
        if line.starts_with('#') {
            return None;
        }
        let t: f64 = line.split_whitespace().next()?.parse().ok()?;
        if (t - time).abs() > tol {
            return None;
        }
        let vectors: Vec<&str> = line.split('(').skip(1).collect();
        let v: Vec<f64> = vectors
            .get(1)?
            .trim_end()
            .trim_end_matches(')')
            .split_whitespace()
            .map(|w| w.trim_end_matches(')').parse().ok())
            .collect::<Option<_>>()?;
        (v.len() == 3).then(|| [v[0], v[1], v[2]])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exchange_file_parses_and_becomes_a_profile() {
        let text = "# breakwater exchange: window 3 time 0.15\n# p  FACE_DATA 3\n# x  y  z  p\n270 0.5 0.375 10\n270 0.5 0.125 20\n270 0.7 0.125 30\n";
        let ex = parse_exchange(text).unwrap();
        assert_eq!((ex.window, ex.time, ex.pressure.len()), (3, 0.15, 3));
        let (z, p) = profile(&ex, 0.125);
        assert_eq!(z, vec![0.0, 0.25]);
        assert_eq!(p, vec![25.0, 10.0]);
        let bad = parse_exchange("# breakwater exchange: window 3 time 0.15\n270 0.5 x 1\n");
        assert!(bad.unwrap_err().contains("line 2"));
        assert!(parse_exchange("hello").unwrap_err().contains("line 1"));
    }

    #[test]
    fn the_still_waters_share_is_rho_g_depth_on_each_face() {
        // Faces 1 m high centred at -1.5, -0.5, 0.5: 1030 * 9.81 * (1.5 + 0.5) per metre.
        let z = [-1.5, -0.5, 0.5];
        assert_eq!(face_heights(&z), vec![1.0, 1.0, 1.0]);
        let f = still_water_force(&z, 1030.0, 9.81);
        assert!((f - 1030.0 * 9.81 * 2.0).abs() < 1e-9, "{f}");
        assert_eq!(still_water_pressure(0.5, 1030.0, 9.81), 0.0);
    }

    #[test]
    fn the_pressure_force_is_read_at_its_time() {
        let dat = "# Time (total) (pressure) (viscous)\n0.05\t(1 2 3)\t(4 5 6)\t(7 8 9)\n0.1\t(1 2 3)\t(40 50 60)\t(7 8 9)\n";
        assert_eq!(pressure_force_at(dat, 0.05, 1e-9), Some([4.0, 5.0, 6.0]));
        assert_eq!(pressure_force_at(dat, 0.1, 1e-9), Some([40.0, 50.0, 60.0]));
        assert_eq!(pressure_force_at(dat, 0.2, 1e-9), None);
    }
}
