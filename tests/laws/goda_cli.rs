//! `breakwater goda`: the JSON keys other tools read, the table, and clear errors for bad input.

fn goda(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_breakwater"))
        .arg("goda")
        .args(args)
        .output()
        .expect("runs")
}

const PAPER: [&str; 12] = [
    "--hd",
    "10",
    "--t",
    "12",
    "--h",
    "15",
    "--h-prime",
    "10",
    "--d",
    "8",
    "--hc",
    "5",
];

#[test]
fn json_has_the_documented_keys_and_values() {
    let mut args = PAPER.to_vec();
    args.push("--json");
    let out = goda(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    for key in [
        "l", "eta_star", "alpha1", "alpha2", "alpha3", "alpha_i", "p1", "p2", "p3", "p4", "pu",
        "fh", "fu",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // The hand-computed values of the library's test (physics::goda), through the command.
    let p1 = v["p1"].as_f64().unwrap();
    assert!((p1 - 112658.30854235917).abs() < 1e-6, "{p1}");
    let fh = v["fh"].as_f64().unwrap();
    assert!((fh - 1520315.6920979877).abs() < 1e-4, "{fh}");
    assert!(v["alpha_i"].is_null());
}

#[test]
fn table_and_takahashi_and_covered() {
    let mut args = PAPER.to_vec();
    args.extend(["--takahashi", "--bm", "15", "--covered"]);
    let out = goda(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for want in [
        "alpha_I (Takahashi)",
        "p1 (still water level)",
        "F_H horizontal force",
    ] {
        assert!(text.contains(want), "{text}");
    }
    // H/h = 0.667 > 0.6: lambda1 = lambda3 = 0.8, lambda2 = 0.
    assert!(text.contains("0.800,0.000,0.800"), "{text}");
}

#[test]
fn bad_inputs_are_clear_errors() {
    for (flag, value, want) in [
        ("--h-prime", "16", "must not exceed h = 15"),
        ("--d", "12", "must not exceed h_prime"),
        ("--beta", "120", "within 0..=90"),
        ("--h", "-3", "h (water depth"),
    ] {
        let mut args: Vec<&str> = PAPER.to_vec();
        let k = args.iter().position(|a| *a == flag);
        match k {
            Some(k) => args[k + 1] = value,
            None => args.extend([flag, value]),
        }
        let out = goda(&args);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{flag} {value}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
