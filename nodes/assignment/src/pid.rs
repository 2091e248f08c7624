//! The PID lab: a student's gains, in the ROS controller YAML the paper's project uses, judged
//! on the step response of each joint of the simulated arm against a specification
//! (`overshoot=5%,settling=0.5s,error=0.01`): each figure met, or missed by how much.
//!
//! The figures are the controller manager's own `P/<controller>/step_response`
//! (`braco_control::step_response`: 10–90 % rise time, overshoot in % of the step, 2 %
//! settling band, steady-state error; Ogata, *Modern Control Engineering*, §5-3). Here are
//! only the specification, the judgement and the report; `braco grade pid` runs the arm.

use serde::Serialize;

use braco_msgs::StepResponse;

/// What the student's gains must achieve; a figure not given is not judged.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Spec {
    /// %, of the step: the largest overshoot allowed.
    pub overshoot: Option<f64>,
    /// s: the longest 2 % settling time allowed.
    pub settling: Option<f64>,
    /// rad or m: the largest steady-state error allowed.
    pub error: Option<f64>,
    /// s: the longest 10–90 % rise time allowed.
    pub rise: Option<f64>,
}

/// A specification that does not parse, naming the item.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--spec `{item}`: {why}; the form is overshoot=5%,settling=0.5s,error=0.01,rise=0.2s (any of them, each once)")]
pub struct SpecError {
    /// The item as written.
    pub item: String,
    /// What is wrong with it.
    pub why: String,
}

impl std::str::FromStr for Spec {
    type Err = SpecError;

    fn from_str(text: &str) -> Result<Spec, SpecError> {
        let mut spec = Spec::default();
        for item in text.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let fail = |why: &str| SpecError { item: item.to_string(), why: why.to_string() };
            let (name, value) = item.split_once('=').ok_or_else(|| fail("no `=`"))?;
            let (slot, unit) = match name.trim() {
                "overshoot" => (&mut spec.overshoot, "%"),
                "settling" => (&mut spec.settling, "s"),
                "rise" => (&mut spec.rise, "s"),
                "error" => (&mut spec.error, ""),
                other => return Err(fail(&format!("`{other}` is not a figure braco measures (overshoot, settling, rise, error)"))),
            };
            let value = value.trim();
            let number = if unit.is_empty() { value } else { value.strip_suffix(unit).unwrap_or(value) };
            let v: f64 = number.trim().parse().map_err(|_| {
                fail(&format!("`{value}` is not a number{}", if unit.is_empty() { String::new() } else { format!(" of {unit}") }))
            })?;
            if !(v.is_finite() && v >= 0.0) {
                return Err(fail("a limit is a number of at least 0"));
            }
            if slot.replace(v).is_some() {
                return Err(fail("given twice"));
            }
        }
        if spec == Spec::default() {
            return Err(SpecError { item: text.to_string(), why: "no figure given".into() });
        }
        Ok(spec)
    }
}

/// One figure of one joint against its limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// `overshoot`, `settling`, `rise` or `error`.
    pub figure: &'static str,
    /// What was measured (NaN: never reached, as a rise that never got to 90 %).
    pub measured: f64,
    /// The limit.
    pub limit: f64,
    /// The unit of both: `%`, `s`, `rad` or `m`.
    pub unit: &'static str,
    /// Whether it is within the limit.
    pub met: bool,
    /// In words: "12.3 % against at most 5 %: 7.3 % over".
    pub verdict: String,
}

/// One joint's step and how it answered.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointStep {
    /// The position controller commanded.
    pub controller: String,
    /// Its joint.
    pub joint: String,
    /// The controller manager's figures.
    pub response: StepResponse,
    /// Each figure of the specification.
    pub checks: Vec<Check>,
}

/// The lab's report: every joint's step, each figure met or missed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PidReport {
    /// The robot.
    pub robot: String,
    /// The gains file.
    pub gains: String,
    /// The specification.
    pub spec: Spec,
    /// Every joint with a position controller, in the file's order.
    pub joints: Vec<JointStep>,
    /// s of wall-clock time the grading took (the arm runs faster than real time).
    pub grader_time: f64,
}

impl PidReport {
    /// %, of the figures met over every joint.
    pub fn score(&self) -> f64 {
        let checks: Vec<&Check> = self.joints.iter().flat_map(|j| &j.checks).collect();
        if checks.is_empty() {
            return 0.0;
        }
        100.0 * checks.iter().filter(|c| c.met).count() as f64 / checks.len() as f64
    }

    /// Whether every figure of every joint is met.
    pub fn passed(&self) -> bool {
        !self.joints.is_empty() && self.joints.iter().all(|j| j.checks.iter().all(|c| c.met))
    }

    /// The report as a table: a line per joint and figure.
    pub fn table(&self) -> String {
        let mut s = format!("braco grade pid: {} on {}\n", self.gains, self.robot);
        for j in &self.joints {
            let r = &j.response;
            s.push_str(&format!(
                "  {} ({}): a step of {:+.3} from {:.3}{}\n",
                j.controller,
                j.joint,
                r.to - r.from,
                r.from,
                if r.settled { "" } else { ", never settled" }
            ));
            for c in &j.checks {
                s.push_str(&format!("    {} {:<10} {}\n", if c.met { "ok  " } else { "MISS" }, c.figure, c.verdict));
            }
        }
        s.push_str(&format!("score: {:.0} % of the figures met ({:.1} s)\n", self.score(), self.grader_time));
        s
    }
}

/// Judges one step response against the specification; `unit` is the joint's (`rad`, `m`).
pub fn judge(spec: &Spec, response: &StepResponse, unit: &'static str) -> Vec<Check> {
    let mut out = Vec::new();
    let mut check = |figure: &'static str, measured: f64, limit: Option<f64>, unit: &'static str, missing: &str| {
        let Some(limit) = limit else { return };
        let met = measured.is_finite() && measured <= limit;
        let verdict = if !measured.is_finite() {
            format!("{missing}, against at most {limit} {unit}")
        } else if met {
            format!("{measured:.4} {unit}, within at most {limit} {unit}")
        } else {
            format!("{measured:.4} {unit} against at most {limit} {unit}: {:.4} {unit} over", measured - limit)
        };
        out.push(Check { figure, measured, limit, unit, met, verdict });
    };
    check("overshoot", response.overshoot, spec.overshoot, "%", "not measured");
    let settling = if response.settled { response.settling_time } else { f64::NAN };
    check("settling", settling, spec.settling, "s", "never settled within the 2 % band");
    check("rise", response.rise_time, spec.rise, "s", "never rose to 90 % of the step");
    check("error", response.steady_state_error.abs(), spec.error, unit, "not measured");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn response(overshoot: f64, settling: f64, error: f64, settled: bool) -> StepResponse {
        StepResponse {
            stamp: 1.0,
            controller: "joint1_position_controller".into(),
            joint: "base_to_00".into(),
            from: 0.0,
            to: 0.5,
            rise_time: 0.1,
            overshoot,
            settling_time: settling,
            band: 0.01,
            steady_state_error: error,
            settled,
        }
    }

    #[test]
    fn a_spec_reads_its_units_and_names_what_is_wrong() {
        let s: Spec = "overshoot=5%, settling=0.5s,error=0.01".parse().unwrap();
        assert_eq!(s, Spec { overshoot: Some(5.0), settling: Some(0.5), error: Some(0.01), rise: None });
        let e = "overshoot=5%,settle=1s".parse::<Spec>().unwrap_err();
        assert_eq!(e.item, "settle=1s");
        assert!(e.to_string().contains("not a figure braco measures"), "{e}");
        assert!("overshoot=five%".parse::<Spec>().unwrap_err().why.contains("not a number of %"));
        assert!("error=0.1,error=0.2".parse::<Spec>().unwrap_err().why.contains("twice"));
        assert!("".parse::<Spec>().is_err());
    }

    #[test]
    fn each_figure_is_met_or_missed_by_how_much() {
        let spec: Spec = "overshoot=5%,settling=0.5s,error=0.01".parse().unwrap();
        let good = judge(&spec, &response(2.0, 0.3, -0.004, true), "rad");
        assert!(good.iter().all(|c| c.met), "{good:?}");
        let bad = judge(&spec, &response(12.5, 0.9, 0.03, true), "rad");
        assert!(bad.iter().all(|c| !c.met));
        assert_eq!(bad[0].verdict, "12.5000 % against at most 5 %: 7.5000 % over");
        assert!(bad[2].verdict.contains("0.0200 rad over"), "{}", bad[2].verdict);
        let never = judge(&spec, &response(0.0, 3.0, 0.2, false), "rad");
        assert!(!never[1].met && never[1].verdict.starts_with("never settled"), "{:?}", never[1]);
    }
}
