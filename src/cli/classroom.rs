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
//!
//! Several rooms (`--room a=HOST --room b=HOST`): one router per room, each with the same
//! rules and passwords, linked to the rooms before it (`router-b` connects to `router-a`),
//! so that the teacher in one room reads every room. Each router checks its own users: a
//! student's writes are refused where they enter, so the rules hold across the link, which
//! carries `lab/**` between routers that authenticate as `router-<room>`. A student's PC
//! connects to its room's router, and to the others if that one is down.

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
/// A room's router logs in to the other routers as `router-<room>`.
const ROUTER_USER: &str = "router-";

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
    #[arg(long, default_value = "127.0.0.1", conflicts_with = "room")]
    pub router_host: String,
    /// A room with its own router, `NAME=HOST` (repeatable): the roster's `[NAME]` lines say
    /// who sits where (before any, the first room).
    #[arg(long, value_name = "NAME=HOST")]
    pub room: Vec<String>,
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
    /// The room (its index in `rooms`).
    pub room: usize,
}

/// A room and its router's address as the lab PCs reach it.
#[derive(Debug, Clone, PartialEq)]
pub struct Room {
    pub name: String,
    pub host: String,
}

/// Reads a roster, naming the line of every problem. `[ROOM]` lines put the students after
/// them in that room (one of `rooms`).
pub fn parse_roster(text: &str, origin: &str, rooms: &[Room]) -> anyhow::Result<Vec<Student>> {
    let mut students = Vec::new();
    let mut seen = BTreeSet::new();
    let mut problems = Vec::new();
    let mut room = 0;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            match rooms.iter().position(|r| r.name == name.trim()) {
                Some(r) => room = r,
                None => problems.push(format!(
                    "{origin}:{}: room `{}` is not one of the --room options ({})",
                    i + 1,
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

/// The router's configuration: listen, authentication, access control; `peers`: the other
/// routers it connects to, `routers`: every room's router login (the link between rooms).
pub fn router_config(students: &[Student], listen: &str, passwords_file: &Path, me: &str, peers: &[String], routers: &[String]) -> Value {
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
    ];
    let mut subjects = vec![json!({ "id": "teacher", "usernames": ["teacher"] })];
    let mut policies = vec![
        json!({ "id": "teacher", "rules": ["shared-read-in", "shared-read-out", "estop-listen", "estop-hear", "estop-send", "estop-subscribers", "teacher-own", "teacher-read-in", "teacher-read-out"], "subjects": ["teacher"] }),
    ];
    if !routers.is_empty() {
        // Between rooms, everything of the lab: each router filters its own users already.
        rules.push(rule("rooms-link", ALL, &["ingress", "egress"], &[format!("{LAB}/**")]));
        subjects.push(json!({ "id": "routers", "usernames": routers }));
        policies.push(json!({ "id": "routers", "rules": ["rooms-link"], "subjects": ["routers"] }));
    }
    for s in students {
        let own = format!("own-{}", s.name);
        rules.push(rule(&own, ALL, &["ingress", "egress"], &[format!("{LAB}/{}/**", s.name)]));
        subjects.push(json!({ "id": s.name, "usernames": [s.name] }));
        policies.push(json!({ "id": s.name, "rules": [own, "shared-read-in", "shared-read-out", "estop-listen", "estop-hear"], "subjects": [s.name] }));
    }
    let (user, password) = match me.split_once(':') {
        Some((u, p)) => (u.to_string(), p.to_string()),
        None => ("router".to_string(), new_password()),
    };
    json!({
        "mode": "router",
        "listen": { "endpoints": [listen] },
        "connect": { "endpoints": peers },
        // Students join through the router only; see the module docs.
        "scouting": { "multicast": { "enabled": false } },
        "transport": { "auth": { "usrpwd": { "user": user, "password": password, "dictionary_file": passwords_file.display().to_string() } } },
        "access_control": {
            "enabled": true,
            "default_permission": "deny",
            "rules": rules,
            "subjects": subjects,
            "policies": policies,
        },
    })
}

/// A lab PC's configuration: client mode, the routers' endpoints (its room's first), its
/// credentials.
pub fn client_config(user: &str, password: &str, routers: &[String]) -> Value {
    json!({
        "mode": "client",
        "connect": { "endpoints": routers },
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

pub fn run(command: ClassroomCommand) -> anyhow::Result<()> {
    let ClassroomCommand::Init(a) = command;
    let rooms = rooms(&a)?;
    let text = std::fs::read_to_string(&a.roster).with_context(|| format!("cannot read the roster {}", a.roster.display()))?;
    let students = parse_roster(&text, &a.roster.display().to_string(), &rooms)?;
    let port = a
        .listen
        .rsplit(':')
        .next()
        .filter(|p| p.parse::<u16>().is_ok())
        .with_context(|| format!("--listen `{}` has no port; write it as tcp/0.0.0.0:7447", a.listen))?;
    let endpoint = |r: &Room| format!("tcp/{}:{port}", r.host);
    // A PC in room `i`: its room's router first, then the others.
    let routers_for = |i: usize| -> Vec<String> {
        std::iter::once(&rooms[i]).chain(rooms.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, r)| r)).map(endpoint).collect()
    };
    if a.out.join("passwords.txt").exists() && !a.force {
        anyhow::bail!(
            "{} already holds a classroom (passwords.txt): writing it again would give everyone new passwords; use --force to overwrite it, or another --out",
            a.out.display()
        );
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let out = a.out.canonicalize()?;
    let teacher = Student { name: "teacher".into(), password: new_password(), room: 0 };
    let several = rooms.len() > 1;
    let router_logins: Vec<(String, String)> =
        if several { rooms.iter().map(|r| (format!("{ROUTER_USER}{}", r.name), new_password())).collect() } else { Vec::new() };
    let passwords = out.join("passwords.txt");
    let mut dict = String::new();
    for s in students.iter().chain(std::iter::once(&teacher)) {
        let _ = writeln!(dict, "{}:{}", s.name, s.password);
    }
    for (u, p) in &router_logins {
        let _ = writeln!(dict, "{u}:{p}");
    }
    std::fs::write(&passwords, dict).with_context(|| format!("cannot write {}", passwords.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&passwords, std::fs::Permissions::from_mode(0o600))?;
    }
    let users: Vec<String> = router_logins.iter().map(|(u, _)| u.clone()).collect();
    let mut router_files = Vec::new();
    for (i, room) in rooms.iter().enumerate() {
        let file = if several { out.join(format!("router-{}.json5", room.name)) } else { out.join("router.json5") };
        let me = router_logins.get(i).map(|(u, p)| format!("{u}:{p}")).unwrap_or_default();
        // Each room's router links to the rooms before it: one link per pair.
        let peers: Vec<String> = rooms[..i].iter().map(endpoint).collect();
        let here = if several { format!(" (room {}, at {})", room.name, room.host) } else { String::new() };
        write_json5(
            &file,
            &format!("The braco classroom router{here}: `braco router --config {}`.\nEach student may write only under {LAB}/<student>/**; the teacher reads {LAB}/** and sends {LAB}/estop.", file.display()),
            &router_config(&students, &a.listen, &passwords, &me, &peers, &users),
        )?;
        router_files.push(file);
    }
    for s in students.iter().chain(std::iter::once(&teacher)) {
        write_json5(
            &out.join(format!("{}.json5", s.name)),
            &format!(
                "{}'s lab PC: `braco launch --config {}.json5 --prefix {LAB}/{}`. Keep it private: it holds the password.",
                s.name, s.name, s.name
            ),
            &client_config(&s.name, &s.password, &routers_for(s.room)),
        )?;
    }
    println!("wrote {} configurations to {}:", students.len() + 1 + rooms.len(), out.display());
    for (room, file) in rooms.iter().zip(&router_files) {
        let name = file.file_name().map(|f| f.to_string_lossy().to_string()).unwrap_or_default();
        let where_ = if several { format!("room {}'s router ({})", room.name, room.host) } else { "on the router".into() };
        println!("  {:<29} {where_}:   braco router --config {}", format!("{name}, passwords.txt"), file.display());
    }
    println!("  teacher.json5                 the teacher:     braco topic echo '{LAB}/**' --config teacher.json5");
    for s in &students {
        let room = if several { format!(" (room {})", rooms[s.room].name) } else { String::new() };
        println!(
            "  {:<29} {}'s PC{room}:  braco launch --config {}.json5 --prefix {LAB}/{}",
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
        let one = [Room { name: "room".into(), host: "127.0.0.1".into() }];
        let ok = parse_roster("# lab 3\nalice\nbob, s3cret\n\n", "r.txt", &one).unwrap();
        assert_eq!(ok.len(), 2);
        assert_eq!(ok[1], Student { name: "bob".into(), password: "s3cret".into(), room: 0 });
        assert_eq!(ok[0].password.len(), 12);
        let err = parse_roster("alice\nAlice Smith\nalice\nshared\ncarol,\n[lab9]\n", "r.txt", &one).unwrap_err().to_string();
        assert!(err.contains("r.txt:2: `Alice Smith` is not a valid student name"), "{err}");
        assert!(err.contains("r.txt:3: `alice` is on the roster twice"), "{err}");
        assert!(err.contains("r.txt:4: `shared` is reserved"), "{err}");
        assert!(err.contains("r.txt:5: `carol` has an empty password"), "{err}");
        assert!(err.contains("r.txt:6: room `lab9` is not one of the --room options (room)"), "{err}");
        assert!(parse_roster("# nobody\n", "r.txt", &one).unwrap_err().to_string().contains("names no student"));
    }

    #[test]
    fn a_roster_puts_students_in_the_room_of_the_heading_before_them() {
        let rooms = [Room { name: "a".into(), host: "10.0.0.1".into() }, Room { name: "b".into(), host: "10.0.1.1".into() }];
        let s = parse_roster("alice\n[b]\nbob\n[a]\ncarol\n", "r.txt", &rooms).unwrap();
        assert_eq!(s.iter().map(|s| (s.name.as_str(), s.room)).collect::<Vec<_>>(), [("alice", 0), ("bob", 1), ("carol", 0)]);
    }

    #[test]
    fn the_router_config_is_one_zenoh_accepts() {
        let one = [Room { name: "room".into(), host: "127.0.0.1".into() }];
        let students = parse_roster("alice\nbob\n", "r", &one).unwrap();
        let v = router_config(&students, "tcp/0.0.0.0:7447", Path::new("/tmp/p.txt"), "", &[], &[]);
        let text = serde_json::to_string(&v).unwrap();
        zenoh::Config::from_json5(&text).expect("zenoh refuses the router config");
        let linked = router_config(&students, "tcp/0.0.0.0:7447", Path::new("/tmp/p.txt"), "router-b:pw", &["tcp/10.0.0.1:7447".into()], &["router-a".into(), "router-b".into()]);
        zenoh::Config::from_json5(&serde_json::to_string(&linked).unwrap()).expect("zenoh refuses a linked router config");
        let c = client_config("alice", "pw", &["tcp/10.0.0.1:7447".into(), "tcp/10.0.1.1:7447".into()]);
        zenoh::Config::from_json5(&serde_json::to_string(&c).unwrap()).expect("zenoh refuses the client config");
    }
}
