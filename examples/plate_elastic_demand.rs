//! How far the plate cases overload the plate: runs a plate case with elastic (never failing)
//! bonds and reports, over the impact, the largest tensile strain of every plate bond against
//! the bonds' tensile peak strain (eq 5's q_t / L0), by region (the classifier's punching
//! cone, the back half outside it, the front half outside it).
//!
//!     cargo run --release --example plate_elastic_demand -- cases/plate_impact_1.2.toml [d_plate] [block_particles]

use breakwater::engine::{BondMode, Engine};
use breakwater::engine::{Query, Step};
use breakwater::geometry::tetrapod::TetrapodDims;
use breakwater::scene;
use breakwater::studies::plate::{place_block, PlateFrame};
use breakwater::validation::failure_mode::{in_cone, FailurePoint, PlateLoad};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args
        .get(1)
        .expect("usage: plate_elastic_demand CASE [d_plate] [block_particles]");
    let mut s = scene::load(std::path::Path::new(case)).expect("case loads");
    s.effects.bonds = BondMode::Elastic;
    let plate_k = s
        .bodies
        .iter()
        .position(|b| b.rebar.is_some())
        .expect("a reinforced plate");
    let block_k = s
        .bodies
        .iter()
        .position(|b| b.block_type.is_some())
        .expect("a block");
    if let Some(d) = args.get(2) {
        s.bodies[plate_k].diameter = Some(d.parse().expect("d_plate in m"));
    }
    if let Some(n) = args.get(3) {
        s.bodies[block_k].particles = Some(n.parse().expect("block particles"));
    }
    place_block(&mut s, case, plate_k, block_k).expect("block placed");
    let frame = PlateFrame::of(&s.bodies[plate_k]);
    let built = breakwater::setup::build(&s, case).expect("builds");
    let m = &built.model;
    let t = s.bodies[plate_k].size.unwrap()[2];
    // The bonds' tensile peak strain, q_t / L0 of eq 5 (the material's times the lattice
    // calibration's tensile factor; every fracture class of one material has the same).
    let eps_t = m
        .bond_classes
        .iter()
        .find(|c| c.fracture)
        .map(|c| c.q_t / c.l0)
        .expect("a fracture bond class");
    let tip = TetrapodDims::of_type(s.bodies[block_k].block_type.as_deref().unwrap())
        .expect("a catalogue block")
        .r1;
    let load = PlateLoad {
        thickness: t,
        load_radius: tip,
        particle_diameter: built.bodies[plate_k].diameter,
        plate_bonds: 0,
    };
    // The impact point: the block's centre of mass in plate coordinates.
    let (mut c, mut mass) = ([0.0; 3], 0.0);
    for p in m.particles.iter().filter(|p| p.body as usize == block_k) {
        for (ck, xk) in c.iter_mut().zip(p.x) {
            *ck += p.mass * xk;
        }
        mass += p.mass;
    }
    let impact = frame.in_plane(c.map(|x| x / mass));
    let plate_bonds: Vec<usize> = (0..m.bonds.len())
        .filter(|&b| {
            let (i, j, c) = m.bonds[b];
            m.particles[i as usize].body as usize == plate_k
                && m.particles[j as usize].body as usize == plate_k
                && m.bond_classes[c as usize].fracture
        })
        .collect();
    let mut e = Engine::<f64>::new(m).expect("valid");
    let mut max_strain = vec![0.0f64; m.bonds.len()];
    while e.time() < s.time.end {
        e.step().expect("stable");
        let st = e.state();
        for &b in &plate_bonds {
            let (i, j, c) = m.bonds[b];
            let (xi, xj) = (st.x[i as usize], st.x[j as usize]);
            let l = ((xi[0] - xj[0]).powi(2) + (xi[1] - xj[1]).powi(2) + (xi[2] - xj[2]).powi(2))
                .sqrt();
            let l0 = m.bond_classes[c as usize].l0;
            max_strain[b] = max_strain[b].max((l - l0) / l0);
        }
    }
    let mut counts = [[0usize; 2]; 3]; // region: cone, back, front; [all, over eps_t]
    for &b in &plate_bonds {
        let (i, j, _) = m.bonds[b];
        let (xi, xj) = (m.particles[i as usize].x, m.particles[j as usize].x);
        let mid = [
            0.5 * (xi[0] + xj[0]),
            0.5 * (xi[1] + xj[1]),
            0.5 * (xi[2] + xj[2]),
        ];
        let q = frame.in_plane(mid);
        let p = FailurePoint {
            depth: frame.depth(mid, t),
            offset: [q[0] - impact[0], q[1] - impact[1]],
        };
        let region = if in_cone(&p, &load) {
            0
        } else if p.depth > 0.5 * t {
            1
        } else {
            2
        };
        counts[region][0] += 1;
        if max_strain[b] > eps_t {
            counts[region][1] += 1;
        }
    }
    let top = plate_bonds
        .iter()
        .map(|&b| max_strain[b])
        .fold(0.0, f64::max);
    println!(
        "{case} with elastic bonds to {} s: largest plate bond tensile strain {top:.3e} = {:.1} x the tensile peak strain {eps_t:.1e}",
        s.time.end,
        top / eps_t
    );
    for (name, c) in [
        "cone",
        "back half outside the cone",
        "front half outside the cone",
    ]
    .iter()
    .zip(counts)
    {
        println!(
            "  {name:<28} {:>6} bonds, {:>6} ({:.0} %) stretched past the tensile peak",
            c[0],
            c[1],
            100.0 * c[1] as f64 / c[0].max(1) as f64
        );
    }
}
