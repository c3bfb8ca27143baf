// f64 prelude. WGSL's pow/exp/log are not available in double precision on Vulkan
// (GLSL.std.450 defines them for 16/32-bit floats only; lavapipe returns garbage), so x^N is
// exp(N ln x) with a double-precision exp (range reduction by ln 2 split in two parts, Taylor
// polynomial of degree 13, |error| < 1e-17 on the reduced range) and ln from the f32 log
// refined by two Newton steps.
alias real = f64;
const INF: f64 = 1.0e300lf;
const MAXR: f64 = 1.0e300lf;

fn exp_f64(y: f64) -> f64 {
    if (y < -745.0lf) {
        return 0.0lf;
    }
    let k = round(y * 1.4426950408889634lf);
    let r = (y - k * 6.93147180369123816490e-01lf) - k * 1.90821492927058770002e-10lf;
    var p = 1.0lf / 6227020800.0lf;
    p = p * r + 1.0lf / 479001600.0lf;
    p = p * r + 1.0lf / 39916800.0lf;
    p = p * r + 1.0lf / 3628800.0lf;
    p = p * r + 1.0lf / 362880.0lf;
    p = p * r + 1.0lf / 40320.0lf;
    p = p * r + 1.0lf / 5040.0lf;
    p = p * r + 1.0lf / 720.0lf;
    p = p * r + 1.0lf / 120.0lf;
    p = p * r + 1.0lf / 24.0lf;
    p = p * r + 1.0lf / 6.0lf;
    p = p * r + 0.5lf;
    p = p * r + 1.0lf;
    p = p * r + 1.0lf;
    return ldexp(p, i32(k));
}

fn ln_f64(x: f64) -> f64 {
    var y = f64(log(f32(x)));
    y = y + (x * exp_f64(-y) - 1.0lf);
    y = y + (x * exp_f64(-y) - 1.0lf);
    return y;
}

fn powr(x: f64, n: f64) -> f64 {
    // Below 1e-37 (out of f32 range) x^N with N > 1 vanishes against N - 1 anyway.
    if (x < 1.0e-37lf) {
        return 0.0lf;
    }
    return exp_f64(n * ln_f64(x));
}

fn lnr(x: f64) -> f64 {
    return ln_f64(x);
}

fn exp_r(x: f64) -> f64 {
    return exp_f64(x);
}

// (sin x, cos x) in double precision (GLSL.std.450's sin and cos are 16/32-bit only): x
// reduced by pi/2 in two parts (fdlibm's pio2_1, pio2_1t; exact for |x| < 2^20 pi/2), then the
// Taylor polynomials to x^17 and x^16 on |r| <= pi/4 (|error| < 1e-17 there).
fn sin_cos_r(x: f64) -> vec2<f64> {
    let n = round(x * 0.63661977236758134lf);
    let r = (x - n * 1.57079632673412561417lf) - n * 6.07710050650619224932e-11lf;
    let r2 = r * r;
    var s = 1.0lf / 355687428096000.0lf;
    s = s * r2 - 1.0lf / 1307674368000.0lf;
    s = s * r2 + 1.0lf / 6227020800.0lf;
    s = s * r2 - 1.0lf / 39916800.0lf;
    s = s * r2 + 1.0lf / 362880.0lf;
    s = s * r2 - 1.0lf / 5040.0lf;
    s = s * r2 + 1.0lf / 120.0lf;
    s = s * r2 - 1.0lf / 6.0lf;
    s = (s * r2 + 1.0lf) * r;
    var c = 1.0lf / 20922789888000.0lf;
    c = c * r2 - 1.0lf / 87178291200.0lf;
    c = c * r2 + 1.0lf / 479001600.0lf;
    c = c * r2 - 1.0lf / 3628800.0lf;
    c = c * r2 + 1.0lf / 40320.0lf;
    c = c * r2 - 1.0lf / 720.0lf;
    c = c * r2 + 1.0lf / 24.0lf;
    c = c * r2 - 0.5lf;
    c = c * r2 + 1.0lf;
    let quadrant = ((i32(n) % 4) + 4) % 4;
    if (quadrant == 0) {
        return vec2<f64>(s, c);
    } else if (quadrant == 1) {
        return vec2<f64>(c, -s);
    } else if (quadrant == 2) {
        return vec2<f64>(-s, -c);
    }
    return vec2<f64>(-c, s);
}

fn time_rest() -> f64 {
    return sim[SIM_T_END] - sim[SIM_TIME];
}

fn time_advance(dt: f64) {
    sim[SIM_TIME] = sim[SIM_TIME] + dt;
}

fn time_now() -> f64 {
    return sim[SIM_TIME];
}
