//! A grading run's report: the table by category, the score, JUnit XML and JSON.

use std::collections::BTreeMap;

/// `write!` into a `String`, which cannot fail.
macro_rules! out {
    ($s:ident, $($arg:tt)*) => {
        $s.push_str(&format!($($arg)*))
    };
}

/// `writeln!` into a `String`, which cannot fail.
macro_rules! outln {
    ($s:ident, $($arg:tt)*) => {{
        out!($s, $($arg)*);
        $s.push('\n');
    }};
}

use serde::Serialize;

use crate::{
    cases::{Case, Category},
    judge::{Finding, Problem},
    Kind,
};

/// One case's verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Graded {
    #[serde(flatten)]
    pub case: Case,
    pub passed: bool,
    pub findings: Vec<Finding>,
    /// s of wall-clock time from the goal to its result (or the timeout).
    pub time: f64,
    /// s of the grader's own work on the case (judging the answer, with braco's own
    /// kinematics or plan beside it), apart from waiting for the node and the arm.
    pub grader_time: f64,
    /// Figures of the answer beside braco's (the planning assignment: `path_length`,
    /// `planning_time`, `braco_path_length`, `braco_planning_time`); rad, m, s.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub measures: Vec<(String, f64)>,
}

/// A whole run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub kind: Kind,
    pub robot: String,
    pub namespace: String,
    pub seed: u64,
    /// %, the passing score.
    pub passing: f64,
    pub cases: Vec<Graded>,
    /// s of wall-clock time for the run.
    pub time: f64,
}

impl Report {
    /// %, cases passed.
    pub fn score(&self) -> f64 {
        if self.cases.is_empty() {
            return 0.0;
        }
        100.0 * self.cases.iter().filter(|c| c.passed).count() as f64 / self.cases.len() as f64
    }

    pub fn passed(&self) -> bool {
        self.score() + 1e-9 >= self.passing
    }

    /// The cases by category, in the report's order.
    pub fn by_category(&self) -> BTreeMap<Category, Vec<&Graded>> {
        let mut by: BTreeMap<Category, Vec<&Graded>> = BTreeMap::new();
        for c in &self.cases {
            by.entry(c.case.category).or_default().push(c);
        }
        by
    }

    /// The table by category, then each failed case, then the score.
    pub fn table(&self) -> String {
        let mut s = String::new();
        outln!(
            s,
            "braco grade {}: {} at {}, {} cases (seed {})",
            self.kind.as_str(),
            self.robot,
            self.namespace,
            self.cases.len(),
            self.seed
        );
        outln!(s, "  {:<14} {:>5} {:>6}  what went wrong", "category", "cases", "passed");
        let by = self.by_category();
        for (category, cs) in &by {
            let passed = cs.iter().filter(|c| c.passed).count();
            let mut problems: BTreeMap<Problem, usize> = BTreeMap::new();
            for c in cs {
                for f in &c.findings {
                    *problems.entry(f.problem).or_insert(0) += 1;
                }
            }
            let what: Vec<String> = problems.iter().map(|(p, n)| format!("{} ({n})", p.label())).collect();
            outln!(s, "  {:<14} {:>5} {:>6}  {}", category.as_str(), cs.len(), passed, what.join(", "));
        }
        let failed: Vec<&Graded> = self.cases.iter().filter(|c| !c.passed).collect();
        if !failed.is_empty() {
            outln!(s, "\nfailed cases:");
            for c in failed {
                outln!(s, "  {} ({}): {}", c.case.id, c.case.description, goal_words(&c.case));
                for f in &c.findings {
                    outln!(s, "    - {}: {}", f.problem.label(), f.text);
                }
            }
        }
        let n = self.cases.iter().filter(|c| c.passed).count();
        let verdict = if self.passed() { "pass" } else { "below the passing score" };
        outln!(
            s,
            "\nscore {:.0} % ({n} of {} cases) in {:.1} s; passing is {:.0} %: {verdict}",
            self.score(),
            self.cases.len(),
            self.time,
            self.passing
        );
        s
    }

    /// JUnit XML, one test suite per category (what classroom autograders read).
    pub fn junit(&self) -> String {
        let by = self.by_category();
        let failures = self.cases.iter().filter(|c| !c.passed).count();
        let kind = self.kind.as_str();
        let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        outln!(
            s,
            "<testsuites name=\"braco grade {kind} {}\" tests=\"{}\" failures=\"{failures}\" time=\"{:.3}\">",
            xml(&self.namespace),
            self.cases.len(),
            self.time
        );
        for (category, cs) in by {
            let f = cs.iter().filter(|c| !c.passed).count();
            let t: f64 = cs.iter().map(|c| c.time).sum();
            outln!(s, "  <testsuite name=\"{kind}.{}\" tests=\"{}\" failures=\"{f}\" time=\"{t:.3}\">", category.as_str(), cs.len());
            for c in cs {
                out!(s, "    <testcase classname=\"{kind}.{}\" name=\"{}\" time=\"{:.3}\"", category.as_str(), xml(&c.case.id), c.time);
                if c.passed {
                    s.push_str("/>\n");
                } else {
                    let first = c.findings.first().map(|f| f.problem.label()).unwrap_or("failed");
                    let text: Vec<String> = c.findings.iter().map(|f| format!("{}: {}", f.problem.label(), f.text)).collect();
                    outln!(
                        s,
                        ">\n      <failure message=\"{}\">{}\n{}</failure>\n    </testcase>",
                        xml(first),
                        xml(&format!("{}: {}", c.case.description, goal_words(&c.case))),
                        xml(&text.join("\n"))
                    );
                }
            }
            s.push_str("  </testsuite>\n");
        }
        s.push_str("</testsuites>\n");
        s
    }
}

fn goal_words(c: &Case) -> String {
    let f = |v: &[f64]| v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", ");
    match &c.goal {
        crate::cases::Goal::Joints(q) => format!("joints [{}] rad", f(q)),
        crate::cases::Goal::Position(p) => format!("target ({}) m", f(p)),
        crate::cases::Goal::Jacobian(q) => format!("the Jacobian at [{}] rad", f(q)),
        crate::cases::Goal::Trajectory(g) => {
            let times = if g.times.is_empty() { String::new() } else { format!(" at [{}] s", f(&g.times)) };
            format!("{} through {}{times}", g.profile, g.via.iter().map(|q| format!("[{}]", f(q))).collect::<Vec<_>>().join(", "))
        }
        crate::cases::Goal::Plan { start, goal, .. } => format!("a path from [{}] to [{}] rad", f(start), f(goal)),
        crate::cases::Goal::Line { start, linear, duration } => {
            format!("from [{}] rad, the tip at ({}) m/s for {duration} s", f(start), f(linear))
        }
    }
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
