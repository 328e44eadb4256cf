//! The paper's odd counts beside what Gaussian samples give.
//!
//! The odd count of a tick is the number of its N MC samples farther than
//! 2 std from their mean (std the population one, `bayesteer_supervisor`'s
//! metrics). For N Gaussian samples of any mean and spread the expected
//! fraction is a function of N alone: with the population std, the
//! standardised deviation `u = (x_i - mean) / std` of one sample is the
//! internally studentised residual of the mean model, so
//! `u^2 / (N - 1) ~ Beta(1/2, (N - 2)/2)`, and with `v = |u| / sqrt(N - 1)`
//! (density proportional to `(1 - v^2)^((N - 4)/2)` on `[0, 1]`)
//!
//! ```text
//! P(|u| > 2) = int_{2/sqrt(N-1)}^1 (1 - v^2)^((N-4)/2) dv / int_0^1 (1 - v^2)^((N-4)/2) dv
//! ```
//!
//! (0 for N <= 5, where `|u| <= sqrt(N - 1) <= 2`; 4.55 % as N grows). It is
//! integrated here by Simpson's rule.
//!
//! So a total of odd counts over a drive is, to first order, N times the
//! ticks times this fraction: it counts ticks. What is left, the observed
//! fraction against the expected one, says only whether the samples' tails
//! are lighter or heavier than a Gaussian's; it says nothing about whether
//! the network is right, or unsure, since it does not depend on the spread.

/// The expected fraction of N Gaussian samples beyond 2 population std of
/// their mean (see the module doc); 0 for N <= 5.
pub fn gaussian_odd_fraction(n: usize) -> f64 {
    if n <= 5 {
        return 0.0;
    }
    let e = (n as f64 - 4.0) / 2.0;
    let f = |v: f64| (1.0 - v * v).max(0.0).powf(e);
    let lo = 2.0 / (n as f64 - 1.0).sqrt();
    simpson(f, lo, 1.0) / simpson(f, 0.0, 1.0)
}

/// Simpson's rule with 2000 intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const K: usize = 2000;
    let h = (b - a) / K as f64;
    let mut sum = f(a) + f(b);
    for i in 1..K {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(a + h * i as f64);
    }
    sum * h / 3.0
}

/// The observed odd fraction of a drive: its odd counts over its ticks
/// times its samples per tick; `None` for a drive without MC samples.
pub fn odd_fraction(odd_total: u64, ticks: u64, samples: usize) -> Option<f64> {
    (ticks > 0 && samples > 1).then(|| odd_total as f64 / (ticks as f64 * samples as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use bayesteer_supervisor::TickMetrics;
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn the_formula_agrees_with_seeded_gaussian_draws() {
        let mut rng = StdRng::seed_from_u64(7);
        let normal = Normal::new(0.3, 0.02).unwrap();
        for n in [6usize, 10, 30, 100] {
            let ticks = 40_000 / n * 10;
            let mut odd = 0u64;
            let mut xs = vec![0.0f64; n];
            for _ in 0..ticks {
                for x in xs.iter_mut() {
                    *x = normal.sample(&mut rng);
                }
                odd += u64::from(TickMetrics::from_samples(&xs).unwrap().odd_count);
            }
            let seen = odd as f64 / (ticks * n) as f64;
            let want = gaussian_odd_fraction(n);
            assert!(
                (seen - want).abs() < 0.002,
                "n {n}: seen {seen}, formula {want}"
            );
        }
    }

    #[test]
    fn few_samples_can_have_no_odd_one_and_many_tend_to_the_normal_tail() {
        assert_eq!(gaussian_odd_fraction(5), 0.0);
        assert!(gaussian_odd_fraction(6) > 0.0);
        assert!((gaussian_odd_fraction(10_000) - 0.0455).abs() < 0.0003);
    }

    #[test]
    fn a_drive_without_samples_has_no_odd_fraction() {
        assert_eq!(odd_fraction(0, 100, 1), None);
        assert_eq!(odd_fraction(0, 0, 30), None);
        assert_eq!(odd_fraction(150, 100, 30), Some(0.05));
    }
}
