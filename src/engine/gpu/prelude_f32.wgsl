// f32 prelude: the builtin pow, and simulated time kept as a compensated (hi, lo) pair so that
// summing millions of microsecond steps does not lose the time axis to f32 rounding.
alias real = f32;
const INF: f32 = 3.0e38;
const MAXR: f32 = 3.0e38;

fn powr(x: f32, n: f32) -> f32 {
    if (x <= 0.0) {
        return 0.0;
    }
    return pow(x, n);
}

fn lnr(x: f32) -> f32 {
    return log(x);
}

fn exp_r(x: f32) -> f32 {
    return exp(x);
}

fn sin_cos_r(x: f32) -> vec2<f32> {
    return vec2<f32>(sin(x), cos(x));
}

fn time_rest() -> f32 {
    return (sim[SIM_T_END] - sim[SIM_TIME]) - sim[SIM_TIME_LO];
}

fn time_advance(dt: f32) {
    let s = sim[SIM_TIME] + dt;
    let bp = s - sim[SIM_TIME];
    let err = (sim[SIM_TIME] - (s - bp)) + (dt - bp);
    sim[SIM_TIME] = s;
    sim[SIM_TIME_LO] = sim[SIM_TIME_LO] + err;
}

fn time_now() -> f32 {
    return sim[SIM_TIME] + sim[SIM_TIME_LO];
}
