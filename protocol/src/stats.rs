//! The few statistics the runtime and its reports use, once: mean and
//! standard deviation, nearest-rank quantiles, and `mean ± sd` as text.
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
    fn plus_minus_text() {
        assert_eq!(pm(1.234, 0.5, 2), "1.23 ± 0.50");
        assert_eq!(pm(1.234, 0.0, 1), "1.2");
        assert_eq!(pm(f64::NAN, 1.0, 2), "–");
    }
}
