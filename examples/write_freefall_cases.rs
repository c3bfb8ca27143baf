//! Writes cases/freefall_{1,8,34,64}.toml from the benchmark's scene (the paper's section 3(2)).
fn main() {
    for n in [1usize, 8, 34, 64] {
        let mut s = breakwater::bench::freefall::freefall_scene(n, 700, 0.002, 3.0);
        s.time.end = 0.01;
        s.time.output_interval = 0.001;
        let text = format!(
            "# Free fall of {n} 80t tetrapods (about 700 particles each) in a row onto a floor: the\n# paper's performance case (section 3(2), Fig. 4). Lowest particle surfaces 2 mm above the floor at 3 m/s.\n# Written by `cargo run --release --example write_freefall_cases`.\n{}",
            toml::to_string(&s).expect("scene serialises")
        );
        std::fs::write(format!("cases/freefall_{n}.toml"), text).expect("write");
    }
}
