//! control_toolbox's `Pid` (ROS 1, noetic): the same gains, clamps and order of operations.
//!
//! `command = p·e + i_term + d·ė`, with `ė` the finite difference of the error over `dt`.
//! The integral: `i_error += dt·e`; with `antiwindup`, `i_error` is clamped so that
//! `i·i_error` stays in `[i_clamp_min, i_clamp_max]`; without it, `i_term` itself is clamped
//! there. As in ROS, the clamps default to 0, so **without `i_clamp` the integral does
//! nothing** (the paper's YAML has none: its `i: 0.01` has no effect).

use serde::{Deserialize, Serialize};

/// PID gains as the ROS controller YAML gives them (`pid: {p, i, d, i_clamp, …}`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Proportional gain, N·m/rad (N/m; or N·m·s/rad for velocity control).
    #[serde(default)]
    pub p: f64,
    /// Integral gain, N·m/(rad·s).
    #[serde(default)]
    pub i: f64,
    /// Derivative gain, N·m·s/rad.
    #[serde(default)]
    pub d: f64,
    /// Sets both clamps to ±`i_clamp` (N·m), as control_toolbox does.
    #[serde(default)]
    pub i_clamp: Option<f64>,
    /// Upper integral clamp, N·m.
    #[serde(default)]
    pub i_clamp_max: Option<f64>,
    /// Lower integral clamp, N·m.
    #[serde(default)]
    pub i_clamp_min: Option<f64>,
    /// Clamp the integral error instead of the integral term.
    #[serde(default)]
    pub antiwindup: bool,
}

impl Gains {
    /// `(i_clamp_min, i_clamp_max)` as control_toolbox resolves them.
    pub fn clamps(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (0.0, 0.0);
        if let Some(c) = self.i_clamp {
            (lo, hi) = (-c.abs(), c.abs());
        }
        if let Some(c) = self.i_clamp_max {
            hi = c;
        }
        if let Some(c) = self.i_clamp_min {
            lo = c;
        }
        (lo, hi)
    }
}

/// The PID state. Time comes in as `dt`: nothing here reads a clock.
#[derive(Debug, Clone, Default)]
pub struct Pid {
    /// The gains in use.
    pub gains: Gains,
    p_error_last: f64,
    i_error: f64,
    /// The last command's parts, for `JointControllerState`.
    pub last: Terms,
}

/// The parts of the last command.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Terms {
    /// p·e.
    pub p: f64,
    /// The integral term.
    pub i: f64,
    /// d·ė.
    pub d: f64,
    /// The error.
    pub error: f64,
    /// ė.
    pub error_dot: f64,
}

impl Pid {
    /// A PID with these gains and no history.
    pub fn new(gains: Gains) -> Self {
        Pid { gains, ..Default::default() }
    }

    /// Clears the integral and the previous error (control_toolbox `reset()`).
    pub fn reset(&mut self) {
        self.p_error_last = 0.0;
        self.i_error = 0.0;
        self.last = Terms::default();
    }

    /// The command for `error` after `dt` seconds (control_toolbox
    /// `computeCommand(error, dt)`). Returns 0 when `dt ≤ 0` or a value is not finite.
    ///
    /// ```
    /// use braco_control::pid::{Gains, Pid};
    /// // The paper's layout: `pid: {p: 100.0, i: 0.01, d: 10.0, i_clamp: 1.0}`.
    /// let mut pid = Pid::new(Gains { p: 100.0, i: 0.01, d: 10.0, i_clamp: Some(1.0), ..Default::default() });
    /// let dt = 0.001; // s, one step at 1 kHz
    /// let first = pid.update(0.1, dt); // 0.1 rad short of the set point
    /// // p·e + i·e·dt + d·(e − 0)/dt: the derivative kicks on the first step.
    /// assert!((first - (100.0 * 0.1 + 0.01 * 0.1 * dt + 10.0 * 0.1 / dt)).abs() < 1e-9);
    /// let next = pid.update(0.1, dt); // the same error: no derivative now
    /// assert!((next - (100.0 * 0.1 + 0.01 * 0.2 * dt)).abs() < 1e-9);
    /// assert_eq!(pid.update(0.1, 0.0), 0.0, "no time, no command");
    /// ```
    pub fn update(&mut self, error: f64, dt: f64) -> f64 {
        if dt <= 0.0 || !dt.is_finite() || !error.is_finite() {
            return 0.0;
        }
        let error_dot = (error - self.p_error_last) / dt;
        self.update_with_rate(error, error_dot, dt)
    }

    /// The command when the error's rate is known (control_toolbox `computeCommand(error,
    /// error_dot, dt)`), as when a velocity is commanded too.
    pub fn update_with_rate(&mut self, error: f64, error_dot: f64, dt: f64) -> f64 {
        if dt.is_nan() || dt <= 0.0 || !error.is_finite() || !error_dot.is_finite() {
            return 0.0;
        }
        let g = self.gains;
        let (lo, hi) = g.clamps();
        self.p_error_last = error;
        let p_term = g.p * error;
        self.i_error += dt * error;
        if g.antiwindup && g.i != 0.0 {
            self.i_error = self.i_error.clamp(lo.min(hi) / g.i.abs(), hi.max(lo) / g.i.abs());
        }
        let mut i_term = g.i * self.i_error;
        if !g.antiwindup {
            i_term = i_term.clamp(lo.min(hi), hi.max(lo));
        }
        let d_term = g.d * error_dot;
        self.last = Terms { p: p_term, i: i_term, d: d_term, error, error_dot };
        p_term + i_term + d_term
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proportional_and_derivative_by_finite_difference() {
        let mut pid = Pid::new(Gains { p: 100.0, d: 10.0, ..Default::default() });
        assert_eq!(pid.update(0.5, 0.001), 100.0 * 0.5 + 10.0 * 0.5 / 0.001);
        assert_eq!(pid.update(0.5, 0.001), 50.0); // no change of error: no derivative
    }

    #[test]
    fn without_i_clamp_the_integral_does_nothing_as_in_ros() {
        let mut pid = Pid::new(Gains { p: 0.0, i: 0.01, ..Default::default() });
        for _ in 0..1000 {
            pid.update(1.0, 0.01);
        }
        assert_eq!(pid.last.i, 0.0);
    }

    #[test]
    fn the_integral_term_is_clamped_without_antiwindup() {
        let mut pid = Pid::new(Gains { i: 10.0, i_clamp: Some(5.0), ..Default::default() });
        for _ in 0..100 {
            pid.update(1.0, 0.1);
        }
        assert_eq!(pid.last.i, 5.0);
        // The error kept growing underneath: it takes as long to unwind.
        let mut steps = 0;
        while pid.update(-1.0, 0.1) > -5.0 && steps < 1000 {
            steps += 1;
        }
        assert!(steps > 50, "unwound in {steps} steps: the integral error was not kept");
    }

    #[test]
    fn antiwindup_clamps_the_integral_error_itself() {
        let mut pid = Pid::new(Gains { i: 10.0, i_clamp: Some(5.0), antiwindup: true, ..Default::default() });
        for _ in 0..100 {
            pid.update(1.0, 0.1);
        }
        assert_eq!(pid.last.i, 5.0);
        // One step of negative error already comes off the clamp.
        pid.update(-1.0, 0.1);
        assert!((pid.last.i - 4.0).abs() < 1e-12, "{}", pid.last.i);
    }

    #[test]
    fn zero_or_negative_dt_and_nan_give_no_command() {
        let mut pid = Pid::new(Gains { p: 1.0, ..Default::default() });
        assert_eq!(pid.update(1.0, 0.0), 0.0);
        assert_eq!(pid.update(1.0, -0.1), 0.0);
        assert_eq!(pid.update(f64::NAN, 0.1), 0.0);
    }
}
