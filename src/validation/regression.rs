//! Least-squares straight lines, shared by the validation fits (the wall's power law, the
//! tension test's strain and modulus).

/// The least-squares line y = a + b x through `points`: returns (a, b). NaN when the x values
/// do not vary (or there are fewer than two points).
pub fn line_fit(points: impl IntoIterator<Item = (f64, f64)>) -> (f64, f64) {
    let (mut n, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, y) in points {
        n += 1.0;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    ((sy - b * sx) / n, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_recovered() {
        let (a, b) = line_fit((0..10).map(|k| (k as f64, 3.0 - 0.5 * k as f64)));
        assert!((a - 3.0).abs() < 1e-12 && (b + 0.5).abs() < 1e-12);
        assert!(line_fit([(1.0, 2.0)]).1.is_nan());
    }
}
