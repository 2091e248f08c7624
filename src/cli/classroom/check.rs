//! `braco classroom check DIR`: everything a lab needs from a classroom folder, checked
//! before the students arrive — a configuration for every person on the roster, each
//! certificate signed by this classroom's CA, for the right name, valid today and not about
//! to expire, each router's certificate naming the address the PCs connect to, each key the
//! pair of its certificate, and the secret files readable by their owner only.

use std::path::Path;

use serde_json::Value;
use x509_parser::prelude::*;

use super::{pki, read_config, CheckArgs, Manifest, MANIFEST};

/// What the check found: problems fail it, warnings do not.
#[derive(Default)]
struct Findings {
    problems: Vec<String>,
    warnings: Vec<String>,
}

pub(super) fn run(a: &CheckArgs) -> anyhow::Result<()> {
    let manifest = Manifest::read(&a.dir)?;
    let now = ::time::OffsetDateTime::now_utc();
    let f = check(&a.dir, &manifest, now, a.warn_days);
    for w in &f.warnings {
        println!("warning: {w}");
    }
    let people = manifest.people.len();
    if f.problems.is_empty() {
        let tls = if manifest.tls {
            format!("TLS, certificates of `{}` valid until {}", manifest.authority, manifest.valid_until.get(..10).unwrap_or("?"))
        } else {
            "plain TCP (no certificates: the lab network can read the traffic)".to_string()
        };
        println!("{}: {people} people, {} room(s), {tls}: no problem found", a.dir.display(), manifest.rooms.len());
        return Ok(());
    }
    anyhow::bail!("{} has {} problem(s):\n  {}", a.dir.display(), f.problems.len(), f.problems.join("\n  "))
}

/// A certificate from a `…_base64` setting, or from PEM text.
fn parse_pem(pem: &str) -> anyhow::Result<Vec<u8>> {
    let (_, p) = x509_parser::pem::parse_x509_pem(pem.as_bytes()).map_err(|e| anyhow::anyhow!("not a PEM certificate: {e}"))?;
    Ok(p.contents)
}

fn check(dir: &Path, manifest: &Manifest, now: ::time::OffsetDateTime, warn_days: u32) -> Findings {
    let mut f = Findings::default();
    // The secrets: the password file and every configuration.
    let passwords = dir.join("passwords.txt");
    private(&passwords, &mut f);
    let logins: Vec<String> = std::fs::read_to_string(&passwords)
        .map(|t| t.lines().filter_map(|l| l.split_once(':').map(|(u, _)| u.trim().to_string())).collect())
        .unwrap_or_default();
    let ca_der = match manifest.tls {
        true => match std::fs::read_to_string(dir.join("ca.pem")).map_err(anyhow::Error::from).and_then(|t| parse_pem(&t)) {
            Ok(der) => Some(der),
            Err(e) => {
                f.problems.push(format!("{}: {e:#}", dir.join("ca.pem").display()));
                None
            }
        },
        false => None,
    };
    let ca = ca_der.as_deref().and_then(|d| X509Certificate::from_der(d).ok().map(|(_, c)| c));
    if let Some(ca) = &ca {
        let cn = common_name(ca);
        if cn != manifest.authority {
            f.problems.push(format!("ca.pem is the CA `{cn}`, not this classroom's `{}` ({MANIFEST})", manifest.authority));
        }
    }
    let scheme = if manifest.tls { "tls" } else { "tcp" };
    let endpoint = |host: &str| format!("{scheme}/{host}:{}", manifest.port);
    for room in &manifest.rooms {
        let path = dir.join(&room.config);
        private(&path, &mut f);
        let Some(config) = load(&path, &mut f) else { continue };
        let listen = config.pointer("/listen/endpoints/0").and_then(Value::as_str).unwrap_or("");
        if !listen.starts_with(&format!("{scheme}/")) {
            f.problems.push(format!("{}: listens on `{listen}`, not {scheme}/…", room.config));
        }
        if let Some(ca) = &ca {
            let name = if manifest.rooms.len() > 1 { format!("router-{}", room.name) } else { "router".to_string() };
            let tls = config.pointer("/transport/link/tls").cloned().unwrap_or(Value::Null);
            certificate(&room.config, &tls, "listen", &name, ca, now, warn_days, &mut f, |cert| {
                let names = alt_names(cert);
                (!names.iter().any(|n| n == &room.host)).then(|| {
                    format!(
                        "the router's certificate names {}, not {}, the address the lab PCs connect to: make the classroom again with the router's address",
                        if names.is_empty() { "no address".to_string() } else { names.join(", ") },
                        room.host
                    )
                })
            });
        }
    }
    for person in &manifest.people {
        let path = dir.join(&person.config);
        private(&path, &mut f);
        if !logins.contains(&person.name) {
            f.problems.push(format!("passwords.txt has no login `{}`: the router would refuse {}", person.name, person.config));
        }
        let Some(config) = load(&path, &mut f) else { continue };
        let user = config.pointer("/transport/auth/usrpwd/user").and_then(Value::as_str).unwrap_or("");
        if user != person.name {
            f.problems.push(format!("{}: logs in as `{user}`, not `{}`", person.config, person.name));
        }
        let own = manifest.rooms.iter().find(|r| r.name == person.room).map(|r| endpoint(&r.host));
        let first = config.pointer("/connect/endpoints/0").and_then(Value::as_str).map(str::to_string);
        if own.is_some() && first != own {
            f.problems.push(format!(
                "{}: connects first to {}, not to its room's router {}",
                person.config,
                first.as_deref().unwrap_or("nothing"),
                own.unwrap_or_default()
            ));
        }
        if let Some(ca) = &ca {
            let tls = config.pointer("/transport/link/tls").cloned().unwrap_or(Value::Null);
            certificate(&person.config, &tls, "connect", &person.name, ca, now, warn_days, &mut f, |_| None);
        }
    }
    f
}

fn load(path: &Path, f: &mut Findings) -> Option<Value> {
    match read_config(path) {
        Ok(v) => Some(v),
        Err(e) => {
            f.problems.push(format!("{e:#}"));
            None
        }
    }
}

fn common_name(cert: &X509Certificate<'_>) -> String {
    cert.subject().iter_common_name().next().and_then(|c| c.as_str().ok()).unwrap_or("").to_string()
}

fn alt_names(cert: &X509Certificate<'_>) -> Vec<String> {
    let Ok(Some(san)) = cert.subject_alternative_name() else { return Vec::new() };
    san.value
        .general_names
        .iter()
        .filter_map(|n| match n {
            GeneralName::DNSName(d) => Some(d.to_string()),
            GeneralName::IPAddress(b) if b.len() == 4 => Some(std::net::Ipv4Addr::new(b[0], b[1], b[2], b[3]).to_string()),
            GeneralName::IPAddress(b) if b.len() == 16 => <[u8; 16]>::try_from(*b).ok().map(|a| std::net::Ipv6Addr::from(a).to_string()),
            _ => None,
        })
        .collect()
}

/// Checks the certificate of one configuration (`side`: `listen` or `connect`).
#[allow(clippy::too_many_arguments)] // one call per kind of file; a struct would only rename them
fn certificate(
    file: &str,
    tls: &Value,
    side: &str,
    name: &str,
    ca: &X509Certificate<'_>,
    now: ::time::OffsetDateTime,
    warn_days: u32,
    f: &mut Findings,
    extra: impl Fn(&X509Certificate<'_>) -> Option<String>,
) {
    let get = |key: &str| tls.get(key).and_then(Value::as_str).map(pki::unbase64);
    match get("root_ca_certificate_base64") {
        Some(Ok(pem)) => match parse_pem(&pem) {
            Ok(der) if der == ca.as_ref() => {}
            Ok(der) => {
                let other = X509Certificate::from_der(&der).map(|(_, c)| common_name(&c)).unwrap_or_default();
                f.problems.push(format!(
                    "{file}: trusts the CA `{other}`, not this classroom's `{}`: it is from another classroom, or from an earlier `init`",
                    common_name(ca)
                ));
            }
            Err(e) => f.problems.push(format!("{file}: root_ca_certificate_base64: {e:#}")),
        },
        Some(Err(e)) => f.problems.push(format!("{file}: root_ca_certificate_base64: {e:#}")),
        None => f.problems.push(format!("{file}: no CA to trust (transport/link/tls/root_ca_certificate_base64)")),
    }
    let (cert_pem, key_pem) = match (get(&format!("{side}_certificate_base64")), get(&format!("{side}_private_key_base64"))) {
        (Some(Ok(c)), Some(Ok(k))) => (c, k),
        _ => {
            f.problems.push(format!(
                "{file}: no certificate and key of its own (transport/link/tls/{side}_certificate_base64, …_private_key_base64)"
            ));
            return;
        }
    };
    let der = match parse_pem(&cert_pem) {
        Ok(d) => d,
        Err(e) => return f.problems.push(format!("{file}: its certificate: {e:#}")),
    };
    let cert = match X509Certificate::from_der(&der) {
        Ok((_, c)) => c,
        Err(e) => return f.problems.push(format!("{file}: its certificate does not parse: {e}")),
    };
    if cert.verify_signature(Some(ca.public_key())).is_err() {
        f.problems.push(format!("{file}: its certificate is not signed by this classroom's CA `{}`", common_name(ca)));
    }
    let cn = common_name(&cert);
    if cn != name {
        f.problems.push(format!("{file}: its certificate is `{cn}`'s, not `{name}`'s: the router's rules would not be {name}'s"));
    }
    let validity = cert.validity();
    let (from, until) = (validity.not_before.to_datetime(), validity.not_after.to_datetime());
    let day = |t: ::time::OffsetDateTime| t.date().to_string();
    if now < from {
        f.problems.push(format!("{file}: its certificate is valid only from {} (init --start)", day(from)));
    } else if now > until {
        f.problems
            .push(format!("{file}: its certificate expired on {}: renew the classroom with a new `braco classroom init`", day(until)));
    } else if until - now < ::time::Duration::days(i64::from(warn_days)) {
        f.warnings.push(format!("{file}: its certificate expires on {} (in {} days)", day(until), (until - now).whole_days()));
    }
    match rcgen::KeyPair::from_pem(&key_pem) {
        Ok(k) if rcgen::PublicKeyData::der_bytes(&k) == &*cert.public_key().subject_public_key.data => {}
        Ok(_) => f.problems.push(format!("{file}: its private key is not the key of its certificate")),
        Err(e) => f.problems.push(format!("{file}: its private key does not parse: {e}")),
    }
    if let Some(p) = extra(&cert) {
        f.problems.push(format!("{file}: {p}"));
    }
}

/// A secret file must be readable by its owner only.
fn private(path: &Path, f: &mut Findings) {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(_) => return f.problems.push(format!("{} is missing", path.display())),
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = meta.permissions().mode() & 0o777;
        if mode & 0o077 != 0 {
            f.problems.push(format!(
                "{} can be read by others (mode {mode:03o}): it holds a password or a key; `chmod 600 {}`",
                path.display(),
                path.display()
            ));
        }
    }
    #[cfg(not(unix))]
    drop(meta);
}
