//! Who may drive the arm behind the page: as Jupyter does, a random token per server in the
//! URL braco prints (`http://127.0.0.1:8080/?token=…`), kept by the page as a cookie for its
//! own origin (`HttpOnly`, `SameSite=Strict`); and only same-origin actions.
//!
//! - Every request's `Host` must name the server: its own address, `localhost`, an IP literal
//!   when it listens on every interface, or a name given with `--host`. A DNS-rebinding page
//!   (a name that resolves to this machine) is refused.
//! - Every `/api/` request carries the token (the cookie, or `Authorization: token T` for a
//!   script), or answers 401 and changes nothing. Over HTTPS ([`crate::tls`]), a client
//!   certificate of the classroom in the page owner's name stands for the token.
//! - An action (`POST /api/…`) is taken only with `Content-Type: application/json` (a
//!   cross-site "simple" POST, `text/plain`, needs no preflight: refused, 415) and an `Origin`,
//!   where the browser sends one, equal to the page's own (else 403).

use std::net::{IpAddr, SocketAddr};

/// The cookie the page keeps its token in.
pub const COOKIE: &str = "braco_token";

/// The server's rules.
#[derive(Clone)]
pub struct Access {
    /// The token every `/api/` request must carry; none: `--no-token` (loopback only).
    pub token: Option<String>,
    /// Host names the page may be reached by, besides its address and `localhost`.
    pub hosts: Vec<String>,
}

impl std::fmt::Debug for Access {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never the token itself.
        f.debug_struct("Access").field("token", &self.token.as_ref().map(|_| "…")).field("hosts", &self.hosts).finish()
    }
}

/// A request refused, with its status and the words the page (or a script) shows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Denied {
    pub(crate) status: u16,
    pub(crate) why: String,
}

/// A random token: 128 bits from a cryptographic generator seeded by the operating system, as hex.
pub fn new_token() -> String {
    let bytes: [u8; 16] = rand::random();
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Compares without stopping at the first difference (no timing hint of how much matched).
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

impl Access {
    /// Whether `host` (a `Host` header, with or without its port) names a server bound at
    /// `bind`.
    pub(crate) fn host_allowed(&self, host: &str, bind: SocketAddr) -> bool {
        let name = match host.strip_prefix('[') {
            Some(v6) => v6.split(']').next().unwrap_or(""),
            None => host.rsplit_once(':').map_or(host, |(n, port)| if port.chars().all(|c| c.is_ascii_digit()) { n } else { host }),
        };
        if name.eq_ignore_ascii_case("localhost") || self.hosts.iter().any(|h| h.eq_ignore_ascii_case(name)) {
            return true;
        }
        match name.parse::<IpAddr>() {
            // An address is no rebinding: an attacker's name would be a name.
            Ok(ip) => bind.ip().is_unspecified() || ip == bind.ip() || ip.is_loopback() && bind.ip().is_loopback(),
            Err(_) => false,
        }
    }

    /// The token a request carries: its cookie, or `Authorization: token T`.
    pub(crate) fn carried<'r>(cookie: Option<&'r str>, authorization: Option<&'r str>) -> Option<&'r str> {
        let from_cookie =
            cookie.and_then(|c| c.split(';').map(str::trim).find_map(|kv| kv.strip_prefix(COOKIE).and_then(|rest| rest.strip_prefix('='))));
        from_cookie.or_else(|| authorization.and_then(|a| a.trim().strip_prefix("token ")).map(str::trim))
    }

    /// Whether an `/api/` request may go on: the token (or, over HTTPS, the owner's client
    /// certificate: `by_certificate`), then for an action its type and origin.
    #[allow(clippy::too_many_arguments)] // each is one header or fact of the request
    pub(crate) fn check_api(
        &self,
        carried: Option<&str>,
        by_certificate: bool,
        post: bool,
        content_type: Option<&str>,
        origin: Option<&str>,
        host: &str,
        tls: bool,
    ) -> Result<(), Denied> {
        if let Some(token) = self.token.as_ref().filter(|_| !by_certificate) {
            match carried {
                Some(t) if same(t, token) => {}
                Some(_) => {
                    return Err(Denied {
                        status: 401,
                        why: "a wrong token: open the page through the URL braco printed (…/?token=…)".into(),
                    })
                }
                None => {
                    return Err(Denied {
                        status: 401,
                        why: "no token: open the page through the URL braco printed (…/?token=…), or send `Authorization: token …`".into(),
                    })
                }
            }
        }
        if post {
            let json = content_type.is_some_and(|t| t.split(';').next().unwrap_or("").trim().eq_ignore_ascii_case("application/json"));
            if !json {
                return Err(Denied { status: 415, why: "an action takes `Content-Type: application/json`; nothing was sent".into() });
            }
            let own = format!("{}://{host}", if tls { "https" } else { "http" });
            if let Some(o) = origin.filter(|o| !o.eq_ignore_ascii_case(&own)) {
                return Err(Denied { status: 403, why: format!("an action from another page (`{o}`, not `{own}`); nothing was sent") });
            }
        }
        Ok(())
    }

    /// Whether a page's `?token=` is this server's (then the page gets it as its cookie).
    pub(crate) fn is_token(&self, given: &str) -> bool {
        self.token.as_deref().is_some_and(|t| same(t, given))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn access() -> Access {
        Access { token: Some("abc123".into()), hosts: vec!["lab-pc-7".into()] }
    }

    #[test]
    fn only_the_server_s_own_names_pass_the_host_check() {
        let a = access();
        let local: SocketAddr = "127.0.0.1:8080".parse().unwrap();
        assert!(a.host_allowed("127.0.0.1:8080", local) && a.host_allowed("localhost:8080", local) && a.host_allowed("[::1]:8080", local));
        assert!(a.host_allowed("lab-pc-7:8080", local), "a name given with --host");
        assert!(!a.host_allowed("evil.example:8080", local), "a rebinding name");
        assert!(!a.host_allowed("10.0.0.5:8080", local), "another address of a loopback-bound page");
        let any: SocketAddr = "0.0.0.0:8080".parse().unwrap();
        assert!(a.host_allowed("10.0.0.5:8080", any) && !a.host_allowed("attacker.example", any));
    }

    #[test]
    fn an_api_request_needs_the_token_and_an_action_json_from_its_own_origin() {
        let a = access();
        let host = "127.0.0.1:8080";
        let ok = |c, post, t, o| a.check_api(c, false, post, t, o, host, false);
        assert_eq!(ok(None, false, None, None).unwrap_err().status, 401);
        assert_eq!(ok(Some("abc12"), false, None, None).unwrap_err().status, 401);
        assert!(ok(Some("abc123"), false, None, None).is_ok());
        assert_eq!(ok(Some("abc123"), true, Some("text/plain"), None).unwrap_err().status, 415);
        assert_eq!(ok(Some("abc123"), true, Some("application/json"), Some("http://evil.example")).unwrap_err().status, 403);
        assert!(ok(Some("abc123"), true, Some("application/json; charset=utf-8"), Some("http://127.0.0.1:8080")).is_ok());
        assert!(ok(Some("abc123"), true, Some("application/json"), None).is_ok(), "a script sends no Origin");
        assert_eq!(Access::carried(Some("x=1; braco_token=abc123"), None), Some("abc123"));
        assert_eq!(Access::carried(None, Some("token abc123")), Some("abc123"));
        let open = Access { token: None, hosts: vec![] };
        assert!(open.check_api(None, false, false, None, None, host, false).is_ok(), "--no-token");
        // Over HTTPS, the page's owner's client certificate stands for the token; an action
        // still takes JSON from the page's own (https) origin.
        let https = |c, cert, o| a.check_api(c, cert, true, Some("application/json"), o, host, true);
        assert!(https(None, true, None).is_ok());
        assert_eq!(https(None, false, None).unwrap_err().status, 401);
        assert_eq!(https(None, true, Some("http://127.0.0.1:8080")).unwrap_err().status, 403, "the page's origin is https");
        assert!(https(None, true, Some("https://127.0.0.1:8080")).is_ok());
    }
}
