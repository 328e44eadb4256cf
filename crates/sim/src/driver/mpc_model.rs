//! The MPC's prediction model: the linear bicycle model in error
//! coordinates along the centreline, discretised exactly (zero-order hold,
//! matrix exponential) and condensed over the horizon.
//!
//! State `x = [e, psi_e, v_y, r, delta]`: lateral offset (m, + left), heading
//! error (car yaw minus track heading = `-angle`, rad), lateral speed (m/s),
//! yaw rate (rad/s), wheel angle (rad). Input `u`: wheel-angle rate (rad/s).
//! Disturbance: the centreline curvature `kappa` (1/m). At a speed `v_x`
//! held over the horizon:
//!
//! ```text
//! de/dt     = v_y + v_x psi_e
//! dpsi_e/dt = r - v_x kappa
//! dv_y/dt   = -(Cf + Cr)/(m v_x) v_y + (-(a Cf - b Cr)/(m v_x) - v_x) r + Cf/m delta
//! dr/dt     = -(a Cf - b Cr)/(I v_x) v_y - (a^2 Cf + b^2 Cr)/(I v_x) r + a Cf/I delta
//! ddelta/dt = u
//! ```
//!
//! Condensed: `x_{k+1} = c_k + sum_{j<=k} G_{k-j} u_j` for `k = 0..N-1`, with
//! `c` the free response (zero input, curvature preview included) and
//! `G_m = A^m B` the impulse response.
//!
//! When the speed changes over the horizon (a takeover braking at a planned
//! deceleration) each step has its own model `A_k, B_k, E_k`, discretised at
//! that step's speed, and [`predict_varying`] condenses the time-varying
//! chain directly into the blocked input map.

use nalgebra::{SMatrix, SVector};

use super::vehicle::BicycleParams;

/// Number of states.
pub(crate) const NX: usize = 5;
/// Index of the lateral offset in the state.
pub(crate) const E: usize = 0;
/// Index of the yaw rate in the state.
pub(crate) const YAW_RATE: usize = 3;
/// Index of the wheel angle in the state.
pub(crate) const DELTA: usize = 4;

/// A state vector.
pub(crate) type State = SVector<f64, NX>;

/// The tyres as the model sees them near an operating point: each axle's
/// lateral force `F = c alpha + f0` (N), the tangent of the car's tyre law
/// at the axle's present slip. At zero slip it is the linear bicycle
/// model (`c` the cornering stiffness, `f0 = 0`); with a saturated tyre
/// `c` is small and `f0` carries the force it already gives, so the plan
/// knows that more slip buys little.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TyreLine {
    /// Front axle's tangent stiffness, N/rad.
    pub cf: f64,
    /// Rear axle's tangent stiffness, N/rad.
    pub cr: f64,
    /// Front axle's force at zero slip on the tangent, N.
    pub ff0: f64,
    /// Rear axle's force at zero slip on the tangent, N.
    pub fr0: f64,
}

impl TyreLine {
    /// The linear tyres of `car` (its cornering stiffnesses).
    pub fn linear(car: &BicycleParams) -> Self {
        TyreLine {
            cf: car.cornering_front,
            cr: car.cornering_rear,
            ff0: 0.0,
            fr0: 0.0,
        }
    }

    /// The tangent of the car's tyre law `F = D tanh(C alpha / D)` at the
    /// slips `(alpha_f, alpha_r)` (rad), with `(D_f, D_r)` the lateral grip
    /// each axle has left (N).
    pub fn at_slip(car: &BicycleParams, alpha: (f64, f64), grip: (f64, f64)) -> Self {
        let tangent = |c: f64, alpha: f64, d: f64| {
            if d <= 1e-9 {
                return (0.0, 0.0);
            }
            let t = (c * alpha / d).tanh();
            let slope = c * (1.0 - t * t);
            (slope, d * t - slope * alpha)
        };
        let (cf, ff0) = tangent(car.cornering_front, alpha.0, grip.0);
        let (cr, fr0) = tangent(car.cornering_rear, alpha.1, grip.1);
        TyreLine { cf, cr, ff0, fr0 }
    }
}

/// The discrete model at one speed and step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Discrete {
    /// State transition.
    pub a: SMatrix<f64, NX, NX>,
    /// Input column.
    pub b: State,
    /// Curvature column.
    pub e: State,
    /// What the tyres' force offsets add at every step.
    pub d: State,
}

/// Discretises the linear model at speed `vx` (m/s, positive) and step
/// `dt` (s).
#[cfg(test)]
pub(crate) fn discretise(car: &BicycleParams, vx: f64, dt: f64) -> Discrete {
    discretise_with(car, &TyreLine::linear(car), vx, dt)
}

/// Discretises the model with the tyres `tyres` at speed `vx` (m/s,
/// positive) and step `dt` (s).
pub(crate) fn discretise_with(car: &BicycleParams, tyres: &TyreLine, vx: f64, dt: f64) -> Discrete {
    let (m, iz) = (car.mass, car.yaw_inertia);
    let (a, b) = (car.cg_to_front, car.cg_to_rear);
    let (cf, cr) = (tyres.cf, tyres.cr);
    // Augmented [x; u; kappa; 1] so that one exponential gives A, B, E and
    // the offsets' drift.
    let mut mc = SMatrix::<f64, 8, 8>::zeros();
    mc[(0, 1)] = vx;
    mc[(0, 2)] = 1.0;
    mc[(1, 3)] = 1.0;
    mc[(1, 6)] = -vx;
    mc[(2, 2)] = -(cf + cr) / (m * vx);
    mc[(2, 3)] = -(a * cf - b * cr) / (m * vx) - vx;
    mc[(2, 4)] = cf / m;
    mc[(3, 2)] = -(a * cf - b * cr) / (iz * vx);
    mc[(3, 3)] = -(a * a * cf + b * b * cr) / (iz * vx);
    mc[(3, 4)] = a * cf / iz;
    mc[(4, 5)] = 1.0;
    mc[(2, 7)] = (tyres.ff0 + tyres.fr0) / m;
    mc[(3, 7)] = (a * tyres.ff0 - b * tyres.fr0) / iz;
    let md = (mc * dt).exp();
    Discrete {
        a: md.fixed_view::<NX, NX>(0, 0).into_owned(),
        b: md.fixed_view::<NX, 1>(0, 5).into_owned(),
        e: md.fixed_view::<NX, 1>(0, 6).into_owned(),
        d: md.fixed_view::<NX, 1>(0, 7).into_owned(),
    }
}

/// The condensed prediction over `n` steps.
#[derive(Debug, Clone)]
pub(crate) struct Prediction {
    /// Free response `c_k` = state at step k+1 with zero input, k = 0..n-1.
    pub free: Vec<State>,
    /// Impulse response `G_m = A^m B`, m = 0..n-1.
    pub impulse: Vec<State>,
}

/// The input-to-state map with move blocking: input `b` is held over
/// steps `b * block .. (b + 1) * block`, so `x_{k+1} = c_k + sum_b
/// gamma[k][b] u_b`; `gamma[k][b] = sum_{j in block b, j <= k} G_{k-j}`.
/// Returns `gamma` as `[n][n_blocks]`.
pub(crate) fn blocked_gamma(pred: &Prediction, block: usize) -> Vec<Vec<State>> {
    let n = pred.impulse.len();
    let block = block.max(1);
    let nb = n.div_ceil(block);
    let mut gamma = vec![vec![State::zeros(); nb]; n];
    for (k, row) in gamma.iter_mut().enumerate() {
        for j in 0..=k {
            row[j / block] += pred.impulse[k - j];
        }
    }
    gamma
}

/// Predicts from `x0` with the curvatures `kappa[k]` held over step k.
pub(crate) fn predict(model: &Discrete, x0: &State, kappa: &[f64]) -> Prediction {
    let n = kappa.len();
    let mut free = Vec::with_capacity(n);
    let mut impulse = Vec::with_capacity(n);
    let mut x = *x0;
    let mut g = model.b;
    for &k in kappa {
        x = model.a * x + model.e * k + model.d;
        free.push(x);
        impulse.push(g);
        g = model.a * g;
    }
    Prediction { free, impulse }
}

/// The free response and the blocked input map (`[n][n_blocks]`, as
/// [`blocked_gamma`]) of the time-varying chain `x_{k+1} = A_k x_k + B_k
/// u_k + E_k kappa_k + d_k`, `models[k]` the model of step k.
pub(crate) fn predict_varying(
    models: &[Discrete],
    x0: &State,
    kappa: &[f64],
    block: usize,
) -> (Vec<State>, Vec<Vec<State>>) {
    let n = kappa.len().min(models.len());
    let block = block.max(1);
    let nb = n.div_ceil(block);
    let mut free = Vec::with_capacity(n);
    let mut gamma: Vec<Vec<State>> = Vec::with_capacity(n);
    let mut x = *x0;
    let mut row = vec![State::zeros(); nb];
    for (k, (m, &kap)) in models.iter().zip(kappa).take(n).enumerate() {
        x = m.a * x + m.e * kap + m.d;
        free.push(x);
        for g in row.iter_mut() {
            *g = m.a * *g;
        }
        row[k / block] += m.b;
        gamma.push(row.clone());
    }
    (free, gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_state_matches_the_bicycle_model() {
        // On a constant curve with the steady-state wheel angle, a car on
        // the centreline with the steady-state yaw rate and lateral speed
        // stays put: the lateral offset and heading error stay near zero.
        let car = BicycleParams::default();
        let (vx, k) = (20.0, 1.0 / 50.0);
        let d = discretise(&car, vx, 0.05);
        let delta = car.steady_state_wheel_angle(k, vx);
        // Steady state: r = vx k, v_y from the rear-axle balance.
        let r = vx * k;
        let m = car.mass;
        let fr = m * vx * r * car.cg_to_front / car.wheelbase();
        let alpha_r = fr / car.cornering_rear;
        let vy = car.cg_to_rear * r - alpha_r * vx;
        let x0 = State::from([0.0, -vy / vx, vy, r, delta]);
        let p = predict(&d, &x0, &[k; 40]);
        let last = p.free.last().unwrap();
        assert!((last[1] - x0[1]).abs() < 1e-3, "{last}");
        assert!(last[0].abs() < 0.05, "{last}");
    }

    #[test]
    fn the_varying_chain_at_one_speed_is_the_constant_one() {
        let car = BicycleParams::default();
        let d = discretise(&car, 20.0, 0.075);
        let x0 = State::from([0.5, 0.1, 0.2, 0.05, 0.01]);
        let kappa: Vec<f64> = (0..20).map(|k| 0.002 * k as f64).collect();
        let p = predict(&d, &x0, &kappa);
        let g = blocked_gamma(&p, 2);
        let (free, gv) = predict_varying(&[d; 20], &x0, &kappa, 2);
        for k in 0..20 {
            assert!((free[k] - p.free[k]).norm() < 1e-9);
            for b in 0..10 {
                assert!((gv[k][b] - g[k][b]).norm() < 1e-9, "{k} {b}");
            }
        }
    }

    #[test]
    fn the_tangent_at_zero_slip_is_the_linear_tyre() {
        let car = BicycleParams::default();
        let t = TyreLine::at_slip(&car, (0.0, 0.0), (9000.0, 8000.0));
        assert_eq!(t, TyreLine::linear(&car));
        let (a, b) = (
            discretise(&car, 20.0, 0.05),
            discretise_with(&car, &t, 20.0, 0.05),
        );
        assert!((a.a - b.a).norm() < 1e-12 && b.d.norm() < 1e-12);
    }

    #[test]
    fn the_tangent_touches_the_tyre_law() {
        // F = c alpha + f0 equals D tanh(C alpha / D) at the slip, and its
        // slope the law's derivative (central difference).
        let car = BicycleParams::default();
        let law = |c: f64, d: f64, a: f64| d * (c * a / d).tanh();
        let (df, dr) = (9700.0, 8300.0);
        for &(af, ar) in &[(0.02, -0.01), (0.12, 0.09), (-0.3, -0.2)] {
            let t = TyreLine::at_slip(&car, (af, ar), (df, dr));
            let (cf, cr) = (car.cornering_front, car.cornering_rear);
            assert!((t.cf * af + t.ff0 - law(cf, df, af)).abs() < 1e-6);
            assert!((t.cr * ar + t.fr0 - law(cr, dr, ar)).abs() < 1e-6);
            let h = 1e-6;
            let slope = (law(cf, df, af + h) - law(cf, df, af - h)) / (2.0 * h);
            assert!((t.cf - slope).abs() < 1e-3 * cf, "{} vs {slope}", t.cf);
        }
        // A saturated tyre: little slope left, the force in the offset.
        let t = TyreLine::at_slip(&car, (0.3, 0.0), (df, dr));
        assert!(t.cf < 0.01 * car.cornering_front && t.ff0 > 0.95 * df);
    }

    #[test]
    fn a_force_offset_pushes_the_car_sideways() {
        // A left force at both axles in proportion to their distance to
        // the CG (no yaw moment): the car drifts left, does not yaw.
        let car = BicycleParams::default();
        let (a, b) = (car.cg_to_front, car.cg_to_rear);
        let t = TyreLine {
            ff0: 1000.0 * b,
            fr0: 1000.0 * a,
            ..TyreLine::linear(&car)
        };
        let d = discretise_with(&car, &t, 20.0, 0.05);
        assert!(d.d[2] > 0.0 && d.d[0] > 0.0, "{}", d.d);
        assert!(d.d[3].abs() < 0.05 * d.d[2], "{}", d.d);
    }

    #[test]
    fn input_integrates_into_the_wheel_angle() {
        let car = BicycleParams::default();
        let d = discretise(&car, 10.0, 0.05);
        assert!((d.b[DELTA] - 0.05).abs() < 1e-12);
        assert!((d.a[(DELTA, DELTA)] - 1.0).abs() < 1e-12);
        assert!(
            d.e[E] < 0.0,
            "a left curve moves the centreline left of the car"
        );
    }
}
