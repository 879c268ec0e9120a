//! The few statistics the runtime and its reports use, once: mean and
//! standard deviation, a 95 % confidence interval, nearest-rank quantiles,
//! and `mean ± sd` as text.
//! An empty sample has no mean: callers say what they show instead.

/// Mean and population standard deviation; `None` for no values.
pub fn mean_sd(xs: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let xs: Vec<f64> = xs.into_iter().collect();
    if xs.is_empty() {
        return None;
    }
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    Some((mean, var.sqrt()))
}

/// The `p`-quantile (0..=1) of sorted values by nearest rank: the value at
/// index round((n − 1)·p); `None` for no values.
pub fn quantile_sorted<T: Copy>(sorted: &[T], p: f64) -> Option<T> {
    let last = sorted.len().checked_sub(1)?;
    sorted.get(((last as f64) * p.clamp(0.0, 1.0)).round() as usize).copied()
}

/// The mean of a sample and the half-width of its 95 % confidence interval
/// (Student's t on the sample standard deviation); `None` for fewer than
/// two values.
pub fn mean_ci95(xs: &[f64]) -> Option<(f64, f64)> {
    // t(0.975, df) for df = 1..=30; beyond, the normal 1.96 is within 2 %.
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    let n = xs.len();
    if n < 2 {
        return None;
    }
    let (mean, sd) = mean_sd(xs.iter().copied())?;
    let sample_sd = sd * (n as f64 / (n as f64 - 1.0)).sqrt();
    let t = T.get(n - 2).copied().unwrap_or(1.96);
    Some((mean, t * sample_sd / (n as f64).sqrt()))
}

/// `mean ± sd` to `digits` decimals: `–` when there is no mean, the mean
/// alone when the spread is zero or undefined (a single value).
pub fn pm(mean: f64, sd: f64, digits: usize) -> String {
    if !mean.is_finite() {
        "–".to_string()
    } else if sd.is_finite() && sd > 0.0 {
        format!("{mean:.digits$} ± {sd:.digits$}")
    } else {
        format!("{mean:.digits$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_sd_of_a_sample_and_of_nothing() {
        assert_eq!(mean_sd([1.0, 3.0]), Some((2.0, 1.0)));
        assert_eq!(mean_sd([]), None);
    }

    #[test]
    fn quantiles_by_nearest_rank() {
        let v: Vec<u32> = (1..=100).collect();
        assert_eq!(quantile_sorted(&v, 0.5), Some(51));
        assert_eq!(quantile_sorted(&v, 0.99), Some(99));
        assert_eq!(quantile_sorted(&v, 1.0), Some(100));
        assert_eq!(quantile_sorted::<u32>(&[], 0.5), None);
    }

    #[test]
    fn a_confidence_interval_from_students_t() {
        assert_eq!(mean_ci95(&[1.0]), None);
        let (m, h) = mean_ci95(&[1.0, 2.0, 3.0]).expect("ci");
        // sd 1, n 3: 4.303 / sqrt(3).
        assert!((m - 2.0).abs() < 1e-12 && (h - 4.303 / 3f64.sqrt()).abs() < 1e-9, "{m} {h}");
    }

    #[test]
    fn plus_minus_text() {
        assert_eq!(pm(1.234, 0.5, 2), "1.23 ± 0.50");
        assert_eq!(pm(1.234, 0.0, 1), "1.2");
        assert_eq!(pm(f64::NAN, 1.0, 2), "–");
    }
}
