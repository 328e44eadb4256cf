//! The tire law of one axle: slip angle from the axle's velocity in the
//! wheel frame, and a lateral force that grows linearly with slip and
//! saturates at what the friction circle leaves after the longitudinal
//! force.
//!
//! Law: `Fy = D * tanh(C * alpha / D)` with `D = sqrt((mu Fz)^2 - Fx^2)`
//! (Fx already clamped to `mu Fz`). At small slip `Fy = C * alpha` (the
//! linear bicycle model); at large slip `|Fy| -> D`, so the resultant
//! `sqrt(Fx^2 + Fy^2)` never exceeds `mu Fz` (a friction circle with
//! longitudinal priority). It is a smooth stand-in for the Fiala brush
//! model without its post-peak drop, which keeps the model free of
//! unstable branches at a 2 ms explicit step.

/// Slip angle of a tire, rad, in (-pi/2, pi/2): positive when the tire
/// slides to its right, so that a positive slip angle gives a force to the
/// left. `v_lon` and `v_lat` are the velocity of the axle in the wheel
/// frame (m/s, lateral positive left); `low_speed` (m/s) bounds the
/// longitudinal speed from below so that the angle stays finite and smooth
/// at standstill and when reversing.
pub fn slip_angle(v_lon: f64, v_lat: f64, low_speed: f64) -> f64 {
    (-v_lat / v_lon.abs().max(low_speed)).atan()
}

/// Lateral force of an axle, N (positive left in the wheel frame), for a
/// slip angle `alpha` (rad), cornering stiffness `stiffness` (N/rad), the
/// friction limit `grip = mu * Fz` (N) and the longitudinal force `fx`
/// (N, already within `grip`) that uses part of it.
pub fn lateral_force(alpha: f64, stiffness: f64, grip: f64, fx: f64) -> f64 {
    let left = (grip * grip - fx * fx).max(0.0).sqrt();
    if left <= 1e-9 {
        return 0.0;
    }
    left * (stiffness * alpha / left).tanh()
}
