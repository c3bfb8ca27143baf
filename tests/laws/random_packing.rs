//! The random packing (`resolution.packing = "random"`, issue 12 point 2): a scene gives one
//! packing per seed, masses and bond areas that add up, per-bond laws with an optional Weibull
//! scatter, clear errors for its keys, and a bar of it in tension with the concrete's E and f_t.

use breakwater::physics::concrete::{gamma, Material};
use breakwater::scene;
use breakwater::validation::uniaxial::{uniaxial_test_with, Bar};

fn block_scene(seed: u64, extra: &str) -> String {
    format!(
        "seed = {seed}\n[resolution]\npacking = \"random\"\nparticles_per_block = 400\n{extra}\n\
         [[bodies]]\nshape = \"tetrapod\"\ntype = \"0.5t\"\nposition = [0.0, 0.0, 1.0]\n\
         [[bodies]]\nshape = \"tetrapod\"\ntype = \"0.5t\"\nposition = [3.0, 0.0, 1.0]\n"
    )
}

fn build(text: &str) -> breakwater::setup::Built {
    let s = scene::parse(text, "t.toml").expect("parses");
    breakwater::setup::build(&s, "t.toml").expect("builds")
}

#[test]
fn a_seed_gives_one_packing_whose_masses_and_bonds_add_up() {
    let a = build(&block_scene(5, ""));
    let b = build(&block_scene(5, ""));
    let c = build(&block_scene(6, ""));
    let xs =
        |m: &breakwater::setup::Built| m.model.particles.iter().map(|p| p.x).collect::<Vec<_>>();
    assert_eq!(xs(&a), xs(&b));
    assert_eq!(a.model.bonds, b.model.bonds);
    assert_ne!(xs(&a), xs(&c));
    let n = a.bodies[0].particles;
    // Exactly the asked count, less the few removed where surfaces meet.
    assert!((390..=400).contains(&n), "{n}");
    // Polydisperse within the size ratio 1.5; mass follows r^3 and sums to rho V.
    let ps = &a.model.particles[..n];
    let (r_lo, r_hi) = ps.iter().fold((f64::MAX, 0.0f64), |(l, h), p| {
        (l.min(p.radius), h.max(p.radius))
    });
    assert!(
        r_hi / r_lo <= 1.5 + 1e-12 && r_hi / r_lo > 1.35,
        "{r_lo} {r_hi}"
    );
    let mass: f64 = ps.iter().map(|p| p.mass).sum();
    assert!((mass / a.bodies[0].mass - 1.0).abs() < 1e-12);
    for p in ps {
        let want =
            a.bodies[0].mass * p.radius.powi(3) / ps.iter().map(|q| q.radius.powi(3)).sum::<f64>();
        assert!((p.mass / want - 1.0).abs() < 1e-12);
    }
    // About 10 bonds per particle (Laguerre neighbours within the bond reach), each with its own
    // law; the two identical blocks share the laws.
    let per_particle = 2.0 * a.bodies[0].bonds as f64 / n as f64;
    assert!((7.0..13.0).contains(&per_particle), "{per_particle}");
    assert_eq!(a.model.bond_classes.len(), a.bodies[0].bonds);
    let nb = a.bodies[0].bonds;
    for k in 0..nb {
        assert_eq!(a.model.bonds[k].2, a.model.bonds[nb + k].2);
        let c = &a.model.bond_classes[a.model.bonds[k].2 as usize];
        assert!(c.area > 0.0 && c.l0 > 0.0 && c.f_t > 0.0);
    }
    // The bond areas scale with the particles: mean face area against the mean d^2.
    let mean_d = a.bodies[0].diameter;
    let mean_area = (0..nb).map(|k| a.model.bond_classes[k].area).sum::<f64>() / nb as f64;
    let ratio = mean_area / (mean_d * mean_d);
    assert!((0.2..1.0).contains(&ratio), "{ratio}");
}

#[test]
fn a_weibull_modulus_scatters_the_bond_strengths_per_body() {
    let a = build(&block_scene(
        5,
        "[materials.concrete]\nweibull_modulus = 10.0\n",
    ));
    let plain = build(&block_scene(5, ""));
    let nb = a.bodies[0].bonds;
    // One law per bond and per body now.
    assert_eq!(a.model.bond_classes.len(), 2 * nb);
    let ratios: Vec<f64> = (0..nb)
        .map(|k| {
            let (s, p) = (&a.model.bond_classes[k], &plain.model.bond_classes[k]);
            assert_eq!(s.k_s, p.k_s, "the stiffness does not scatter");
            s.f_t / p.f_t
        })
        .collect();
    let mean = ratios.iter().sum::<f64>() / nb as f64;
    let sd = (ratios.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / nb as f64).sqrt();
    let cv = (gamma(1.2) / gamma(1.1).powi(2) - 1.0).sqrt();
    // Sampling error of ~2000 draws: a few per cent.
    assert!((mean - 1.0).abs() < 0.02, "{mean}");
    assert!((sd / cv - 1.0).abs() < 0.1, "{sd} vs {cv}");
    let other = &a.model.bond_classes[nb..2 * nb];
    assert!(other
        .iter()
        .zip(&a.model.bond_classes[..nb])
        .any(|(x, y)| x.f_t != y.f_t));
}

#[test]
fn the_random_packing_keys_are_checked() {
    let err = |text: &str| {
        let s = scene::parse(text, "t.toml");
        match s {
            Err(e) => e.to_string(),
            Ok(s) => match breakwater::setup::build(&s, "t.toml") {
                Err(e) => e.to_string(),
                Ok(_) => String::new(),
            },
        }
    };
    let e = err(&block_scene(1, "size_ratio = 0.5"));
    assert!(
        e.contains("resolution.size_ratio") && e.contains("[1, 4]"),
        "{e}"
    );
    let e = err(&block_scene(
        1,
        "[materials.concrete]\nweibull_modulus = 0.5\n",
    ));
    assert!(e.contains("weibull_modulus"), "{e}");
    let e = err("[resolution]\npacking = \"random\"\n[[bodies]]\nshape = \"plate\"\nsize = [1.0, 1.0, 0.2]\nrebar = { spacing = 0.1 }\n");
    assert!(e.contains("resolution.packing") && e.contains("fcc"), "{e}");
    let e = err("[resolution]\npacking = \"hexagonal\"\n[[bodies]]\nshape = \"tetrapod\"\ntype = \"0.5t\"\n");
    assert!(e.contains("hexagonal") && e.contains("random"), "{e}");
}

#[test]
fn a_random_bar_in_tension_has_the_concretes_modulus_and_about_its_strength() {
    // The bar 0.8 x 0.3 x 0.3 m of mean diameter 0.05 m (632 particles), seed 1, along the
    // packing's x axis. The RANDOM_* factors were set from the mean of three axes (seed 1):
    // moduli 0.94-1.00 E; tensile peaks 0.89 / 0.99 / 1.12 f_t (a bar six particles across
    // scatters by about 12 % between realisations, seed 2 gave 0.99 and 0.91 of the factor's
    // target too).
    let m = Material::default();
    let r = uniaxial_test_with(
        &m,
        [0.8, 0.3, 0.3],
        0.05,
        Bar::Random { axis: 0, seed: 1 },
        0.005,
        0.03,
    )
    .expect("tension test");
    eprintln!(
        "modulus {:.4e} ({:.4} E), peak {:.4e} ({:.4} f_t)",
        r.modulus,
        r.modulus / m.young,
        r.peak.0,
        r.peak.0 / m.tensile_strength()
    );
    assert!((r.modulus / m.young - 1.0).abs() < 0.03, "{}", r.modulus);
    let peak = r.peak.0 / m.tensile_strength();
    assert!((0.8..1.0).contains(&peak), "{peak}");
}
