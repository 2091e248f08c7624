//! `braco classroom init`: the Zenoh configurations of a lab — one router with access
//! control, one client configuration per student and one for the teacher.
//!
//! Zenoh enforces the rules (its `access_control` and `usrpwd` authentication); braco only
//! writes them. The key layout they encode:
//!
//! ```text
//! lab/<student>/**   the student's robots: the student may do anything here, nobody else writes
//! lab/shared/**      the teacher's material: everyone reads, the teacher writes
//! lab/estop          the global stop (Bool): the teacher writes, every controller obeys
//! lab/teacher/**     the teacher's own nodes (a logger's reports)
//! lab/**             the teacher reads everything
//! ```
//!
//! Students run in `client` mode through the router: peers that find each other by
//! multicast talk directly and would bypass the router's rules, so the client
//! configurations turn multicast scouting off.

use std::{
    collections::BTreeSet,
    fmt::Write as _,
    path::{Path, PathBuf},
};

use anyhow::Context;
use rand::Rng;
use serde_json::{json, Value};

/// The root of every classroom key.
pub const LAB: &str = "lab";
/// Names a student cannot have: they are keys of the lab itself.
const RESERVED: &[&str] = &["shared", "estop", "teacher", "router", "_braco"];

#[derive(clap::Subcommand)]
pub enum ClassroomCommand {
    /// Write the router's and everyone's Zenoh configurations for a roster.
    ///
    /// Example: `braco classroom init --roster students.txt --out lab/ --router-host 192.168.0.10`
    Init(InitArgs),
}

#[derive(clap::Args)]
pub struct InitArgs {
    /// The roster: one student per line, `name` or `name,password` (`#` starts a comment).
    /// Names are lower-case letters, digits, `_` and `-`.
    #[arg(long)]
    pub roster: PathBuf,
    /// The folder to write router.json5, passwords.txt, teacher.json5 and <student>.json5 to.
    #[arg(long)]
    pub out: PathBuf,
    /// Where the router listens.
    #[arg(long, default_value = "tcp/0.0.0.0:7447")]
    pub listen: String,
    /// The router's address as the lab PCs reach it (written into their configurations).
    #[arg(long, default_value = "127.0.0.1")]
    pub router_host: String,
    /// Overwrite a classroom already in --out (everyone without a password in the roster
    /// gets a new one).
    #[arg(long)]
    pub force: bool,
}

/// One line of the roster.
#[derive(Debug, Clone, PartialEq)]
pub struct Student {
    /// The login and the namespace chunk: `lab/<name>/…`.
    pub name: String,
    /// Given in the roster, or generated.
    pub password: String,
}

/// Reads a roster, naming the line of every problem.
pub fn parse_roster(text: &str, origin: &str) -> anyhow::Result<Vec<Student>> {
    let mut students = Vec::new();
    let mut seen = BTreeSet::new();
    let mut problems = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let (name, password) = match line.split_once(',') {
            Some((n, p)) => (n.trim(), Some(p.trim())),
            None => (line, None),
        };
        let at = format!("{origin}:{}", i + 1);
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-') {
            problems.push(format!("{at}: `{name}` is not a valid student name: use lower-case letters, digits, `_` and `-` (it becomes the key `{LAB}/<name>/…`)"));
            continue;
        }
        if RESERVED.contains(&name) {
            problems.push(format!("{at}: `{name}` is reserved for the lab's own keys ({}); choose another name", RESERVED.join(", ")));
            continue;
        }
        if !seen.insert(name.to_string()) {
            problems.push(format!("{at}: `{name}` is on the roster twice"));
            continue;
        }
        let password = match password {
            Some("") => {
                problems.push(format!(
                    "{at}: `{name}` has an empty password; give one after the comma, or leave the comma out to have one made"
                ));
                continue;
            }
            Some(p) if p.contains(':') || p.contains(char::is_whitespace) => {
                problems.push(format!("{at}: the password of `{name}` contains `:` or a space, which the password file cannot hold"));
                continue;
            }
            Some(p) => p.to_string(),
            None => new_password(),
        };
        students.push(Student { name: name.to_string(), password });
    }
    if !problems.is_empty() {
        anyhow::bail!("the roster has {} problem(s):\n  {}", problems.len(), problems.join("\n  "));
    }
    if students.is_empty() {
        anyhow::bail!("{origin}: the roster names no student; write one name per line");
    }
    Ok(students)
}

fn new_password() -> String {
    rand::rng().sample_iter(rand::distr::Alphanumeric).take(12).map(char::from).collect()
}

/// An access-control rule.
fn rule(id: &str, messages: &[&str], flows: &[&str], keys: &[String]) -> Value {
    json!({ "id": id, "messages": messages, "flows": flows, "permission": "allow", "key_exprs": keys })
}

/// Every kind of message Zenoh's access control knows.
const ALL: &[&str] = &[
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "declare_queryable",
    "reply",
    "liveliness_token",
    "declare_liveliness_subscriber",
    "liveliness_query",
];
/// What a reader sends (ingress) or receives (egress).
const READ_IN: &[&str] = &["declare_subscriber", "query", "declare_liveliness_subscriber", "liveliness_query"];
const READ_OUT: &[&str] = &["put", "delete", "reply", "liveliness_token"];

/// The goal keys of every student's FK and IK nodes.
fn grade_keys() -> Vec<String> {
    vec![format!("{LAB}/*/**/fk/goal"), format!("{LAB}/*/**/ik/goal")]
}

/// The students of a classroom folder (`passwords.txt`, as `init` wrote it), in roster order.
pub fn students_of(dir: &Path) -> anyhow::Result<Vec<String>> {
    let file = dir.join("passwords.txt");
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("cannot read {}: is {} a folder `braco classroom init` wrote?", file.display(), dir.display()))?;
    let students: Vec<String> = text
        .lines()
        .filter_map(|l| l.split_once(':').map(|(u, _)| u.trim().to_string()))
        .filter(|u| !u.is_empty() && !RESERVED.contains(&u.as_str()))
        .collect();
    anyhow::ensure!(!students.is_empty(), "{} names no student", file.display());
    Ok(students)
}

/// The router's configuration: listen, authentication, access control.
pub fn router_config(students: &[Student], listen: &str, passwords_file: &Path) -> Value {
    let mut rules = vec![
        rule("shared-read-in", READ_IN, &["ingress"], &[format!("{LAB}/shared/**")]),
        rule("shared-read-out", READ_OUT, &["egress"], &[format!("{LAB}/shared/**")]),
        // Everyone's controllers hear the stop; only the teacher may send it.
        rule("estop-listen", &["declare_subscriber"], &["ingress"], &[format!("{LAB}/estop")]),
        rule("estop-hear", &["put"], &["egress"], &[format!("{LAB}/estop")]),
        rule("estop-send", &["put"], &["ingress"], &[format!("{LAB}/estop")]),
        // A publisher only sends where it knows of subscribers: the teacher must hear of them.
        rule("estop-subscribers", &["declare_subscriber"], &["egress"], &[format!("{LAB}/estop")]),
        rule("teacher-own", ALL, &["ingress", "egress"], &[format!("{LAB}/teacher/**"), format!("{LAB}/shared/**")]),
        rule("teacher-read-in", READ_IN, &["ingress"], &[format!("{LAB}/**")]),
        rule("teacher-read-out", READ_OUT, &["egress"], &[format!("{LAB}/**")]),
        // `braco grade --class`: the teacher sends goals to every student's FK and IK node,
        // and must hear of their subscriptions to do so.
        rule("grade-send", &["put"], &["ingress"], &grade_keys()),
        rule("grade-subscribers", &["declare_subscriber"], &["egress"], &grade_keys()),
    ];
    let mut subjects = vec![json!({ "id": "teacher", "usernames": ["teacher"] })];
    let mut policies = vec![
        json!({ "id": "teacher", "rules": ["shared-read-in", "shared-read-out", "estop-listen", "estop-hear", "estop-send", "estop-subscribers", "teacher-own", "teacher-read-in", "teacher-read-out", "grade-send", "grade-subscribers"], "subjects": ["teacher"] }),
    ];
    for s in students {
        let own = format!("own-{}", s.name);
        rules.push(rule(&own, ALL, &["ingress", "egress"], &[format!("{LAB}/{}/**", s.name)]));
        subjects.push(json!({ "id": s.name, "usernames": [s.name] }));
        policies.push(json!({ "id": s.name, "rules": [own, "shared-read-in", "shared-read-out", "estop-listen", "estop-hear"], "subjects": [s.name] }));
    }
    json!({
        "mode": "router",
        "listen": { "endpoints": [listen] },
        // Students join through the router only; see the module docs.
        "scouting": { "multicast": { "enabled": false } },
        "transport": { "auth": { "usrpwd": { "user": "router", "password": new_password(), "dictionary_file": passwords_file.display().to_string() } } },
        "access_control": {
            "enabled": true,
            "default_permission": "deny",
            "rules": rules,
            "subjects": subjects,
            "policies": policies,
        },
    })
}

/// A lab PC's configuration: client mode, the router's endpoint, its credentials.
pub fn client_config(user: &str, password: &str, router: &str) -> Value {
    json!({
        "mode": "client",
        "connect": { "endpoints": [router] },
        "scouting": { "multicast": { "enabled": false } },
        "transport": { "auth": { "usrpwd": { "user": user, "password": password } } },
    })
}

fn write_json5(path: &Path, header: &str, value: &Value) -> anyhow::Result<()> {
    let mut text = String::new();
    for line in header.lines() {
        let _ = writeln!(text, "// {line}");
    }
    text.push_str(&serde_json::to_string_pretty(value)?);
    text.push('\n');
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

pub fn run(command: ClassroomCommand) -> anyhow::Result<()> {
    let ClassroomCommand::Init(a) = command;
    let text = std::fs::read_to_string(&a.roster).with_context(|| format!("cannot read the roster {}", a.roster.display()))?;
    let students = parse_roster(&text, &a.roster.display().to_string())?;
    let port = a
        .listen
        .rsplit(':')
        .next()
        .filter(|p| p.parse::<u16>().is_ok())
        .with_context(|| format!("--listen `{}` has no port; write it as tcp/0.0.0.0:7447", a.listen))?;
    let router = format!("tcp/{}:{port}", a.router_host);
    if a.out.join("passwords.txt").exists() && !a.force {
        anyhow::bail!(
            "{} already holds a classroom (passwords.txt): writing it again would give everyone new passwords; use --force to overwrite it, or another --out",
            a.out.display()
        );
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let out = a.out.canonicalize()?;
    let teacher = Student { name: "teacher".into(), password: new_password() };
    let passwords = out.join("passwords.txt");
    let mut dict = String::new();
    for s in students.iter().chain(std::iter::once(&teacher)) {
        let _ = writeln!(dict, "{}:{}", s.name, s.password);
    }
    std::fs::write(&passwords, dict).with_context(|| format!("cannot write {}", passwords.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&passwords, std::fs::Permissions::from_mode(0o600))?;
    }
    write_json5(
        &out.join("router.json5"),
        &format!("The braco classroom router: `braco router --config {}`.\nEach student may write only under {LAB}/<student>/**; the teacher reads {LAB}/** and sends {LAB}/estop.", out.join("router.json5").display()),
        &router_config(&students, &a.listen, &passwords),
    )?;
    for s in students.iter().chain(std::iter::once(&teacher)) {
        write_json5(
            &out.join(format!("{}.json5", s.name)),
            &format!(
                "{}'s lab PC: `braco launch --config {}.json5 --prefix {LAB}/{}`. Keep it private: it holds the password.",
                s.name, s.name, s.name
            ),
            &client_config(&s.name, &s.password, &router),
        )?;
    }
    println!("wrote {} configurations to {}:", students.len() + 2, out.display());
    println!("  router.json5, passwords.txt   on the router:   braco router --config {}", out.join("router.json5").display());
    println!("  teacher.json5                 the teacher:     braco topic echo '{LAB}/**' --config teacher.json5");
    for s in &students {
        println!(
            "  {:<29} {}'s PC:  braco launch --config {}.json5 --prefix {LAB}/{}",
            format!("{}.json5", s.name),
            s.name,
            s.name,
            s.name
        );
    }
    println!("the global stop: braco topic pub {LAB}/estop true --type Bool --config teacher.json5");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_roster_takes_names_and_optional_passwords_and_names_the_line_of_each_problem() {
        let ok = parse_roster("# lab 3\nalice\nbob, s3cret\n\n", "r.txt").unwrap();
        assert_eq!(ok.len(), 2);
        assert_eq!(ok[1], Student { name: "bob".into(), password: "s3cret".into() });
        assert_eq!(ok[0].password.len(), 12);
        let err = parse_roster("alice\nAlice Smith\nalice\nshared\ncarol,\n", "r.txt").unwrap_err().to_string();
        assert!(err.contains("r.txt:2: `Alice Smith` is not a valid student name"), "{err}");
        assert!(err.contains("r.txt:3: `alice` is on the roster twice"), "{err}");
        assert!(err.contains("r.txt:4: `shared` is reserved"), "{err}");
        assert!(err.contains("r.txt:5: `carol` has an empty password"), "{err}");
        assert!(parse_roster("# nobody\n", "r.txt").unwrap_err().to_string().contains("names no student"));
    }

    #[test]
    fn the_router_config_is_one_zenoh_accepts() {
        let students = parse_roster("alice\nbob\n", "r").unwrap();
        let v = router_config(&students, "tcp/0.0.0.0:7447", Path::new("/tmp/p.txt"));
        let text = serde_json::to_string(&v).unwrap();
        zenoh::Config::from_json5(&text).expect("zenoh refuses the router config");
        let c = client_config("alice", "pw", "tcp/10.0.0.1:7447");
        zenoh::Config::from_json5(&serde_json::to_string(&c).unwrap()).expect("zenoh refuses the client config");
    }
}
