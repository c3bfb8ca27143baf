//! Each load model's force on one block of the default breakwater for one wave, side by side
//! (VALIDATION.md, issue 31): Goda's wall pressure on the block's silhouette times the
//! Froude-Krylov factor 0.075 (the cases' setting) and times 1 (the paper's text read
//! literally), and the Morison force of the standing wave's flow on the block at rest, over one
//! period, by linear and by stream function theory, each in the free stream and at the
//! default's attenuation; with the block's buoyancy and weight in water for scale. The blocks stand
//! as placed (before the drop), so the numbers are the loads' sizes, not a run's.
//!
//!     cargo run --release --example block_loads -- [--block NAME]
//!
//! Default block: block_t1_c1_r0 (the middle tier's seaward block).

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let block = args
        .iter()
        .position(|a| a == "--block")
        .map(|i| args[i + 1].clone())
        .unwrap_or_else(|| "block_t1_c1_r0".into());
    let default = breakwater::scene::DEFAULT_SCENE;
    // The default's Goda table on every body, with a given armour factor.
    let goda = |factor: f64| {
        default.replace(
            "bodies = [\"caisson_wall\"]\n",
            &format!("armour_factor = {factor}\n"),
        )
    };
    let build = |text: &str| {
        let s = breakwater::scene::parse(text, "<default>").expect("parses");
        let b = breakwater::setup::build(&s, "<default>").expect("builds");
        (s, b)
    };
    let (_, b) = build(default);
    let body = b
        .bodies
        .iter()
        .find(|x| x.name == block)
        .unwrap_or_else(|| panic!("no body {block}"));
    let range = body.first_particle..body.first_particle + body.particles;
    let x: Vec<[f64; 3]> = b.model.particles.iter().map(|p| p.x).collect();
    let r: Vec<f64> = b.model.particles.iter().map(|p| p.radius).collect();
    let loads_of = |b: &breakwater::setup::Built| -> Vec<breakwater::loads::SurfaceLoad> {
        b.loads.iter().flat_map(|l| l.loads(&x, &r)).collect()
    };
    let period = 12.0;
    let times: Vec<f64> = (0..=2400).map(|k| period * k as f64 / 2400.0).collect();
    let z_range = range
        .clone()
        .map(|i| x[i][2])
        .fold((f64::MAX, f64::MIN), |(a, c), z| (a.min(z), c.max(z)));
    println!(
        "{block}: mass {:.0} kg, volume {:.2} m^3, particles {} with centres at z = {:.2} .. {:.2} m",
        body.mass, body.volume, body.particles, z_range.0, z_range.1
    );
    // Goda: the pulse's peak over the period (the default's half-sine peaks at 3 s).
    for factor in [0.075, 1.0] {
        let (_, bg) = build(&goda(factor));
        let wave = loads_of(&bg)
            .into_iter()
            .find(|l| l.name == "wave")
            .expect("the wave");
        let peak = times
            .iter()
            .map(|&t| {
                range
                    .clone()
                    .map(|i| wave.force(t, x[i][2], wave.area[i])[0])
                    .sum::<f64>()
            })
            .fold(0.0f64, f64::max);
        let silhouette: f64 = range.clone().map(|i| wave.area[i]).sum();
        println!(
            "Goda x {factor}: horizontal peak {:.3} MN (silhouette seen {:.2} m^2), vertical 0",
            peak / 1e6,
            silhouette / factor
        );
    }
    // Morison at rest over one period (the ramp taken as done), by each theory.
    let all = loads_of(&b);
    for theory in ["linear", "stream_function"] {
        for attenuation in ["1.0", "0.45"] {
            let text = default
                .replace(
                    "theory = \"stream_function\"\n",
                    &format!("theory = \"{theory}\"\n"),
                )
                .replace(
                    "attenuation = 0.45\n",
                    &format!("attenuation = {attenuation}\n"),
                );
            let (_, bm) = build(&text);
            let loads = loads_of(&bm);
            let m = loads.iter().find(|l| l.name == "morison").expect("morison");
            morison_over_a_period(m, range.clone(), &x, &times, theory, attenuation);
        }
    }
    let buoy: f64 = all
        .iter()
        .filter(|l| l.name == "buoyancy")
        .map(|l| {
            range
                .clone()
                .map(|i| l.force(0.0, x[i][2], l.area[i])[2])
                .sum::<f64>()
        })
        .sum();
    println!(
        "buoyancy {:.3} MN, weight {:.3} MN, weight in water {:.3} MN",
        buoy / 1e6,
        body.mass * 9.81 / 1e6,
        (body.mass * 9.81 - buoy) / 1e6
    );
}

/// The Morison force of `m` on the particles `range` at rest at `x` over `times`: its
/// horizontal and vertical range and the drag's and the inertia's peaks alone.
fn morison_over_a_period(
    m: &breakwater::loads::SurfaceLoad,
    range: std::ops::Range<usize>,
    x: &[[f64; 3]],
    times: &[f64],
    theory: &str,
    attenuation: &str,
) {
    let flow = m.flow.as_ref().unwrap();
    let (mut fx, mut fz) = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
    let (mut drag_peak, mut inertia_peak) = (0.0f64, 0.0f64);
    let mut drag_only = flow.clone();
    drag_only.c_m = 0.0;
    let mut inertia_only = flow.clone();
    inertia_only.c_d = 0.0;
    for &t in times {
        let f = range.clone().fold([0.0; 3], |s, i| {
            let f = flow.force(m.direction, 1.0, m.area[i], i, x[i], [0.0; 3], t);
            [s[0] + f[0], s[1] + f[1], s[2] + f[2]]
        });
        fx = (fx.0.min(f[0]), fx.1.max(f[0]));
        fz = (fz.0.min(f[2]), fz.1.max(f[2]));
        let sum = |ft: &breakwater::loads::FlowTerms| {
            range
                .clone()
                .map(|i| ft.force(m.direction, 1.0, m.area[i], i, x[i], [0.0; 3], t)[0])
                .sum::<f64>()
                .abs()
        };
        drag_peak = drag_peak.max(sum(&drag_only));
        inertia_peak = inertia_peak.max(sum(&inertia_only));
    }
    let area: f64 = range.clone().map(|i| m.area[i]).sum();
    println!(
        "Morison, {theory}, attenuation {attenuation} (C_D {}, C_M {}): horizontal {:.3} .. {:.3} MN (drag alone up to {:.3}, inertia alone up to {:.3}; drag area {area:.2} m^2), vertical {:.3} .. {:.3} MN",
        flow.c_d,
        flow.c_m,
        fx.0 / 1e6,
        fx.1 / 1e6,
        drag_peak / 1e6,
        inertia_peak / 1e6,
        fz.0 / 1e6,
        fz.1 / 1e6
    );
}
