//! The dynamic bicycle model: both wheels of an axle lumped into one, the
//! front one steered. From the body-frame velocity, the wheel angle,
//! throttle and brake it computes the body-frame force at the CG and the
//! yaw moment. Static axle loads (no load transfer). Rear-wheel drive with
//! a force limit and a power limit; brakes on both axles; drag along the
//! velocity; rolling resistance. Grip is `tire_friction * surface
//! friction`.

use super::params::{CarParams, GRAVITY};
use super::tire::{lateral_force, slip_angle};

/// The car's velocity in its own frame (x forward, y left).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyVelocity {
    /// Forward speed, m/s.
    pub u: f64,
    /// Lateral speed, m/s (+ left).
    pub v: f64,
    /// Yaw rate, rad/s (+ counter-clockwise).
    pub r: f64,
}

/// What the driver does to the car at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Front wheel angle, rad (+ left).
    pub wheel_angle: f64,
    /// Throttle, 0..1.
    pub throttle: f64,
    /// Brake, 0..1.
    pub brake: f64,
}

/// The model's output, in the car frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyForces {
    /// Force along the car's axis at the CG, N.
    pub fx: f64,
    /// Force to the car's left at the CG, N.
    pub fy: f64,
    /// Yaw moment about the CG, N m (+ counter-clockwise).
    pub mz: f64,
    /// Front and rear slip angles, rad (for logs and tests).
    pub slip: [f64; 2],
}

/// The forces on the car for velocity `vel`, `controls` and surface
/// friction `surface_mu` (the track's; the tire's is in `p`).
pub fn forces(p: &CarParams, vel: BodyVelocity, controls: Controls, surface_mu: f64) -> BodyForces {
    let mu = p.tire_friction * surface_mu;
    let (fz_f, fz_r) = p.axle_loads();
    let (grip_f, grip_r) = (mu * fz_f, mu * fz_r);
    let (a, b) = (p.cg_to_front, p.cg_to_rear);
    let (sd, cd) = controls.wheel_angle.sin_cos();

    // Axle velocities in the wheel frames.
    let vy_f = vel.v + a * vel.r;
    let lon_f = vel.u * cd + vy_f * sd;
    let lat_f = -vel.u * sd + vy_f * cd;
    let lon_r = vel.u;
    let lat_r = vel.v - b * vel.r;

    // Longitudinal forces: brakes and rolling resistance oppose the wheel's
    // rolling speed and fade to zero below `low_speed` (no chatter at
    // rest); the drive pushes the rear wheels forward.
    let fade = |v: f64| (v / p.low_speed).clamp(-1.0, 1.0);
    let brake = controls.brake * p.max_brake_force;
    let roll = p.rolling_resistance * GRAVITY;
    let drive = controls.throttle
        * p.max_drive_force
            .min(p.max_drive_power / vel.u.abs().max(p.low_speed));
    let fx_f = (-(brake * p.brake_front_share + roll * p.mass * b / p.wheelbase()) * fade(lon_f))
        .clamp(-grip_f, grip_f);
    let fx_r = (drive
        - (brake * (1.0 - p.brake_front_share) + roll * p.mass * a / p.wheelbase()) * fade(lon_r))
    .clamp(-grip_r, grip_r);

    let alpha_f = slip_angle(lon_f, lat_f, p.low_speed);
    let alpha_r = slip_angle(lon_r, lat_r, p.low_speed);
    let fy_f = lateral_force(alpha_f, p.cornering_front, grip_f, fx_f);
    let fy_r = lateral_force(alpha_r, p.cornering_rear, grip_r, fx_r);

    // Front forces into the body frame; drag along the CG velocity.
    let ff_x = fx_f * cd - fy_f * sd;
    let ff_y = fx_f * sd + fy_f * cd;
    let speed = vel.u.hypot(vel.v);
    let k = p.drag_factor() * speed;
    BodyForces {
        fx: ff_x + fx_r - k * vel.u,
        fy: ff_y + fy_r - k * vel.v,
        mz: a * ff_y - b * fy_r,
        slip: [alpha_f, alpha_r],
    }
}

/// Steady-state turning radius of the linear bicycle model at forward
/// speed `speed` (m/s) and wheel angle `wheel_angle` (rad), m (signed like
/// the angle): `R = (L + K u^2) / delta` with the understeer gradient
/// `K = m_f / C_f - m_r / C_r` (rad per m/s^2), `m_f = m b / L` and
/// `m_r = m a / L`. Valid at small slip angles.
pub fn steady_state_radius(p: &CarParams, speed: f64, wheel_angle: f64) -> f64 {
    let l = p.wheelbase();
    let m_f = p.mass * p.cg_to_rear / l;
    let m_r = p.mass * p.cg_to_front / l;
    let k = m_f / p.cornering_front - m_r / p.cornering_rear;
    (l + k * speed * speed) / wheel_angle
}
