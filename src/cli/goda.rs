//! `breakwater goda`: Goda's pressures for a sea state, as a table or JSON.

use crate::physics::goda::{covered_lambdas, goda, GodaInput, GodaPressure};
use anyhow::{anyhow, Result};

/// Evaluates Goda's formula for `inp` (with the block-covered factors when `covered`) and
/// prints every intermediate, or JSON with `json`.
pub fn execute(mut inp: GodaInput, covered: bool, json: bool) -> Result<()> {
    if covered {
        // The factors depend on H_D / h: evaluate once for H_D, then with the factors.
        let h_d = goda(&inp).map_err(|e| anyhow!("goda: {e}"))?.h_d;
        inp.lambda = covered_lambdas(h_d, inp.h);
    }
    let p = goda(&inp).map_err(|e| anyhow!("goda: {e}"))?;
    if inp.h13.is_none() {
        eprintln!(
            "note: without --h13, the depth 5 H1/3 seaward is taken as h_b = h = {} m (a flat bed); give --h13 and --slope for Goda's h_b",
            inp.h
        );
    }
    for w in p.warnings() {
        eprintln!("warning: {w}");
    }
    let text = if json {
        format!("{}\n", to_json(&p))
    } else {
        table(&inp, &p)
    };
    super::print_or_pipe_closed(&text)
}

/// The JSON object: the keys the issue fixed (pressures in Pa, forces in N/m) and the rest of
/// the intermediates.
pub fn to_json(p: &GodaPressure) -> String {
    serde_json::to_string_pretty(p).expect("serialises")
}

/// The printed table.
pub fn table(inp: &GodaInput, p: &GodaPressure) -> String {
    let mut s = String::new();
    let mut line = |name: &str, v: String, unit: &str| {
        s.push_str(&format!("{name:<44} {v:>14} {unit}\n"));
    };
    let f = |v: f64| format!("{v:.4}");
    let kpa = |v: f64| format!("{:.3}", v / 1e3);
    line("deep-water wavelength L0", f(p.l0), "m");
    line("wavelength at the structure L", f(p.l), "m");
    line("depth 5 H1/3 seaward h_b", f(p.h_b), "m");
    line("design wave height H_D = H_max", f(p.h_d), "m");
    line(
        "modification factors lambda1..3",
        format!(
            "{:.3},{:.3},{:.3}",
            inp.lambda[0], inp.lambda[1], inp.lambda[2]
        ),
        "",
    );
    line("eta* (pressure vanishes)", f(p.eta_star), "m above SWL");
    line("alpha1", f(p.alpha1), "");
    line("alpha2", f(p.alpha2), "");
    line("alpha3", f(p.alpha3), "");
    line("alpha_I (Takahashi)", p.alpha_i.map_or("-".into(), f), "");
    line("p1 (still water level)", kpa(p.p1), "kPa");
    line("p2 (sea bed)", kpa(p.p2), "kPa");
    line("p3 (caisson base)", kpa(p.p3), "kPa");
    line("p4 (crest)", kpa(p.p4), "kPa");
    line("pu (uplift at the heel)", kpa(p.pu), "kPa");
    line("F_H horizontal force", format!("{:.1}", p.fh / 1e3), "kN/m");
    line(
        &format!("F_U uplift force (B = {} m)", inp.b),
        format!("{:.1}", p.fu / 1e3),
        "kN/m",
    );
    s
}
