//! `breakwater goda`: Goda's pressures for a sea state, as a table or JSON.

use crate::physics::goda::{covered_lambdas, goda, GodaInput, GodaPressure};
use anyhow::{anyhow, Result};

/// A sea state and a caisson for `goda`, as the command line gives them.
#[derive(clap::Args)]
pub struct GodaArgs {
    /// Design wave height H_D = H_max [m] (or give --h13 to derive it).
    #[arg(long)]
    pub hd: Option<f64>,
    /// Wave period [s] (Goda's T_max ~ T_1/3).
    #[arg(long)]
    pub t: f64,
    /// Water depth at the structure [m].
    #[arg(long)]
    pub h: f64,
    /// Depth of the caisson's base below the still water level, h' [m].
    #[arg(long = "h-prime")]
    pub h_prime: f64,
    /// Depth above the armour of the mound's berm, d [m].
    #[arg(long)]
    pub d: f64,
    /// Crest freeboard above the still water level, h_c [m].
    #[arg(long)]
    pub hc: f64,
    /// Wave angle to the breakwater's normal [deg].
    #[arg(long, default_value_t = 0.0)]
    pub beta: f64,
    /// Significant wave height H_1/3 [m]: gives h_b = h + 5 H_1/3 tan(theta) and, without
    /// --hd, H_max = min(1.8 H_1/3, the breaking height at h_b).
    #[arg(long)]
    pub h13: Option<f64>,
    /// Sea bed slope tan(theta) in front of the breakwater.
    #[arg(long, default_value_t = 0.0)]
    pub slope: f64,
    /// Berm width B_M [m] (for --takahashi).
    #[arg(long)]
    pub bm: Option<f64>,
    /// Takahashi's impulsive pressure coefficient: alpha2 becomes max(alpha2, alpha_I).
    #[arg(long)]
    pub takahashi: bool,
    /// Modification factors lambda1, lambda2, lambda3 (hydrostatic, dynamic, uplift).
    #[arg(long, value_delimiter = ',', num_args = 3, default_value = "1,1,1")]
    pub lambda: Vec<f64>,
    /// The factors for a caisson covered by wave-dissipating blocks (overrides --lambda).
    #[arg(long)]
    pub covered: bool,
    /// Water density [kg/m^3].
    #[arg(long, default_value_t = crate::physics::goda::SEA_WATER_DENSITY)]
    pub rho: f64,
    /// Caisson width B [m] (for the uplift force).
    #[arg(long, default_value_t = crate::physics::goda::DEFAULT_CAISSON_WIDTH)]
    pub b: f64,
    /// Print JSON (keys l, eta_star, alpha1, alpha2, alpha3, alpha_i, p1..p4, pu, fh, fu, mp, mu).
    #[arg(long)]
    pub json: bool,
}

impl GodaArgs {
    /// Goda's input, and the `covered` and `json` switches.
    fn into_input(self) -> (GodaInput, bool, bool) {
        let GodaArgs {
            hd,
            t,
            h,
            h_prime,
            d,
            hc,
            beta,
            h13,
            slope,
            bm,
            takahashi,
            lambda,
            covered,
            rho,
            b,
            json,
        } = self;
        let inp = GodaInput {
            hd,
            t,
            h,
            h_prime,
            d,
            hc,
            beta,
            h13,
            slope,
            bm,
            takahashi,
            // clap takes exactly three (`num_args = 3`).
            lambda: [lambda[0], lambda[1], lambda[2]],
            rho,
            b,
        };
        (inp, covered, json)
    }
}

/// Evaluates Goda's formula for `inp` (with the block-covered factors when `covered`) and
/// prints every intermediate, or JSON with `json`.
pub fn execute(args: GodaArgs) -> Result<()> {
    let (mut inp, covered, json) = args.into_input();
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
    line(
        "M_P overturning moment of F_H (about the base)",
        format!("{:.1}", p.mp / 1e3),
        "kN m/m",
    );
    line(
        "M_U overturning moment of F_U (about the heel)",
        format!("{:.1}", p.mu / 1e3),
        "kN m/m",
    );
    s
}
