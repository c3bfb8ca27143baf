//! Least-squares straight lines, shared by the validation fits (the wall's power law, the
//! tension test's strain and modulus), and the mean and spread of repeated realisations.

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

/// The mean and the sample standard deviation of `x` (standard deviation 0 for one value):
/// the figures of a set of realisations (seeds) of one test.
pub fn mean_sd(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 {
        x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    #[test]
    fn mean_sd_of_a_known_sample() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sample variance 32 / 7.
        let (m, s) = super::mean_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(m, 5.0);
        assert!((s - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
        assert_eq!(super::mean_sd(&[3.0]), (3.0, 0.0));
    }

    use super::*;

    #[test]
    fn a_line_is_recovered() {
        let (a, b) = line_fit((0..10).map(|k| (k as f64, 3.0 - 0.5 * k as f64)));
        assert!((a - 3.0).abs() < 1e-12 && (b + 0.5).abs() < 1e-12);
        assert!(line_fit([(1.0, 2.0)]).1.is_nan());
    }
}
