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
/// Index of the wheel angle in the state.
pub(crate) const DELTA: usize = 4;

/// A state vector.
pub(crate) type State = SVector<f64, NX>;

/// The discrete model at one speed and step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Discrete {
    /// State transition.
    pub a: SMatrix<f64, NX, NX>,
    /// Input column.
    pub b: State,
    /// Curvature column.
    pub e: State,
}

/// Discretises the model at speed `vx` (m/s, positive) and step `dt` (s).
pub(crate) fn discretise(car: &BicycleParams, vx: f64, dt: f64) -> Discrete {
    let (m, iz) = (car.mass, car.yaw_inertia);
    let (a, b) = (car.cg_to_front, car.cg_to_rear);
    let (cf, cr) = (car.cornering_front, car.cornering_rear);
    // Augmented [x; u; kappa] so that one exponential gives A, B and E.
    let mut mc = SMatrix::<f64, 7, 7>::zeros();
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
    let md = (mc * dt).exp();
    Discrete {
        a: md.fixed_view::<NX, NX>(0, 0).into_owned(),
        b: md.fixed_view::<NX, 1>(0, 5).into_owned(),
        e: md.fixed_view::<NX, 1>(0, 6).into_owned(),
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
        x = model.a * x + model.e * k;
        free.push(x);
        impulse.push(g);
        g = model.a * g;
    }
    Prediction { free, impulse }
}

/// The free response and the blocked input map (`[n][n_blocks]`, as
/// [`blocked_gamma`]) of the time-varying chain `x_{k+1} = A_k x_k + B_k
/// u_k + E_k kappa_k`, `models[k]` the model of step k.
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
        x = m.a * x + m.e * kap;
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
