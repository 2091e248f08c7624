//! Step-response figures of a position controller: rise time, overshoot, settling time and
//! steady-state error, the quantities of a PID lab (Ogata, *Modern Control Engineering*,
//! §5-3: 10–90 % rise time, 2 % settling band).

use braco_msgs::StepResponse;

/// s the joint must stay inside the band to count as settled.
const HOLD: f64 = 0.5;
/// s after which a response is reported even if it never settled.
const WINDOW: f64 = 10.0;

/// Records one step, sample by sample. Time comes in with each sample.
#[derive(Debug, Clone)]
pub struct StepRecorder {
    controller: String,
    joint: String,
    t0: f64,
    from: f64,
    to: f64,
    band: f64,
    samples: Vec<(f64, f64)>,
}

impl StepRecorder {
    /// Starts recording a step from `from` to `to` at `t0`; `None` for a step of zero size.
    pub fn new(controller: &str, joint: &str, t0: f64, from: f64, to: f64) -> Option<Self> {
        let step = to - from;
        (step.abs() > 1e-9).then(|| StepRecorder {
            controller: controller.into(),
            joint: joint.into(),
            t0,
            from,
            to,
            band: (0.02 * step.abs()).max(1e-3),
            samples: Vec::new(),
        })
    }

    /// Adds a sample; returns the report once the joint has settled or the window ran out.
    pub fn push(&mut self, t: f64, q: f64) -> Option<StepResponse> {
        self.samples.push((t, q));
        let inside_since = self.samples.iter().rev().take_while(|(_, q)| (q - self.to).abs() <= self.band).last().map(|(t, _)| *t);
        let settled = inside_since.is_some_and(|since| t - since >= HOLD);
        (settled || t - self.t0 >= WINDOW).then(|| self.report(settled))
    }

    /// The figures so far; `settled` says whether the joint settled.
    pub fn report(&self, settled: bool) -> StepResponse {
        let step = self.to - self.from;
        let y = |q: f64| (q - self.from) / step;
        let first = |level: f64| self.samples.iter().find(|(_, q)| y(*q) >= level).map(|(t, _)| *t);
        let rise_time = match (first(0.1), first(0.9)) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        };
        let peak = self.samples.iter().map(|(_, q)| y(*q)).fold(f64::NEG_INFINITY, f64::max);
        let last_outside = self.samples.iter().rposition(|(_, q)| (q - self.to).abs() > self.band);
        let settling_time = match last_outside {
            None => self.samples.first().map_or(f64::NAN, |(t, _)| t - self.t0),
            Some(i) => self.samples.get(i + 1).map_or(f64::NAN, |(t, _)| t - self.t0),
        };
        StepResponse {
            stamp: self.t0,
            controller: self.controller.clone(),
            joint: self.joint.clone(),
            from: self.from,
            to: self.to,
            rise_time,
            overshoot: (peak - 1.0).max(0.0) * 100.0,
            settling_time,
            band: self.band,
            steady_state_error: self.samples.last().map_or(step, |(_, q)| self.to - q),
            settled,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_order_response_gives_the_textbook_figures() {
        // y = 1 - e^{-ζωt}(cos ωd t + ζ/√(1-ζ²) sin ωd t), ζ = 0.5, ωn = 10 rad/s:
        // overshoot e^{-πζ/√(1-ζ²)} = 16.3 %, 2 % settling ≈ 4/(ζωn) = 0.8 s.
        let (z, wn) = (0.5f64, 10.0f64);
        let wd = wn * (1.0 - z * z).sqrt();
        let mut r = StepRecorder::new("c", "j", 0.0, 0.0, 1.0).unwrap();
        let mut report = None;
        for k in 1..=5000 {
            let t = k as f64 * 1e-3;
            let y = 1.0 - (-z * wn * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
            if let Some(rep) = r.push(t, y) {
                report = Some(rep);
                break;
            }
        }
        let rep = report.unwrap();
        assert!(rep.settled);
        assert!((rep.overshoot - 16.3).abs() < 0.1, "{}", rep.overshoot);
        assert!((rep.settling_time - 0.8).abs() < 0.1, "{}", rep.settling_time);
        assert!((rep.rise_time - 0.164).abs() < 0.01, "{}", rep.rise_time);
    }

    #[test]
    fn no_report_for_a_step_of_zero() {
        assert!(StepRecorder::new("c", "j", 0.0, 0.3, 0.3).is_none());
    }
}
