//! The GPU's memory layout in one place: the storage bindings (name, element type, access, what
//! they hold) and the slots of the parameter and state arrays. The WGSL declarations and slot
//! constants are generated from these tables and put in front of `kernels.wgsl`, so the Rust
//! side and the kernels cannot disagree about a binding number or a slot.

/// One storage buffer binding.
pub struct Binding {
    /// Name in WGSL and in snapshots.
    pub name: &'static str,
    /// WGSL element type (`real` is the precision's alias).
    pub elem: &'static str,
    /// Whether the kernels only read it.
    pub read_only: bool,
    /// Work space of the reductions, not engine state: left out of snapshots and backups.
    pub scratch: bool,
    /// What it holds.
    pub doc: &'static str,
}

const fn b(name: &'static str, elem: &'static str, read_only: bool, doc: &'static str) -> Binding {
    Binding {
        name,
        elem,
        read_only,
        scratch: false,
        doc,
    }
}

/// A work-space binding (see [`Binding::scratch`]).
const fn scratch(
    name: &'static str,
    elem: &'static str,
    read_only: bool,
    doc: &'static str,
) -> Binding {
    Binding {
        name,
        elem,
        read_only,
        scratch: true,
        doc,
    }
}

/// Every binding of group 0, in binding order.
pub const BINDINGS: &[Binding] = &[
    b("pr", "real", true, "real parameters, slots PR_*"),
    b("pu", "u32", true, "integer parameters, slots PU_*"),
    b("sim", "real", false, "real state scalars, slots SIM_*"),
    b("simu", "atomic<u32>", false, "integer state and counters, slots SIMU_*"),
    b("pos", "real", false, "positions x_n, 3 per particle"),
    b("vel", "real", false, "velocities v_{n-1/2}, 3 per particle"),
    b("omg", "real", false, "angular velocities, 3 per particle"),
    b("frc", "real", false, "gathered force, 3 per particle"),
    b("trq", "real", false, "gathered torque, 3 per particle"),
    b("fext", "real", true, "plain external force set by the driver, 3 per particle"),
    b("fapp", "real", false, "applied external force (fext + loads), 3 per particle"),
    b("wext", "real", false, "work of the applied external force so far, 1 per particle"),
    b("ldat", "real", true, "loads: count, offsets, then per load direction (3), profile and schedule sizes, period, start, the tables, an area per particle (a flow load: profile size 0, the schedule, 13 wave and Morison constants, the stream function's 2 N coefficients, area, volume and attenuation per particle)"),
    b("pprop", "real", true, "radius, mass, inv_mass, inv_inertia per particle"),
    b("pmat", "u32", true, "material per particle"),
    b("bij", "u32", true, "i, j, class per bond"),
    b("bst", "real", false, "bond state: q_e (3), q_sp, q_sy, q_tmax, rate_max per bond"),
    b("bstat", "u32", false, "bond status bits (physics::bond::status, plus JUST_BROKEN)"),
    b("bout", "real", false, "bond output: force on i (3), n x f scaled (3)"),
    b("badj", "u32", true, "bond adjacency: n + 1 offsets, then bond * 2 + side entries"),
    b("cls", "real", true, "bond classes, CLS_FIELDS reals each (physics::bond::BondParams in order)"),
    b("laws", "real", true, "contact laws: e, nu, mu, zeta, r_ref per material pair, then per (wall, material) pair"),
    b("walls", "real", true, "walls: point (3), normal (3)"),
    b("wall_xi", "real", false, "tangential spring per particle and wall, 3 each"),
    b("gcount", "atomic<u32>", false, "grid: particles per bucket"),
    b("gstart", "u32", false, "grid: bucket offsets"),
    b("gitems", "u32", false, "grid: particles sorted by bucket"),
    b("sid", "u32", false, "contact slots (double-buffered by step parity): partner id"),
    b("sxi", "real", false, "contact slots: tangential spring, 3 each"),
    b("scount", "u32", false, "contact slots: count per particle and parity"),
    b("red", "real", false, "reductions: m / K per particle (n), speed^2 per particle (n), (|v_rel| / q_t)^2 per bond (m)"),
    scratch("scratch", "real", false, "the reductions' rows (the energy probe's x_n, v_n, w_n (3n each), wext_n (n), then E_TERMS terms per particle; or the wall forces, 3 per particle and wall), then from PU_RA_SUMS their sums per workgroup and column"),
];

/// The binding number of a buffer by name.
pub fn binding(name: &str) -> usize {
    BINDINGS
        .iter()
        .position(|b| b.name == name)
        .unwrap_or_else(|| panic!("no GPU binding named {name}"))
}

macro_rules! slots {
    ($table:ident, $($name:ident = $v:expr, $doc:expr;)*) => {
        $(#[doc = $doc] pub const $name: usize = $v;)*
        /// The slots as (name, index), for the WGSL constants.
        pub const $table: &[(&str, usize)] = &[$((stringify!($name), $v)),*];
    };
}

slots!(PR_SLOTS,
    PR_SKIN = 0, "neighbour skin (m)";
    PR_INV_CELL = 1, "1 / cell size (1/m)";
    PR_GRAVITY = 2, "gravity x, y, z (three slots) (m/s^2)";
    PR_ELASTIC_SAFETY = 5, "safety factor on sqrt(m / K)";
    PR_TENSILE_FRACTION = 6, "fraction of q_t a bond may move in a step";
    PR_CONTACT_FRACTION = 7, "fraction of the Hertz contact time";
    PR_DT_MAX = 8, "largest step (s)";
    PR_FIXED_DT = 9, "fixed step (s; > 0: fixed)";
    PR_HERTZ_TIME = 10, "Hertz time constant (<= 0: none)";
    PR_GB2 = 11, "bond damping stability factor squared";
    PR_GC2 = 12, "contact damping stability factor squared";
);
/// Reals in `pr`.
pub const PR_LEN: usize = 13;

slots!(PU_SLOTS,
    PU_N = 0, "particles";
    PU_BONDS = 1, "bonds";
    PU_BUCKETS = 2, "grid buckets (a power of two)";
    PU_WALLS = 3, "walls";
    PU_MATERIALS = 4, "materials";
    PU_BOND_MODE = 5, "0 none, 1 elastic, 2 fracture";
    PU_CONTACTS = 6, "contacts computed (0/1)";
    PU_SLOTS_K = 7, "contact slots per particle";
    PU_EXTERNAL = 8, "external forces or loads act (0/1): accumulate their work";
    PU_LOADS = 9, "number of loads";
    PU_RA_ROWS = 10, "a reduction's rows (written before each reduction)";
    PU_RA_COLS = 11, "a reduction's columns";
    PU_RA_BASE = 12, "where a reduction's rows start in scratch";
    PU_RA_SUMS = 13, "where its sums per workgroup go in scratch";
    PU_RA_PARITY = 14, "the contact slots' parity the energy probe's step wrote";
);
/// Words in `pu`.
pub const PU_LEN: usize = 15;

slots!(SIM_SLOTS,
    SIM_TIME = 0, "time (s)";
    SIM_TIME_LO = 1, "compensation of the time sum (f32)";
    SIM_T_END = 2, "end time of this advance (s)";
    SIM_DT = 3, "last dt (s)";
    SIM_KICK = 4, "kick of the last move, (dt_drift + dt) / 2 (s)";
    SIM_DT_DRIFT = 5, "last drift (s)";
    SIM_DT_MIN = 6, "smallest dt (s)";
    SIM_DT_MAX_SEEN = 7, "largest dt (s)";
    SIM_ELASTIC = 8, "elastic limit sqrt(m/K) of the stiffest particle at the last step (s)";
);
/// Reals in `sim`.
pub const SIM_LEN: usize = 9;

slots!(SIMU_SLOTS,
    SIMU_HALTED = 0, "halted (landed on the end time)";
    SIMU_STEPS = 1, "steps";
    SIMU_FAILED = 2, "failed bonds";
    SIMU_BROKEN = 3, "broken bonds";
    SIMU_FLAGS = 4, "flags: 1 contact near, 2 non-finite, 4 slot overflow, 8 a step too long (engine::guard)";
    SIMU_LAST_LIMIT = 5, "what limited the last dt";
    SIMU_LIMITED = 6, "steps per limit (six slots: elastic, tensile, contact, maximum, fixed, landing)";
    SIMU_FIXED_VIOLATIONS = 12, "fixed-dt steps above the elastic limit";
    SIMU_FIRST_BAD = 13, "first non-finite particle";
    SIMU_HALT_PENDING = 14, "halt at the next step (the last step landed, or went bad)";
    SIMU_NEAR = 15, "a contact was near at the last DetermineDt (for the step-length check)";
    SIMU_FIRST_FAST = 16, "first particle whose step was too long (engine::guard)";
);
/// Words in `simu`.
pub const SIMU_LEN: usize = 17;

/// The energy terms per particle: kinetic, gravity, external work, bond elastic, contact
/// elastic (the columns of the energy reduction).
pub const E_TERMS: usize = 5;

/// Reals per bond class in `cls`.
pub const CLS_FIELDS: usize = 21;

/// Reals per bond in `bst` (q_e, q_sp, q_sy, q_tmax, rate_max).
pub const BST: usize = 7;

/// The WGSL declarations of every binding and slot constant.
pub fn wgsl_declarations() -> String {
    let mut s =
        String::from("// ---- generated from engine/gpu/layout.rs: bindings and slots ----\n");
    for (k, b) in BINDINGS.iter().enumerate() {
        let access = if b.read_only { "read" } else { "read_write" };
        s += &format!(
            "// {}\n@group(0) @binding({k}) var<storage, {access}> {}: array<{}>;\n",
            b.doc, b.name, b.elem
        );
    }
    for table in [PR_SLOTS, PU_SLOTS, SIM_SLOTS, SIMU_SLOTS] {
        for (name, v) in table {
            s += &format!("const {name}: u32 = {v}u;\n");
        }
    }
    s += &format!("const CLS_FIELDS: u32 = {CLS_FIELDS}u;\n");
    s += &format!("const BST: u32 = {BST}u;\n");
    s += &format!("const E_TERMS: u32 = {E_TERMS}u;\n");
    s += &format!(
        "const STEP_LIMIT: f32 = {:?};\n",
        crate::engine::guard::STEP_DISPLACEMENT_LIMIT as f32
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binding_names_are_unique_and_slots_fit() {
        for (k, a) in BINDINGS.iter().enumerate() {
            assert_eq!(binding(a.name), k);
        }
        assert!(PR_SLOTS.iter().all(|(_, v)| *v < PR_LEN));
        assert!(PU_SLOTS.iter().all(|(_, v)| *v < PU_LEN));
        assert!(SIM_SLOTS.iter().all(|(_, v)| *v < SIM_LEN));
        assert!(SIMU_SLOTS.iter().all(|(_, v)| *v < SIMU_LEN));
        // The six per-limit counters and the three gravity components end before the next
        // slot (checked at compile time).
        const _: () = assert!(SIMU_LIMITED + 6 <= SIMU_FIXED_VIOLATIONS);
        const _: () = assert!(PR_GRAVITY + 3 <= PR_ELASTIC_SAFETY);
    }

    #[test]
    fn the_kernels_use_no_binding_or_slot_by_number() {
        // Every access to the parameter and state arrays goes through a generated constant.
        let src = include_str!("kernels.wgsl");
        for arr in ["pr", "pu", "sim", "simu"] {
            for (k, _) in src.match_indices(&format!("{arr}[")) {
                let before = src[..k].chars().last().unwrap_or(' ');
                if before.is_alphanumeric() || before == '_' {
                    continue;
                }
                let rest = &src[k + arr.len() + 1..];
                assert!(
                    !rest.starts_with(|c: char| c.is_ascii_digit()),
                    "kernels.wgsl indexes {arr} by a number: {}",
                    &rest[..rest.len().min(20)]
                );
            }
        }
        assert!(
            !src.contains("@binding("),
            "bindings are generated from layout.rs"
        );
    }
}
