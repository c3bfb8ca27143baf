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

fn time_rest() -> f32 {
    return (sim[2] - sim[0]) - sim[1];
}

fn time_advance(dt: f32) {
    let s = sim[0] + dt;
    let bp = s - sim[0];
    let err = (sim[0] - (s - bp)) + (dt - bp);
    sim[0] = s;
    sim[1] = sim[1] + err;
}
