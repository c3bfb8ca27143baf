//! The default drop (an 80t tetrapod landing at the speed of a 0.5 m drop, `cases/drop_80t_0.5m.toml`)
//! at several resolutions: failed and broken bonds, crack area (the summed areas of the broken
//! bonds), fragments, and where the cracks are (crack area by height above the floor, in
//! quarters of the block's height).
//!
//!     [DROP_RATE_EFFECT=1] cargo run --release --example drop_study -- [PARTICLES ...]   (default 700 2000)
//!
//! DROP_RATE_EFFECT=1 turns on the concrete's strain-rate effect (`strain_rate_effect = true`);
//! DROP_PACKING=random fills the block with the random packing; DROP_CONTACT_REFERENCE=D
//! area-scales the contact with the reference diameter D \[m\] (`contact_reference_diameter`;
//! D = "paper": the block's diameter at 700 particles); DROP_SEED=S sets the scene's seed (the
//! random packing's realisation).
use breakwater::engine::cracks::{bond_cracks, crack_area, fragments};
use breakwater::engine::Engine;
use breakwater::engine::{Query, Step};

fn main() {
    let counts: Vec<usize> = {
        let a: Vec<usize> = std::env::args()
            .skip(1)
            .map(|s| s.parse().unwrap())
            .collect();
        if a.is_empty() {
            vec![700, 2000]
        } else {
            a
        }
    };
    let text =
        std::fs::read_to_string("cases/drop_80t_0.5m.toml").expect("run from the repository root");
    for n in counts {
        let mut scene = text.replace(
            "type = \"80t\"",
            &format!("type = \"80t\"\nparticles = {n}"),
        );
        if let Ok(seed) = std::env::var("DROP_SEED") {
            let seed: u64 = seed.parse().expect("a seed");
            scene = format!("seed = {seed}\n{scene}");
        }
        if let Ok(p) = std::env::var("DROP_PACKING") {
            scene = scene.replacen(
                "[time]",
                &format!("[resolution]\npacking = \"{p}\"\n\n[time]"),
                1,
            );
        }
        let mut material = String::new();
        if std::env::var("DROP_RATE_EFFECT").is_ok() {
            material += "strain_rate_effect = true\n";
        }
        if let Ok(d) = std::env::var("DROP_CONTACT_REFERENCE") {
            // "paper": the 80t block's FCC diameter at the paper's 700 particles.
            let d: f64 = if d == "paper" {
                breakwater::geometry::tetrapod::TetrapodDims::of_type("80t")
                    .unwrap()
                    .geometry(None, 700)
                    .diameter
            } else {
                d.parse().expect("a diameter in m or \"paper\"")
            };
            material += &format!("contact_reference_diameter = {d}\n");
        }
        if !material.is_empty() {
            scene += &format!("\n[materials.concrete]\n{material}");
        }
        let s = breakwater::scene::parse(&scene, "drop").unwrap();
        let b = breakwater::setup::build(&s, "drop").unwrap();
        let mut e = Engine::<f64>::new(&b.model).unwrap();
        let t0 = std::time::Instant::now();
        e.advance_to(s.time.end).unwrap();
        let st = e.state();
        let cracks = bond_cracks(&st, &b.model);
        let frag = fragments(&st);
        let (failed, broken) = e.bond_counts();
        let modes = e.failure_modes();
        let z: Vec<f64> = st.x.iter().map(|x| x[2]).collect();
        let (z0, z1) = z
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let mut bands = [0.0; 4];
        for c in cracks.iter().filter(|c| c.broken()) {
            let k = (((c.position[2] - z0) / (z1 - z0) * 4.0) as usize).min(3);
            bands[k] += c.area;
        }
        let nb = b.model.bonds.len();
        println!(
            "{} particles, {nb} bonds (d {:.3} m): failed {failed} ({:.1} %; tension {}, compression {}, shear {}), broken {broken} ({:.1} %); crack area {:.2} m^2, by height quarter from the floor {:.2?} m^2; {} fragments, largest {:?}; {:.0} s",
            st.x.len(),
            2.0 * b.model.particles[0].radius,
            100.0 * failed as f64 / nb as f64,
            modes[0], modes[1], modes[2],
            100.0 * broken as f64 / nb as f64,
            crack_area(&cracks),
            bands,
            frag.len(),
            &frag[..frag.len().min(6)],
            t0.elapsed().as_secs_f64()
        );
    }
}
