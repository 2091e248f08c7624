//! What the class learned: every `braco grade … --class DIR` run kept in `DIR/history.jsonl`
//! (one line a run), and `braco grade report DIR`'s page of it (`DIR/report.html`, with its
//! figures drawn as SVG in the page itself, and `DIR/report.csv`): scores by assignment and by
//! student, the pass rate per category, the most common findings, and how each student's score
//! changed from one run to the next.
//!
//! Plain Rust over serde: the grader appends, the report reads. The page needs no script and
//! no file beside it, so it opens from a USB stick or a mail as well as from the teach page.

use std::{
    collections::{BTreeMap, BTreeSet},
    io::Write,
    path::{Path, PathBuf},
};

use serde::{Deserialize, Serialize};

use crate::report::Report;

/// The history's file in a classroom folder.
pub fn history_file(dir: &Path) -> PathBuf {
    dir.join("history.jsonl")
}

/// One `--class` run: which assignment, when, and every student's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// s since the Unix epoch, when the run ended.
    pub time: f64,
    /// The assignment (`fk`, `ik`).
    pub kind: String,
    /// The robot.
    pub robot: String,
    /// Cases per student, and their seed.
    pub cases: usize,
    /// The cases' seed.
    pub seed: u64,
    /// Every student of the roster, in its order.
    pub students: Vec<StudentRun>,
}

/// One student's result in a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudentRun {
    /// The login.
    pub student: String,
    /// %.
    pub score: f64,
    /// Why there is no report (the node was not running, …).
    #[serde(default)]
    pub error: Option<String>,
    /// Per category: cases passed and cases run.
    #[serde(default)]
    pub categories: BTreeMap<String, (usize, usize)>,
    /// Each finding (its words, as the report's table names it) and in how many cases.
    #[serde(default)]
    pub findings: BTreeMap<String, usize>,
}

impl StudentRun {
    /// A student's line from their report, or from why there is none.
    pub fn new(student: &str, report: Result<&Report, &str>) -> StudentRun {
        match report {
            Ok(r) => {
                let categories = r
                    .by_category()
                    .into_iter()
                    .map(|(c, cases)| (c.as_str().to_string(), (cases.iter().filter(|g| g.passed).count(), cases.len())))
                    .collect();
                let mut findings = BTreeMap::new();
                for f in r.cases.iter().flat_map(|c| &c.findings) {
                    *findings.entry(f.problem.label().to_string()).or_insert(0) += 1;
                }
                StudentRun { student: student.into(), score: r.score(), error: None, categories, findings }
            }
            Err(e) => StudentRun::unreported(student, e),
        }
    }

    /// A student with no report, and why.
    fn unreported(student: &str, why: &str) -> StudentRun {
        StudentRun {
            student: student.into(),
            score: 0.0,
            error: Some(why.to_string()),
            categories: BTreeMap::new(),
            findings: BTreeMap::new(),
        }
    }
}

impl StudentRun {
    /// A student's line from their PID lab (`braco grade pid --class`): the score is the
    /// figures met; each figure of the specification is a category (the joints that met it, of
    /// the joints stepped), and each figure missed a finding (`overshoot missed`, in how many
    /// joints).
    pub fn from_pid(student: &str, report: Result<&crate::pid::PidReport, &str>) -> StudentRun {
        let r = match report {
            Ok(r) => r,
            Err(e) => return StudentRun::unreported(student, e),
        };
        let mut categories = BTreeMap::new();
        let mut findings = BTreeMap::new();
        for c in r.joints.iter().flat_map(|j| &j.checks) {
            let (met, of) = categories.entry(c.figure.to_string()).or_insert((0, 0));
            *of += 1;
            if c.met {
                *met += 1;
            } else {
                *findings.entry([c.figure, "missed"].join(" ")).or_insert(0) += 1;
            }
        }
        StudentRun { student: student.into(), score: r.score(), error: None, categories, findings }
    }
}

/// A CSV field, quoted, its quotes doubled (RFC 4180): what every gradebook column of text is.
pub fn csv_field(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// What is wrong with a history file.
#[derive(Debug, thiserror::Error)]
pub enum HistoryError {
    /// It cannot be read or written.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A line that is not a run.
    #[error("{}:{line}: not a run of `braco grade --class` ({why}); remove the line, or the file to start again", file.display())]
    Line {
        /// The file.
        file: PathBuf,
        /// 1-based.
        line: usize,
        /// serde's words.
        why: String,
    },
    /// Nothing graded yet.
    #[error("{} has no run yet: grade the class first (`braco grade fk --class {}`)", file.display(), dir.display())]
    Empty {
        /// The file.
        file: PathBuf,
        /// The classroom folder.
        dir: PathBuf,
    },
}

/// Appends a run to the classroom's history.
pub fn append(dir: &Path, run: &Run) -> Result<PathBuf, HistoryError> {
    let file = history_file(dir);
    let io = |source| HistoryError::Io { file: file.clone(), source };
    let line = serde_json::to_string(run).map_err(|e| io(std::io::Error::other(e)))?;
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&file).map_err(io)?;
    writeln!(f, "{line}").map_err(io)?;
    Ok(file)
}

/// Every run in the classroom's history, oldest first.
pub fn read(dir: &Path) -> Result<Vec<Run>, HistoryError> {
    let file = history_file(dir);
    let text = match std::fs::read_to_string(&file) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(source) => return Err(HistoryError::Io { file, source }),
    };
    let mut runs = Vec::new();
    for (n, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        runs.push(serde_json::from_str(line).map_err(|e| HistoryError::Line { file: file.clone(), line: n + 1, why: e.to_string() })?);
    }
    if runs.is_empty() {
        return Err(HistoryError::Empty { file, dir: dir.to_path_buf() });
    }
    Ok(runs)
}

/// Every run as CSV: a line per run and student.
pub fn csv(runs: &[Run]) -> String {
    let mut s = String::from("run,time,assignment,robot,student,score,cases_passed,cases,findings,error\n");
    let q = csv_field;
    for (n, r) in runs.iter().enumerate() {
        for st in &r.students {
            let (passed, total) = st.categories.values().fold((0, 0), |(p, t), (a, b)| (p + a, t + b));
            let findings: Vec<String> = st.findings.iter().map(|(f, k)| format!("{f}: {k}")).collect();
            s.push_str(&format!(
                "{},{:.0},{},{},{},{:.1},{passed},{total},{},{}\n",
                n + 1,
                r.time,
                r.kind,
                r.robot,
                st.student,
                st.score,
                q(&findings.join("; ")),
                q(st.error.as_deref().unwrap_or(""))
            ));
        }
    }
    s
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A horizontal bar chart: a bar per (label, value in 0..=100), drawn as SVG.
fn bars(title: &str, rows: &[(String, f64)]) -> String {
    let (row_h, label_w, bar_w) = (22.0, 200.0, 320.0);
    let h = row_h * rows.len() as f64 + 30.0;
    let mut s = format!(
        r#"<figure><svg class="chart" role="img" aria-label="{}" width="{}" height="{h}" viewBox="0 0 {} {h}">"#,
        esc(title),
        label_w + bar_w + 60.0,
        label_w + bar_w + 60.0
    );
    for (i, (label, v)) in rows.iter().enumerate() {
        let y = 10.0 + i as f64 * row_h;
        let w = bar_w * v.clamp(0.0, 100.0) / 100.0;
        let colour = if *v >= 80.0 {
            "#3a8d3a"
        } else if *v >= 50.0 {
            "#d09a1c"
        } else {
            "#c0392b"
        };
        s.push_str(&format!(
            r#"<text x="{}" y="{}" text-anchor="end">{}</text><rect x="{label_w}" y="{y}" width="{w:.1}" height="{}" fill="{colour}"><title>{}: {v:.0} %</title></rect><text x="{}" y="{}">{v:.0} %</text>"#,
            label_w - 8.0,
            y + 15.0,
            esc(label),
            row_h - 6.0,
            esc(label),
            label_w + w + 6.0,
            y + 15.0
        ));
    }
    s.push_str(&format!("</svg><figcaption>{}</figcaption></figure>", esc(title)));
    s
}

/// Each student's score over the runs of one assignment, as SVG lines (a polyline a student).
fn progress(title: &str, runs: &[&Run]) -> String {
    let (w, h, pad) = (560.0, 220.0, 44.0);
    let students: BTreeSet<&str> = runs.iter().flat_map(|r| r.students.iter().map(|s| s.student.as_str())).collect();
    let x = |i: usize| pad + (w - 2.0 * pad) * if runs.len() > 1 { i as f64 / (runs.len() - 1) as f64 } else { 0.5 };
    let y = |score: f64| h - pad - (h - 2.0 * pad) * score.clamp(0.0, 100.0) / 100.0;
    let mut s = format!(r#"<figure><svg class="chart progress" role="img" aria-label="{}" width="{w}" height="{h}">"#, esc(title));
    s.push_str(&format!(r##"<line x1="{pad}" y1="{}" x2="{}" y2="{}" stroke="#999"/>"##, y(0.0), w - pad, y(0.0)));
    for v in [0.0, 50.0, 100.0] {
        s.push_str(&format!(r#"<text x="{}" y="{}" text-anchor="end">{v:.0} %</text>"#, pad - 4.0, y(v) + 4.0));
    }
    for (i, _) in runs.iter().enumerate() {
        s.push_str(&format!(r#"<text x="{}" y="{}" text-anchor="middle">run {}</text>"#, x(i), h - 10.0, i + 1));
    }
    for (k, student) in students.iter().enumerate() {
        let points: Vec<String> = runs
            .iter()
            .enumerate()
            .filter_map(|(i, r)| r.students.iter().find(|s| s.student == *student).map(|s| format!("{:.1},{:.1}", x(i), y(s.score))))
            .collect();
        let hue = (k * 137) % 360;
        s.push_str(&format!(
            r#"<polyline fill="none" stroke="hsl({hue},60%,40%)" stroke-width="2" points="{}"><title>{}</title></polyline>"#,
            points.join(" "),
            esc(student)
        ));
        if let Some(last) = points.last() {
            let (px, py) = last.split_once(',').unwrap_or(("0", "0"));
            s.push_str(&format!(r#"<text x="{px}" y="{py}" dx="6" fill="hsl({hue},60%,40%)">{}</text>"#, esc(student)));
        }
    }
    s.push_str(&format!("</svg><figcaption>{}</figcaption></figure>", esc(title)));
    s
}

/// The report page of every run, newest assignment results first.
pub fn html(runs: &[Run], class: &str) -> String {
    let mut kinds: Vec<&str> = Vec::new();
    for r in runs {
        if !kinds.contains(&r.kind.as_str()) {
            kinds.push(&r.kind);
        }
    }
    let mut s = format!(
        r#"<!doctype html><html lang="en"><head><meta charset="utf-8"><title>What the class learned: {name}</title>
<style>body{{font:14px system-ui,sans-serif;margin:2em;max-width:60em}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:left}}
.chart text{{font:12px system-ui,sans-serif}}figure{{margin:1em 0}}figcaption{{color:#555}}.up{{color:#3a8d3a}}.down{{color:#c0392b}}</style></head><body>
<h1>What the class learned</h1><p>{name}: {} run(s) of <code>braco grade --class</code>, the last on {}.</p>"#,
        runs.len(),
        runs.last().map_or(String::new(), |r| date(r.time)),
        name = esc(class),
    );
    // Scores by assignment: the last run of each.
    s.push_str("<h2>Scores by assignment</h2><table><tr><th>assignment</th><th>robot</th><th>runs</th><th>students</th><th>mean score</th><th>at 100 %</th></tr>");
    for kind in &kinds {
        let of: Vec<&Run> = runs.iter().filter(|r| r.kind == *kind).collect();
        let last = of[of.len() - 1];
        let mean = last.students.iter().map(|s| s.score).sum::<f64>() / last.students.len().max(1) as f64;
        let full = last.students.iter().filter(|s| s.score >= 100.0 - 1e-9).count();
        s.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{mean:.0} %</td><td>{full}</td></tr>",
            esc(kind),
            esc(&last.robot),
            of.len(),
            last.students.len()
        ));
    }
    s.push_str("</table>");
    for kind in &kinds {
        let of: Vec<&Run> = runs.iter().filter(|r| r.kind == *kind).collect();
        let last = of[of.len() - 1];
        s.push_str(&format!(
            "<section class=\"assignment\" id=\"{0}\"><h2>{0}: the last run ({1}, {2} cases a student)</h2>",
            esc(kind),
            date(last.time),
            last.cases
        ));
        let scores: Vec<(String, f64)> = last.students.iter().map(|st| (st.student.clone(), st.score)).collect();
        s.push_str(&bars(&format!("{kind}: score by student"), &scores));
        let mut by_category: BTreeMap<&str, (usize, usize)> = BTreeMap::new();
        for st in &last.students {
            for (c, (p, t)) in &st.categories {
                let e = by_category.entry(c).or_default();
                e.0 += p;
                e.1 += t;
            }
        }
        let rates: Vec<(String, f64)> =
            by_category.iter().map(|(c, (p, t))| (c.to_string(), 100.0 * *p as f64 / (*t).max(1) as f64)).collect();
        if !rates.is_empty() {
            s.push_str(&bars(&format!("{kind}: cases passed per category, the whole class"), &rates));
        }
        // The most common findings: how many students have each.
        let mut findings: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
        for st in &last.students {
            for f in st.findings.keys() {
                findings.entry(f).or_default().insert(&st.student);
            }
            if let Some(e) = &st.error {
                findings.entry(no_report(e)).or_default().insert(&st.student);
            }
        }
        let mut common: Vec<(&str, BTreeSet<&str>)> = findings.into_iter().collect();
        common.sort_by(|a, b| b.1.len().cmp(&a.1.len()).then(a.0.cmp(b.0)));
        s.push_str("<h3>The most common findings</h3><table class=\"findings\"><tr><th>finding</th><th>students</th><th>who</th></tr>");
        for (f, who) in &common {
            let n = who.len();
            s.push_str(&format!(
                "<tr><td>{}</td><td>{n} student{}</td><td>{}</td></tr>",
                esc(f),
                if n == 1 { "" } else { "s" },
                esc(&who.iter().copied().collect::<Vec<_>>().join(", "))
            ));
        }
        if common.is_empty() {
            s.push_str("<tr><td colspan=\"3\">none: every case of every student passed</td></tr>");
        }
        s.push_str("</table>");
        // From one run to the next.
        s.push_str("<h3>From one run to the next</h3>");
        s.push_str(&progress(&format!("{kind}: each student's score, run by run"), &of));
        s.push_str("<table class=\"changes\"><tr><th>student</th>");
        for (i, r) in of.iter().enumerate() {
            s.push_str(&format!("<th>run {} ({})</th>", i + 1, date(r.time)));
        }
        s.push_str("<th>change</th></tr>");
        let students: Vec<&str> = last.students.iter().map(|s| s.student.as_str()).collect();
        for student in students {
            s.push_str(&format!("<tr><td>{}</td>", esc(student)));
            let scores: Vec<Option<f64>> = of.iter().map(|r| r.students.iter().find(|s| s.student == student).map(|s| s.score)).collect();
            for sc in &scores {
                s.push_str(&format!("<td>{}</td>", sc.map_or("–".into(), |v| format!("{v:.0} %"))));
            }
            let change = match (scores.iter().rev().nth(1).copied().flatten(), scores.last().copied().flatten()) {
                (Some(a), Some(b)) if b > a + 1e-9 => format!("<td class=\"up\">+{:.0}</td>", b - a),
                (Some(a), Some(b)) if b < a - 1e-9 => format!("<td class=\"down\">{:.0}</td>", b - a),
                (Some(_), Some(_)) => "<td>=</td>".into(),
                _ => "<td>first run</td>".into(),
            };
            s.push_str(&change);
            s.push_str("</tr>");
        }
        s.push_str("</table></section>");
    }
    s.push_str(
        "<p>The same figures as CSV: <a href=\"report.csv\">report.csv</a>; every run: <code>history.jsonl</code>.</p></body></html>\n",
    );
    s
}

/// A student with no report, as a finding: why, without the namespace's particulars.
fn no_report(error: &str) -> &'static str {
    if error.contains("nothing subscribes") {
        "no node running"
    } else if error.contains("stopped") {
        "the node stopped"
    } else {
        "not graded"
    }
}

/// `YYYY-MM-DD HH:MM UTC` of a time in s since the Unix epoch (civil from days, H. Hinnant's
/// algorithm).
fn date(t: f64) -> String {
    let secs = t.max(0.0) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", rem / 3600, rem % 3600 / 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn student(name: &str, score: f64, findings: &[(&str, usize)]) -> StudentRun {
        StudentRun {
            student: name.into(),
            score,
            error: None,
            categories: BTreeMap::from([("random".to_string(), ((score / 25.0) as usize, 4))]),
            findings: findings.iter().map(|(f, n)| (f.to_string(), *n)).collect(),
        }
    }

    #[test]
    fn a_date_is_read_as_a_calendar_would() {
        assert_eq!(date(0.0), "1970-01-01 00:00 UTC");
        assert_eq!(date(1_798_243_200.0), "2026-12-26 00:00 UTC");
    }

    #[test]
    fn the_page_counts_students_per_finding_and_the_change_between_runs() {
        let run = |t: f64, bob: f64| Run {
            time: t,
            kind: "fk".into(),
            robot: "arm_model".into(),
            cases: 4,
            seed: 1,
            students: vec![
                student("alice", 100.0, &[]),
                student("bob", bob, &[("a sign on one joint", 2)]),
                student("dan", 50.0, &[("a sign on one joint", 1), ("degrees for radians", 2)]),
            ],
        };
        let page = html(&[run(1.0, 25.0), run(100.0, 75.0)], "lab 3");
        assert!(page.contains("<td>a sign on one joint</td><td>2 students</td><td>bob, dan</td>"), "{page}");
        assert!(page.contains("<td>degrees for radians</td><td>1 student</td>"));
        assert!(page.contains("<td class=\"up\">+50</td>"), "bob went from 25 to 75");
        assert_eq!(page.matches("<polyline").count(), 3);
        let table = csv(&[run(1.0, 25.0)]);
        assert_eq!(table.lines().count(), 4);
        assert!(table.contains("1,1,fk,arm_model,bob,25.0,1,4,\"a sign on one joint: 2\",\"\""), "{table}");
    }
}
