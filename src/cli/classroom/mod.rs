//! `braco classroom init`: the Zenoh configurations of a lab — a router per room with access
//! control, one client configuration per student and one for the teacher; `braco classroom
//! check`: that a classroom folder is sound before the lab starts.
//!
//! Zenoh enforces the rules (its TLS link, `usrpwd` authentication and `access_control`);
//! braco only writes them. The key layout they encode:
//!
//! ```text
//! lab/<student>/**   the student's robots: the student may do anything here, nobody else writes
//! lab/shared/**      the teacher's material: everyone reads, the teacher writes
//! lab/estop          the global stop (Bool): the teacher writes, every controller obeys
//! lab/teacher/**     the teacher's own nodes (a logger's reports)
//! lab/**             the teacher reads everything
//! ```
//!
//! - **TLS** (the default; `--plain` turns it off): every link is TLS 1.3 with certificates
//!   both ways ([`pki`]), so that nobody on the lab network reads a student's goals or
//!   forges a session. Each person's rules apply to their user name *and* their
//!   certificate's name. Each configuration holds its certificates inline (base64), so a
//!   student gets exactly one file.
//! - Students run in `client` mode through the router: peers that find each other by
//!   multicast talk directly and would bypass the router's rules, so the client
//!   configurations turn multicast scouting off.
//! - Several rooms (`--room a=HOST --room b=HOST`): one router per room, with the same rules
//!   and passwords, each connecting to the rooms before it, so that the teacher in one room
//!   reads every room. Each router checks its own users: a student's writes are refused where
//!   they enter, so the rules hold across the link, which carries `lab/**` between routers
//!   known by their certificates (`router-<room>`; TLS only, since a password authenticates
//!   only the side that connects). A student's PC connects to its room's router, and to the
//!   others if that one is down.

mod check;
pub(super) mod pki;

use std::{
    collections::BTreeSet,
    path::{Path, PathBuf},
};

use anyhow::Context;
use rand::Rng;
use serde_json::{json, Value};

use braco_msgs::classroom;
/// Names a student cannot have: they are keys of the lab itself, or logins of its routers.
const RESERVED: &[&str] = &["shared", "estop", "teacher", "router", "_braco"];
/// A room's router is known to the other routers as `router-<room>`.
const ROUTER_NAME: &str = "router-";
/// What `init` writes about the classroom, for `check` and `braco grade --class`.
pub(super) const MANIFEST: &str = "classroom.json";

#[derive(clap::Subcommand)]
pub(super) enum ClassroomCommand {
    /// Write the routers' and everyone's Zenoh configurations for a roster.
    ///
    /// Example: `braco classroom init --roster students.txt --out lab/ --router-host 192.168.0.10`
    Init(InitArgs),
    /// Check a classroom folder: certificates valid and signed by its CA, names that match
    /// the routers' addresses, a configuration for every student, secret files private.
    ///
    /// Example: `braco classroom check lab/`
    Check(CheckArgs),
}

#[derive(clap::Args)]
pub(super) struct InitArgs {
    /// The roster: one student per line, `name` or `name,password` (`#` starts a comment;
    /// with rooms, a `[ROOM]` line puts the students after it in that room). Names are
    /// lower-case letters, digits, `_` and `-`.
    #[arg(long)]
    pub roster: PathBuf,
    /// The folder to write the configurations to.
    #[arg(long)]
    pub out: PathBuf,
    /// Where the routers listen (default `tls/0.0.0.0:7447`, `tcp/0.0.0.0:7447` with --plain).
    #[arg(long)]
    pub listen: Option<String>,
    /// The router's address as the lab PCs reach it (written into their configurations and
    /// into the router's certificate).
    #[arg(long, default_value = "127.0.0.1", conflicts_with = "room")]
    pub router_host: String,
    /// A room with its own router, `NAME=HOST` (repeatable): the roster's `[NAME]` lines say
    /// who sits where (before any, the first room).
    #[arg(long, value_name = "NAME=HOST")]
    pub room: Vec<String>,
    /// Plain TCP, no certificates: anyone on the lab network can read the traffic, and one
    /// room only. For a network you trust, or to compare.
    #[arg(long, conflicts_with = "room")]
    pub plain: bool,
    /// The first day the certificates are valid, YYYY-MM-DD (default: today).
    #[arg(long, value_parser = parse_date)]
    pub start: Option<time::Date>,
    /// How many days the certificates are valid (a term; renew with a new `init`).
    #[arg(long, default_value_t = 180, value_parser = clap::value_parser!(u32).range(1..=3650))]
    pub days: u32,
    /// A name the lab PCs' teach pages are reached by on the lab's network: an address, a host
    /// name, or a wildcard `*.lab.example` (repeatable). Every person's certificate then serves
    /// their page over HTTPS too (`braco teach --bind 0.0.0.0 --config <you>.json5`); without
    /// it, pages stay on each PC (127.0.0.1). TLS only.
    #[arg(long = "page-host", value_name = "NAME", conflicts_with = "plain")]
    pub page_hosts: Vec<String>,
    /// Overwrite a classroom already in --out (everyone without a password in the roster
    /// gets a new one, and every certificate is new).
    #[arg(long)]
    pub force: bool,
}

#[derive(clap::Args)]
pub(super) struct CheckArgs {
    /// The folder `braco classroom init` wrote.
    pub dir: PathBuf,
    /// Warn when a certificate expires within this many days.
    #[arg(long, default_value_t = 14)]
    pub warn_days: u32,
}

fn parse_date(s: &str) -> Result<time::Date, String> {
    let format = time::macros::format_description!("[year]-[month]-[day]");
    time::Date::parse(s, &format).map_err(|e| format!("`{s}` is not a date YYYY-MM-DD: {e}"))
}

/// One line of the roster.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Student {
    /// The login and the namespace chunk: `lab/<name>/…`.
    pub name: String,
    /// Given in the roster, or generated.
    pub password: String,
    /// The room (its index in the rooms).
    pub room: usize,
}

/// A room and its router's address as the lab PCs reach it.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Room {
    pub name: String,
    pub host: String,
}

/// Reads a roster, naming the line of every problem. `[ROOM]` lines put the students after
/// them in that room (one of `rooms`).
pub(super) fn parse_roster(text: &str, origin: &str, rooms: &[Room]) -> anyhow::Result<Vec<Student>> {
    let mut students = Vec::new();
    let mut seen = BTreeSet::new();
    let mut problems = Vec::new();
    let mut room = 0;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = format!("{origin}:{}", i + 1);
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            match rooms.iter().position(|r| r.name == name.trim()) {
                Some(r) => room = r,
                None => problems.push(format!(
                    "{at}: room `{}` is not one of the --room options ({})",
                    name.trim(),
                    rooms.iter().map(|r| r.name.as_str()).collect::<Vec<_>>().join(", ")
                )),
            }
            continue;
        }
        let (name, password) = match line.split_once(',') {
            Some((n, p)) => (n.trim(), Some(p.trim())),
            None => (line, None),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-') {
            problems.push(format!("{at}: `{name}` is not a valid student name: use lower-case letters, digits, `_` and `-` (it becomes the key `lab/<name>/…`)"));
            continue;
        }
        if RESERVED.contains(&name) || name.starts_with(ROUTER_NAME) {
            problems.push(format!(
                "{at}: `{name}` is reserved for the lab's own keys and logins ({}, {ROUTER_NAME}…); choose another name",
                RESERVED.join(", ")
            ));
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
        students.push(Student { name: name.to_string(), password, room });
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

/// The goal keys of every student's FK, IK and Jacobian nodes, and the command of their
/// trajectory controller (`classroom::GRADED_TRAJECTORY_CONTROLLER`).
fn grade_keys() -> Vec<String> {
    classroom::grading_goals().to_vec()
}

/// The students of a classroom folder, in roster order (from the manifest `init` wrote).
pub(super) fn students_of(dir: &Path) -> anyhow::Result<Vec<String>> {
    let manifest = Manifest::read(dir)?;
    let students: Vec<String> = manifest.people.iter().filter(|p| p.name != "teacher").map(|p| p.name.clone()).collect();
    anyhow::ensure!(!students.is_empty(), "{} names no student", dir.join(MANIFEST).display());
    Ok(students)
}

/// What `init` records about a classroom (`classroom.json`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(super) struct Manifest {
    /// Whether the links are TLS.
    pub tls: bool,
    /// The routers' port.
    pub port: u16,
    /// The common name of the classroom's CA (TLS), which tells classrooms apart.
    #[serde(default)]
    pub authority: String,
    /// The certificates' validity, RFC 3339 (TLS).
    #[serde(default)]
    pub valid_from: String,
    #[serde(default)]
    pub valid_until: String,
    pub rooms: Vec<ManifestRoom>,
    /// The names every person's certificate serves their teach page by (`--page-host`).
    #[serde(default)]
    pub page_hosts: Vec<String>,
    /// Every person with a configuration: the students in roster order, then the teacher.
    pub people: Vec<ManifestPerson>,
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(super) struct ManifestRoom {
    pub name: String,
    pub host: String,
    /// The router's configuration file, in the folder.
    pub config: String,
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(super) struct ManifestPerson {
    pub name: String,
    pub room: String,
    /// Their configuration file, in the folder.
    pub config: String,
}

impl Manifest {
    pub(super) fn read(dir: &Path) -> anyhow::Result<Manifest> {
        let file = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("cannot read {}: is {} a folder `braco classroom init` wrote?", file.display(), dir.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not a classroom manifest", file.display()))
    }
}

/// Reads a Zenoh configuration file (JSON5, as Zenoh reads it) as JSON.
pub(super) fn read_config(path: &Path) -> anyhow::Result<Value> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    json5::from_str(&text).with_context(|| format!("{} is not JSON5", path.display()))
}

/// The TLS files of one configuration.
struct Tls<'a> {
    ca: &'a str,
    own: &'a pki::Identity,
}

/// A configuration's TLS files: the classroom's CA and its own certificate (none without TLS).
fn tls_of<'a>(authority: &'a Option<pki::Authority>, own: &'a Option<pki::Identity>) -> Option<Tls<'a>> {
    authority.as_ref().zip(own.as_ref()).map(|(ca, own)| Tls { ca: &ca.cert_pem, own })
}

/// The router's configuration: listen, authentication, access control. `me`: the login it
/// connects to other rooms' routers with, `peers`: their endpoints, `routers`: every room's
/// router name (the link between rooms; TLS only).
struct RouterSpec<'a> {
    students: &'a [Student],
    listen: &'a str,
    passwords_file: &'a Path,
    me: Option<&'a (String, String)>,
    peers: &'a [String],
    routers: &'a [String],
    tls: Option<Tls<'a>>,
}

fn router_config(r: &RouterSpec<'_>) -> anyhow::Result<Value> {
    let (shared, estop, lab) = (classroom::shared().everything(), classroom::estop(), classroom::lab().everything());
    let mut rules = vec![
        rule("shared-read-in", READ_IN, &["ingress"], std::slice::from_ref(&shared)),
        rule("shared-read-out", READ_OUT, &["egress"], std::slice::from_ref(&shared)),
        // Everyone's controllers hear the stop; only the teacher may send it.
        rule("estop-listen", &["declare_subscriber"], &["ingress"], std::slice::from_ref(&estop)),
        rule("estop-hear", &["put"], &["egress"], std::slice::from_ref(&estop)),
        rule("estop-send", &["put"], &["ingress"], std::slice::from_ref(&estop)),
        // A publisher only sends where it knows of subscribers: the teacher must hear of them.
        rule("estop-subscribers", &["declare_subscriber"], &["egress"], &[estop]),
        rule("teacher-own", ALL, &["ingress", "egress"], &[classroom::teacher().everything(), shared]),
        rule("teacher-read-in", READ_IN, &["ingress"], std::slice::from_ref(&lab)),
        rule("teacher-read-out", READ_OUT, &["egress"], std::slice::from_ref(&lab)),
        // `braco grade --class`: the teacher sends goals to every student's FK, IK and Jacobian
        // node and trajectories to their `arm_controller`, and must hear of their
        // subscriptions to do so.
        rule("grade-send", &["put"], &["ingress"], &grade_keys()),
        rule("grade-subscribers", &["declare_subscriber"], &["egress"], &grade_keys()),
        // ... and queries every student's Jacobian, trajectory and planning node, and the scene
        // of their kinematics node (each planning case's obstacle).
        rule("grade-query", &["query"], &["ingress"], &classroom::grading_queries()),
        rule("grade-queryables", &["declare_queryable"], &["egress"], &classroom::grading_queries()),
    ];
    // With TLS a person is their login and their certificate's name (both must match).
    let subject = |name: &str| match r.tls {
        Some(_) => json!({ "id": name, "usernames": [name], "cert_common_names": [name] }),
        None => json!({ "id": name, "usernames": [name] }),
    };
    let mut subjects = vec![subject("teacher")];
    let mut policies = vec![
        json!({ "id": "teacher", "rules": ["shared-read-in", "shared-read-out", "estop-listen", "estop-hear", "estop-send", "estop-subscribers", "teacher-own", "teacher-read-in", "teacher-read-out", "grade-send", "grade-subscribers", "grade-query", "grade-queryables"], "subjects": ["teacher"] }),
    ];
    if !r.routers.is_empty() {
        // Between rooms, everything of the lab: each router filters its own users already.
        // The other routers are known by their certificates: on the side that connects, the
        // other router never gave a password.
        rules.push(rule("rooms-link", ALL, &["ingress", "egress"], std::slice::from_ref(&lab)));
        subjects.push(json!({ "id": "routers", "cert_common_names": r.routers }));
        policies.push(json!({ "id": "routers", "rules": ["rooms-link"], "subjects": ["routers"] }));
    }
    for s in r.students {
        let own = format!("own-{}", s.name);
        rules.push(rule(&own, ALL, &["ingress", "egress"], &[classroom::student(&s.name)?.everything()]));
        subjects.push(subject(&s.name));
        policies.push(json!({ "id": s.name, "rules": [own, "shared-read-in", "shared-read-out", "estop-listen", "estop-hear"], "subjects": [s.name] }));
    }
    let (user, password) = match r.me {
        Some((u, p)) => (u.clone(), p.clone()),
        None => ("router".to_string(), new_password()),
    };
    let mut transport = json!({
        "auth": { "usrpwd": { "user": user, "password": password, "dictionary_file": r.passwords_file.display().to_string() } },
    });
    if let Some(tls) = &r.tls {
        let cert = pki::base64(&tls.own.cert_pem);
        let key = pki::base64(&tls.own.key_pem);
        transport["link"] = json!({ "tls": {
            "root_ca_certificate_base64": pki::base64(tls.ca),
            "listen_certificate_base64": cert,
            "listen_private_key_base64": key,
            // Every client shows a certificate of this classroom.
            "enable_mtls": true,
            // The same certificate when this router connects to another room's.
            "connect_certificate_base64": cert,
            "connect_private_key_base64": key,
        } });
    }
    Ok(json!({
        "mode": "router",
        "listen": { "endpoints": [r.listen] },
        "connect": { "endpoints": r.peers },
        // Students join through the router only; see the module docs.
        "scouting": { "multicast": { "enabled": false } },
        "transport": transport,
        "access_control": {
            "enabled": true,
            "default_permission": "deny",
            "rules": rules,
            "subjects": subjects,
            "policies": policies,
        },
    }))
}

/// A lab PC's configuration: client mode, the routers' endpoints (its room's first), its
/// credentials.
fn client_config(user: &str, password: &str, routers: &[String], tls: Option<Tls<'_>>) -> Value {
    let mut transport = json!({ "auth": { "usrpwd": { "user": user, "password": password } } });
    if let Some(tls) = tls {
        transport["link"] = json!({ "tls": {
            "root_ca_certificate_base64": pki::base64(tls.ca),
            "enable_mtls": true,
            "connect_certificate_base64": pki::base64(&tls.own.cert_pem),
            "connect_private_key_base64": pki::base64(&tls.own.key_pem),
        } });
    }
    json!({
        "mode": "client",
        "connect": { "endpoints": routers },
        "scouting": { "multicast": { "enabled": false } },
        "transport": transport,
    })
}

/// Writes a JSON5 file with a comment header; `secret` files are readable by their owner only.
fn write_json5(path: &Path, header: &str, value: &Value, secret: bool) -> anyhow::Result<()> {
    let mut text = String::new();
    for line in header.lines() {
        text.push_str("// ");
        text.push_str(line);
        text.push('\n');
    }
    text.push_str(&serde_json::to_string_pretty(value)?);
    text.push('\n');
    write_file(path, &text, secret)
}

fn write_file(path: &Path, text: &str, secret: bool) -> anyhow::Result<()> {
    // Remove first: an old file keeps its mode when written over.
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => anyhow::bail!("{}: cannot replace it: {e}", path.display()),
        _ => {}
    }
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    if secret {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(0o600);
    }
    use std::io::Write as _;
    let mut file = options.open(path).with_context(|| format!("cannot write {}", path.display()))?;
    file.write_all(text.as_bytes()).with_context(|| format!("cannot write {}", path.display()))
}

/// The `--room NAME=HOST` options, else one room on `--router-host`.
fn rooms(a: &InitArgs) -> anyhow::Result<Vec<Room>> {
    if a.room.is_empty() {
        return Ok(vec![Room { name: "room".into(), host: a.router_host.clone() }]);
    }
    let mut rooms: Vec<Room> = Vec::new();
    for r in &a.room {
        let (name, host) =
            r.split_once('=').with_context(|| format!("--room `{r}`: write it as NAME=HOST, e.g. --room lab2=192.168.1.10"))?;
        let name = name.trim();
        anyhow::ensure!(
            !name.is_empty() && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-'),
            "--room `{r}`: the room name `{name}` must be lower-case letters, digits, `_` and `-` (it names the file router-{name}.json5)"
        );
        anyhow::ensure!(!rooms.iter().any(|x| x.name == name), "--room `{name}` is given twice");
        rooms.push(Room { name: name.to_string(), host: host.trim().to_string() });
    }
    Ok(rooms)
}

pub(super) fn run(command: ClassroomCommand) -> anyhow::Result<()> {
    match command {
        ClassroomCommand::Init(a) => init(a),
        ClassroomCommand::Check(a) => check::run(&a),
    }
}

fn init(a: InitArgs) -> anyhow::Result<()> {
    let tls = !a.plain;
    let scheme = if tls { "tls" } else { "tcp" };
    let listen = a.listen.clone().unwrap_or_else(|| format!("{scheme}/0.0.0.0:7447"));
    let (proto, address) = listen.split_once('/').unwrap_or(("", &listen));
    anyhow::ensure!(
        proto == scheme,
        "--listen `{listen}`: {} (`{scheme}/0.0.0.0:7447`){}",
        if tls { "the classroom's routers listen with TLS" } else { "with --plain the routers listen on plain TCP" },
        if tls { "; give --plain for a classroom without TLS" } else { "" }
    );
    let port: u16 = address
        .rsplit(':')
        .next()
        .and_then(|p| p.parse().ok())
        .with_context(|| format!("--listen `{listen}` has no port; write it as {scheme}/0.0.0.0:7447"))?;
    let rooms = rooms(&a)?;
    let text = std::fs::read_to_string(&a.roster).with_context(|| format!("cannot read the roster {}", a.roster.display()))?;
    let students = parse_roster(&text, &a.roster.display().to_string(), &rooms)?;
    let endpoint = |r: &Room| format!("{scheme}/{}:{port}", r.host);
    // A PC in room `i`: its room's router first, then the others.
    let routers_for = |i: usize| -> Vec<String> {
        std::iter::once(&rooms[i]).chain(rooms.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, r)| r)).map(endpoint).collect()
    };
    if a.out.join("passwords.txt").exists() && !a.force {
        anyhow::bail!(
            "{} already holds a classroom (passwords.txt): writing it again would give everyone new passwords and certificates; use --force to overwrite it, or another --out",
            a.out.display()
        );
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let out = a.out.canonicalize()?;
    let teacher = Student { name: "teacher".into(), password: new_password(), room: 0 };
    let several = rooms.len() > 1;
    let router_logins: Vec<(String, String)> =
        if several { rooms.iter().map(|r| (format!("{ROUTER_NAME}{}", r.name), new_password())).collect() } else { Vec::new() };
    let passwords = out.join("passwords.txt");
    let mut dict = String::new();
    for (user, password) in
        students.iter().chain(std::iter::once(&teacher)).map(|s| (&s.name, &s.password)).chain(router_logins.iter().map(|(u, p)| (u, p)))
    {
        dict.push_str(&format!("{user}:{password}\n"));
    }
    write_file(&passwords, &dict, true)?;

    // The classroom's CA: made here, used for this run only (see `pki`).
    let id: String = rand::rng().sample_iter(rand::distr::Alphanumeric).take(8).map(char::from).collect();
    let start = a.start.map(|d| d.midnight().assume_utc()).unwrap_or_else(time::OffsetDateTime::now_utc);
    let authority = if tls { Some(pki::Authority::new(&id, start, a.days)?) } else { None };
    let router_names: Vec<String> = if several && tls { router_logins.iter().map(|(u, _)| u.clone()).collect() } else { Vec::new() };
    let mut manifest = Manifest {
        tls,
        port,
        authority: authority.as_ref().map(|ca| ca.name.clone()).unwrap_or_default(),
        valid_from: String::new(),
        valid_until: String::new(),
        rooms: Vec::new(),
        page_hosts: a.page_hosts.clone(),
        people: Vec::new(),
    };
    if let Some(ca) = &authority {
        let rfc = &time::format_description::well_known::Rfc3339;
        manifest.valid_from = ca.not_before.format(rfc)?;
        manifest.valid_until = ca.not_after.format(rfc)?;
    }
    for (i, room) in rooms.iter().enumerate() {
        let file = if several { format!("router-{}.json5", room.name) } else { "router.json5".to_string() };
        let path = out.join(&file);
        let me = router_logins.get(i);
        let name = me.map(|(u, _)| u.clone()).unwrap_or_else(|| "router".into());
        let own = authority.as_ref().map(|ca| ca.router(&name, std::slice::from_ref(&room.host))).transpose()?;
        // Each room's router links to the rooms before it: one link per pair.
        let peers: Vec<String> = rooms[..i].iter().map(endpoint).collect();
        let here = if several { format!(" (room {}, at {})", room.name, room.host) } else { String::new() };
        let spec = RouterSpec {
            students: &students,
            listen: &listen,
            passwords_file: &passwords,
            me,
            peers: &peers,
            routers: &router_names,
            tls: tls_of(&authority, &own),
        };
        write_json5(
            &path,
            &format!("The braco classroom router{here}: `braco router --config {}`.\nEach student may write only under lab/<student>/**; the teacher reads lab/** and sends {}.\nKeep it private: it holds the router's key.", path.display(), classroom::estop()),
            &router_config(&spec)?,
            true,
        )?;
        manifest.rooms.push(ManifestRoom { name: room.name.clone(), host: room.host.clone(), config: file });
    }
    for s in students.iter().chain(std::iter::once(&teacher)) {
        let own = authority.as_ref().map(|ca| ca.person(&s.name, &a.page_hosts)).transpose()?;
        let tls = tls_of(&authority, &own);
        let file = format!("{}.json5", s.name);
        write_json5(
            &out.join(&file),
            &format!(
                "{}'s lab PC: `braco launch --config {}.json5 --prefix {}`. Keep it private: it holds the password{}.",
                s.name,
                s.name,
                classroom::student(&s.name)?,
                if tls.is_some() { " and the certificate's key" } else { "" }
            ),
            &client_config(&s.name, &s.password, &routers_for(s.room), tls),
            true,
        )?;
        manifest.people.push(ManifestPerson { name: s.name.clone(), room: rooms[s.room].name.clone(), config: file });
    }
    if let Some(ca) = &authority {
        // Public: lets anyone check a certificate of this classroom (`braco classroom check`).
        write_file(&out.join("ca.pem"), &ca.cert_pem, false)?;
    }
    write_file(&out.join(MANIFEST), &format!("{}\n", serde_json::to_string_pretty(&manifest)?), false)?;

    println!("wrote {} configurations to {}:", students.len() + 1 + rooms.len(), out.display());
    for room in &manifest.rooms {
        let where_ = if several { format!("room {}'s router ({})", room.name, room.host) } else { "on the router".into() };
        println!(
            "  {:<29} {where_}:   braco router --config {}",
            format!("{}, passwords.txt", room.config),
            out.join(&room.config).display()
        );
    }
    println!(
        "  teacher.json5                 the teacher:     braco topic echo '{}' --config teacher.json5",
        classroom::lab().everything()
    );
    for s in &students {
        let room = if several { format!(" (room {})", rooms[s.room].name) } else { String::new() };
        println!(
            "  {:<29} {}'s PC{room}:  braco launch --config {}.json5 --prefix {}",
            format!("{}.json5", s.name),
            s.name,
            s.name,
            classroom::student(&s.name)?
        );
    }
    match &authority {
        Some(_) => println!(
            "TLS: every link is encrypted, everyone shows a certificate of this classroom ({}), valid {} to {}; a new `init` renews them all",
            manifest.authority,
            &manifest.valid_from[..10],
            &manifest.valid_until[..10]
        ),
        None => println!("plain TCP (--plain): anyone on the lab network can read this classroom's traffic"),
    }
    if !a.page_hosts.is_empty() {
        println!(
            "teach pages: everyone's certificate serves their page over HTTPS as {} (`braco teach --bind 0.0.0.0 --config <you>.json5`); each lab PC's browser trusts ca.pem once",
            a.page_hosts.join(", ")
        );
    }
    println!("the global stop: braco topic pub {} true --type Bool --config teacher.json5", classroom::estop());
    println!("before the lab: braco classroom check {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one() -> [Room; 1] {
        [Room { name: "room".into(), host: "127.0.0.1".into() }]
    }

    #[test]
    fn a_roster_takes_names_and_optional_passwords_and_names_the_line_of_each_problem() {
        let ok = parse_roster("# lab 3\nalice\nbob, s3cret\n\n", "r.txt", &one()).unwrap();
        assert_eq!(ok.len(), 2);
        assert_eq!(ok[1], Student { name: "bob".into(), password: "s3cret".into(), room: 0 });
        assert_eq!(ok[0].password.len(), 12);
        let err = parse_roster("alice\nAlice Smith\nalice\nshared\ncarol,\n[lab9]\nrouter-a\n", "r.txt", &one()).unwrap_err().to_string();
        assert!(err.contains("r.txt:2: `Alice Smith` is not a valid student name"), "{err}");
        assert!(err.contains("r.txt:3: `alice` is on the roster twice"), "{err}");
        assert!(err.contains("r.txt:4: `shared` is reserved"), "{err}");
        assert!(err.contains("r.txt:5: `carol` has an empty password"), "{err}");
        assert!(err.contains("r.txt:6: room `lab9` is not one of the --room options (room)"), "{err}");
        assert!(err.contains("r.txt:7: `router-a` is reserved"), "{err}");
        assert!(parse_roster("# nobody\n", "r.txt", &one()).unwrap_err().to_string().contains("names no student"));
    }

    #[test]
    fn a_roster_puts_students_in_the_room_of_the_heading_before_them() {
        let rooms = [Room { name: "a".into(), host: "10.0.0.1".into() }, Room { name: "b".into(), host: "10.0.1.1".into() }];
        let s = parse_roster("alice\n[b]\nbob\n[a]\ncarol\n", "r.txt", &rooms).unwrap();
        assert_eq!(s.iter().map(|s| (s.name.as_str(), s.room)).collect::<Vec<_>>(), [("alice", 0), ("bob", 1), ("carol", 0)]);
    }

    #[test]
    fn the_router_and_client_configs_are_ones_zenoh_accepts_plain_and_tls() {
        let students = parse_roster("alice\nbob\n", "r", &one()).unwrap();
        let ca = pki::Authority::new("t", time::OffsetDateTime::now_utc(), 1).unwrap();
        let router = ca.router("router-b", &["10.0.0.2".into()]).unwrap();
        let alice = ca.person("alice", &[]).unwrap();
        let login = ("router-b".to_string(), "pw".to_string());
        let peers = ["tls/10.0.0.1:7447".to_string()];
        let names = ["router-a".to_string(), "router-b".to_string()];
        let p = Path::new("/tmp/p.txt");
        for tls in [false, true] {
            let spec = RouterSpec {
                students: &students,
                listen: if tls { "tls/0.0.0.0:7447" } else { "tcp/0.0.0.0:7447" },
                passwords_file: p,
                me: tls.then_some(&login),
                peers: if tls { &peers } else { &[] },
                routers: if tls { &names } else { &[] },
                tls: tls.then(|| Tls { ca: &ca.cert_pem, own: &router }),
            };
            let v = router_config(&spec).unwrap();
            zenoh::Config::from_json5(&serde_json::to_string(&v).unwrap()).expect("zenoh refuses the router config");
            let c = client_config("alice", "pw", &["tls/10.0.0.1:7447".into()], tls.then(|| Tls { ca: &ca.cert_pem, own: &alice }));
            zenoh::Config::from_json5(&serde_json::to_string(&c).unwrap()).expect("zenoh refuses the client config");
        }
    }
}
