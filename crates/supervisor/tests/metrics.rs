//! Per-tick metrics against values computed by hand.

use bayesteer_supervisor::{COV_CAP, SupervisorError, TickMetrics, check_sample_count};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn one_to_four_uses_the_population_std() {
    // mean 2.5; squared deviations 2.25 + 0.25 + 0.25 + 2.25 = 5; 5 / 4 = 1.25.
    let m = TickMetrics::from_samples(&[1.0_f64, 2.0, 3.0, 4.0]).unwrap();
    assert_eq!(m.mean, 2.5);
    assert!(close(m.std, 1.25_f64.sqrt()), "{}", m.std);
    assert!(!close(m.std, (5.0_f64 / 3.0).sqrt())); // not the sample std
    assert!(close(m.cov, 100.0 * 1.25_f64.sqrt() / 2.5), "{}", m.cov);
    assert!(close(m.cov, 44.721_359_549_995_79));
    assert!(!m.cov_saturated);
    assert_eq!(m.odd_count, 0);
}

#[test]
fn cov_takes_the_sign_of_the_mean() {
    let m = TickMetrics::from_samples(&[-1.0_f64, -2.0, -3.0, -4.0]).unwrap();
    assert_eq!(m.mean, -2.5);
    assert!(close(m.cov, -44.721_359_549_995_79), "{}", m.cov);
    // -0.2, -0.3, -0.25, -0.25: deviations 0.05, -0.05, 0, 0; var 0.00125.
    let m = TickMetrics::from_samples(&[-0.2_f64, -0.3, -0.25, -0.25]).unwrap();
    assert!(close(m.mean, -0.25));
    assert!((m.std - 0.00125_f64.sqrt()).abs() < 1e-15);
    assert!((m.cov - -14.142_135_623_730_95).abs() < 1e-9, "{}", m.cov);
}

#[test]
fn one_outlier_among_ten_is_odd() {
    // Nine 0s and a 10: mean 1, var (9 * 1 + 81) / 10 = 9, std 3, 2 std = 6;
    // |10 - 1| = 9 > 6 is odd, |0 - 1| = 1 is not. CoV = 300 %.
    let mut s = [0.0_f64; 10];
    s[9] = 10.0;
    let m = TickMetrics::from_samples(&s).unwrap();
    assert_eq!((m.mean, m.std, m.odd_count), (1.0, 3.0, 1));
    assert!(close(m.cov, 300.0));
    // The same in f32.
    let s32: Vec<f32> = s.iter().map(|&x| x as f32).collect();
    assert_eq!(TickMetrics::from_samples(&s32).unwrap(), m);
}

#[test]
fn zero_mean_with_spread_saturates_and_counts_two_odd() {
    // 18 zeros, 10 and -10: mean exactly 0, var 200 / 20 = 10, 2 std = 6.32.
    let mut s = [0.0_f64; 20];
    s[0] = 10.0;
    s[1] = -10.0;
    let m = TickMetrics::from_samples(&s).unwrap();
    assert_eq!(m.mean, 0.0);
    assert!(close(m.std, 10.0_f64.sqrt()));
    assert_eq!(m.odd_count, 2);
    assert_eq!((m.cov, m.cov_saturated), (COV_CAP, true));
    // A hair below zero: saturated, negative.
    let m = TickMetrics::from_samples(&[-0.1_f64, 0.1 - 1e-12]).unwrap();
    assert_eq!((m.cov, m.cov_saturated), (-COV_CAP, true));
}

#[test]
fn equal_samples_have_no_spread_and_zero_cov() {
    for v in [0.0_f64, -0.3, 0.7] {
        let m = TickMetrics::from_samples(&[v; 30]).unwrap();
        assert!(m.std < 1e-15, "{}", m.std);
        assert!(m.cov.abs() < 1e-12 && !m.cov_saturated);
        assert_eq!(m.odd_count, 0);
    }
}

#[test]
fn two_samples_are_never_odd() {
    // Each of two samples is exactly one std from the mean.
    let m = TickMetrics::from_samples(&[0.0_f64, 1.0]).unwrap();
    assert_eq!((m.mean, m.std, m.odd_count), (0.5, 0.5, 0));
    assert!(close(m.cov, 100.0));
}

#[test]
fn fewer_than_two_samples_are_an_error() {
    let none: [f64; 0] = [];
    assert_eq!(
        TickMetrics::from_samples(&none),
        Err(SupervisorError::TooFewSamples { got: 0, min: 2 })
    );
    let e = TickMetrics::from_samples(&[0.1_f32]).unwrap_err();
    assert_eq!(e, SupervisorError::TooFewSamples { got: 1, min: 2 });
    assert!(e.to_string().contains("at least 2"), "{e}");
    assert!(check_sample_count(1).is_err());
    assert!(check_sample_count(2).is_ok());
}

#[test]
fn a_nan_or_infinite_sample_is_an_error_naming_it() {
    let e = TickMetrics::from_samples(&[0.1_f64, f64::NAN, 0.2]).unwrap_err();
    assert!(matches!(
        e,
        SupervisorError::NonFiniteSample { index: 1, .. }
    ));
    assert!(e.to_string().contains("sample 1"), "{e}");
    let e = TickMetrics::from_samples(&[f32::INFINITY, 0.2]).unwrap_err();
    assert!(matches!(
        e,
        SupervisorError::NonFiniteSample { index: 0, value } if value == f64::INFINITY
    ));
}

#[test]
fn saturated_cov_goes_into_json_as_a_number() {
    let m = TickMetrics::from_samples(&[-0.1_f64, 0.1]).unwrap();
    let json = serde_json::to_string(&m).unwrap();
    assert!(json.contains("\"cov\":1000000.0"), "{json}");
    assert!(json.contains("\"cov_saturated\":true"), "{json}");
    let back: TickMetrics = serde_json::from_str(&json).unwrap();
    assert_eq!(back, m);
}
