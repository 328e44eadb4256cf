//! Axis ranges and "nice" tick positions (steps of 1, 2 or 5 times a power
//! of ten) with compact labels.

/// About `target` ticks covering `[lo, hi]`, at multiples of a nice step.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A label for tick value `v`: integers without decimals, small values in
/// as few digits as needed, large or tiny ones in exponent form.
pub fn label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.0e}");
    }
    if (v - v.round()).abs() < 1e-9 * a.max(1.0) {
        return format!("{}", v.round() as i64);
    }
    for digits in 1..6 {
        let s = format!("{v:.digits$}");
        if (s.parse::<f64>().unwrap_or(v) - v).abs() < 1e-9 * a {
            return s;
        }
    }
    format!("{v:.3}")
}

/// The finite range of `values`, widened a little so lines do not sit on
/// the frame, and made non-empty.
pub fn padded_range<'a>(values: impl IntoIterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in values {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_inside() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        let t = nice_ticks(-0.37, 0.81, 5);
        assert!(t.iter().all(|v| (-0.37..=0.81).contains(v)));
        assert_eq!(label(0.2), "0.2");
        assert_eq!(label(1500.0), "1500");
        assert_eq!(label(-0.05), "-0.05");
    }
}
