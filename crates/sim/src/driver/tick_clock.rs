//! The time step a controller's integrator takes at a tick, from the
//! observation's time and the last tick's: shared by the speed controller
//! and the PID's lateral integrator.

/// Ticks further apart than this, s, are not integrated over (a pause, a
/// jump): the step counts as 0.
const MAX_STEP_S: f64 = 1.0;

/// The time since the last tick, s, and records `now` as the last tick's
/// time. 0 on the first tick and after a gap of [`MAX_STEP_S`] or more;
/// when time went back (the world was reset) 0 and `integral` is cleared.
pub(crate) fn tick_dt(last_time: &mut Option<f64>, integral: &mut f64, now: f64) -> f64 {
    let dt = match *last_time {
        Some(t) if now > t && now - t < MAX_STEP_S => now - t,
        Some(t) if now < t => {
            *integral = 0.0;
            0.0
        }
        _ => 0.0,
    };
    *last_time = Some(now);
    dt
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_back_in_time_clears_the_integral_and_a_gap_integrates_nothing() {
        let (mut last, mut integral) = (None, 5.0);
        assert_eq!(tick_dt(&mut last, &mut integral, 1.0), 0.0);
        assert_eq!(tick_dt(&mut last, &mut integral, 1.5), 0.5);
        assert_eq!(tick_dt(&mut last, &mut integral, 3.0), 0.0);
        assert_eq!(integral, 5.0);
        assert_eq!(tick_dt(&mut last, &mut integral, 0.0), 0.0);
        assert_eq!(integral, 0.0);
        assert_eq!(last, Some(0.0));
    }
}
