//! Runs a scene and lists where bonds failed and broke (a development aid).
use breakwater::engine::Engine;
use breakwater::physics::bond::status;
fn main() {
    let path = std::env::args().nth(1).expect("scene");
    let s = breakwater::scene::load(std::path::Path::new(&path)).unwrap();
    let b = breakwater::scene::build(&s, &path).unwrap();
    let mut e = Engine::<f64>::new(&b.model).unwrap();
    let mut max_tension = 0.0f64;
    let mut t = 0.0;
    while t < s.time.end {
        t += 1e-4;
        e.advance_to(t).unwrap();
        let st = e.state();
        for k in 0..st.bond_i.len() {
            let (i, j) = (st.bond_i[k] as usize, st.bond_j[k] as usize);
            let d = ((st.x[i][0] - st.x[j][0]).powi(2)
                + (st.x[i][1] - st.x[j][1]).powi(2)
                + (st.x[i][2] - st.x[j][2]).powi(2))
            .sqrt();
            let l0 = b.bodies[0].diameter;
            max_tension = max_tension.max((d - l0) / l0);
        }
    }
    println!("max bond tensile strain {max_tension:.3e}");
    let st = e.state();
    let mut rows = Vec::new();
    for k in 0..st.bond_i.len() {
        let s = st.bond_state[k].status;
        if s == 0 {
            continue;
        }
        let (i, j) = (st.bond_i[k] as usize, st.bond_j[k] as usize);
        let z = 0.5 * (st.x[i][2] + st.x[j][2]);
        let r =
            (0.25 * ((st.x[i][0] + st.x[j][0]).powi(2) + (st.x[i][1] + st.x[j][1]).powi(2))).sqrt();
        rows.push((z, r, s));
    }
    rows.sort_by(|a, b| a.partial_cmp(b).unwrap());
    for (z, r, s) in rows.iter().filter(|r| r.2 & status::BROKEN != 0) {
        println!("broken z {z:.3} rxy {r:.3} status {s}");
    }
    let mut hist = [0usize; 12];
    for (z, _, _) in &rows {
        hist[((z / 0.5).floor().clamp(0.0, 11.0)) as usize] += 1;
    }
    println!("failed by z (0.5 m bins): {hist:?}");
}
