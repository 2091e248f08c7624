//! The HTTP side: the page's files, rerun's web viewer under `/viewer/`, and a small JSON API
//! that the page polls (`GET /api/state`, ten times a second) and posts its actions to.
//!
//! Polling instead of a stream: every request stands alone, so a page reconnects by itself
//! when braco restarts, a closed tab leaves nothing open, and any proxy passes it.
//!
//! | request | does |
//! |---|---|
//! | `GET /api/robot?ns=NS` | the arm: joints, limits, controllers, grippers, DH table, solver |
//! | `GET /api/state?ns=NS&page=ID` | the [`Snapshot`](crate::panel::Snapshot) |
//! | `GET /api/arms` | every arm this server watches, with its summary (the teacher's list) |
//! | `POST /api/joint` `{name, position}` | one joint's controller command |
//! | `POST /api/move` `{position: [...]}` | `fk/goal` |
//! | `POST /api/home` | `fk/goal` to home |
//! | `POST /api/solve` `{position, rpy?}` | `ik/solve`: every branch, each FK-checked |
//! | `POST /api/move_to` `{position, rpy?}` | `ik/goal` |
//! | `POST /api/gripper` `{controller, position}` | the gripper's command |
//! | `POST /api/estop` `{engaged}` | `P/estop` |
//!
//! A refused action answers 400 (403 on a read-only page) with `{"error": "..."}`, the text
//! the page shows.

use std::{collections::BTreeMap, io::Read, sync::Arc};

use serde_json::{json, Value};

use crate::{
    access::{self, Access},
    arm::quaternion_of_rpy,
    panel::{Panel, PanelError},
};

/// A file the server hands out as it is.
#[derive(Debug, Clone)]
pub struct StaticFile {
    /// Its path under the server's root, without the leading `/`.
    pub path: String,
    /// Its `Content-Type`.
    pub content_type: String,
    /// Its bytes.
    pub bytes: Arc<Vec<u8>>,
}

/// The page itself: plain HTML, CSS and JavaScript, in the binary.
const PAGE: &[(&str, &str, &str)] = &[
    ("", "text/html; charset=utf-8", include_str!("../assets/index.html")),
    ("teach.js", "text/javascript; charset=utf-8", include_str!("../assets/teach.js")),
    ("teach.css", "text/css; charset=utf-8", include_str!("../assets/teach.css")),
];

/// The largest request body taken (a JSON action is a few hundred bytes).
const MAX_BODY: u64 = 64 * 1024;

/// What the request handlers share.
pub(crate) struct Site {
    pub panels: BTreeMap<String, Arc<Panel>>,
    /// The arm a request without `ns` is about.
    pub default: String,
    pub files: BTreeMap<String, StaticFile>,
    /// The port of the recording's gRPC server, for the viewer's `?url=`; none without a viewer.
    pub viewer_grpc_port: Option<u16>,
    /// Changes at every start: a page that sees it change reloads its viewer.
    pub boot: String,
    pub runtime: tokio::runtime::Handle,
    /// A teacher's server: the index lists the arms.
    pub teacher: bool,
    pub access: Access,
    /// Where it listens (its own `Host`).
    pub bind: std::net::SocketAddr,
}

/// A request header's value.
fn header<'r>(request: &'r tiny_http::Request, name: &str) -> Option<&'r str> {
    request.headers().iter().find(|h| h.field.as_str().as_str().eq_ignore_ascii_case(name)).map(|h| h.value.as_str())
}

fn respond_json(request: tiny_http::Request, status: u16, body: &Value) {
    let header = tiny_http::Header::from_bytes("Content-Type", "application/json").expect("a valid header");
    let no_cache = tiny_http::Header::from_bytes("Cache-Control", "no-store").expect("a valid header");
    let response = tiny_http::Response::from_string(body.to_string()).with_status_code(status).with_header(header).with_header(no_cache);
    sent(request.respond(response));
}

/// A response that could not be written: the page went away mid-answer; it asks again.
fn sent(result: std::io::Result<()>) {
    if let Err(e) = result {
        tracing::debug!("teach page: an answer was not delivered: {e}");
    }
}

fn respond_error(request: tiny_http::Request, status: u16, message: &str) {
    respond_json(request, status, &json!({"error": message}));
}

/// `?a=1&b=x` → map (the form encoding browsers write: `%XX`, `+` for a space).
fn query(url: &str) -> BTreeMap<String, String> {
    let Some((_, q)) = url.split_once('?') else { return BTreeMap::new() };
    form_urlencoded::parse(q.as_bytes()).into_owned().collect()
}

impl Site {
    pub(crate) fn page_files() -> Vec<StaticFile> {
        PAGE.iter()
            .map(|(path, ct, text)| StaticFile {
                path: path.to_string(),
                content_type: ct.to_string(),
                bytes: Arc::new(text.as_bytes().to_vec()),
            })
            .collect()
    }

    /// Answers one request.
    pub(crate) fn handle(&self, mut request: tiny_http::Request) {
        let url = request.url().to_string();
        let path = url.split('?').next().unwrap_or("").trim_start_matches('/').to_string();
        let q = query(&url);
        let method = request.method().clone();
        let host = header(&request, "Host").unwrap_or("").to_string();
        if !self.access.host_allowed(&host, self.bind) {
            let why = format!("this page is not `{host}`: open it by its own address (or name it with `--host`)");
            return respond_error(request, 403, &why);
        }
        if let Some(api) = path.strip_prefix("api/") {
            let carried = Access::carried(header(&request, "Cookie"), header(&request, "Authorization"));
            let post = method == tiny_http::Method::Post;
            if let Err(d) = self.access.check_api(carried, post, header(&request, "Content-Type"), header(&request, "Origin"), &host, false)
            {
                return respond_error(request, d.status, &d.why);
            }
            let ns = q.get("ns").cloned().unwrap_or_else(|| self.default.clone());
            if api == "arms" {
                return respond_json(request, 200, &self.arms());
            }
            let Some(panel) = self.panels.get(&ns).cloned() else {
                let known: Vec<&str> = self.panels.keys().map(String::as_str).collect();
                return respond_error(request, 404, &format!("no arm `{ns}` here; this page serves: {}", known.join(", ")));
            };
            let body = match method {
                tiny_http::Method::Post => {
                    let mut text = String::new();
                    if let Err(e) = request.as_reader().take(MAX_BODY).read_to_string(&mut text) {
                        return respond_error(request, 400, &format!("the request's body: {e}"));
                    }
                    if text.trim().is_empty() {
                        Value::Null
                    } else {
                        match serde_json::from_str(&text) {
                            Ok(v) => v,
                            Err(e) => return respond_error(request, 400, &format!("the request's body is not JSON: {e}")),
                        }
                    }
                }
                _ => Value::Null,
            };
            return match (&method, api) {
                (tiny_http::Method::Get, "robot") => respond_json(request, 200, &self.robot(&panel)),
                (tiny_http::Method::Get, "state") => {
                    let page = q.get("page").cloned().unwrap_or_default();
                    let mut v = serde_json::to_value(panel.snapshot(&page)).unwrap_or(Value::Null);
                    v["boot"] = json!(self.boot);
                    respond_json(request, 200, &v)
                }
                (tiny_http::Method::Post, action) => match self.runtime.block_on(act(&panel, action, &body)) {
                    Ok(v) => respond_json(request, 200, &v),
                    Err(PanelError::Refused(crate::arm::Refused::ReadOnly { namespace })) => {
                        respond_error(request, 403, &crate::arm::Refused::ReadOnly { namespace }.to_string())
                    }
                    Err(e) => respond_error(request, 400, &e.to_string()),
                },
                _ => respond_error(request, 404, &format!("no {method} /api/{api}")),
            };
        }
        let file = self.files.get(&path).or_else(|| self.files.get(&format!("{path}index.html")));
        match file {
            Some(f) => {
                let content_type = tiny_http::Header::from_bytes("Content-Type", f.content_type.as_bytes()).expect("a valid header");
                let mut response = tiny_http::Response::from_data(f.bytes.as_ref().clone()).with_header(content_type);
                // The printed URL's token becomes the page's cookie, for this origin only.
                if let Some(t) = q.get("token").filter(|t| self.access.is_token(t)) {
                    let cookie = format!("{}={t}; HttpOnly; SameSite=Strict; Path=/", access::COOKIE);
                    response =
                        response.with_header(tiny_http::Header::from_bytes("Set-Cookie", cookie.as_bytes()).expect("a valid header"));
                }
                sent(request.respond(response));
            }
            None if path.starts_with("viewer") && !self.files.keys().any(|k| k.starts_with("viewer/")) => {
                respond_error(request, 404, "this braco was built without rerun's web viewer (the `logger` feature)")
            }
            None => respond_error(request, 404, &format!("no /{path} here")),
        }
    }

    fn robot(&self, panel: &Panel) -> Value {
        let arm = panel.arm();
        json!({
            "robot": arm.robot(),
            "namespace": panel.namespace().as_str(),
            "dof": arm.dof(),
            "joints": arm.joints(),
            "grippers": arm.grippers(),
            "dh": arm.dh(),
            "solver": arm.solver(),
            "drives": panel.drives(),
            "teacher": self.teacher,
            "viewer_grpc_port": self.viewer_grpc_port,
            "boot": self.boot,
        })
    }

    /// The teacher's list: each arm, whether it is alive, its last goal and result.
    fn arms(&self) -> Value {
        let arms: Vec<Value> = self
            .panels
            .iter()
            .map(|(ns, p)| {
                let s = p.snapshot("");
                json!({"namespace": ns, "alive": s.moving_data, "nodes": s.nodes, "last_goal": s.last_goal, "last_result": s.last_result, "estop": s.estop})
            })
            .collect();
        json!({"arms": arms, "teacher": self.teacher})
    }
}

fn number(v: &Value, what: &str) -> Result<f64, PanelError> {
    v.as_f64().ok_or_else(|| crate::arm::Refused::NotANumber { what: what.to_string(), value: v.to_string() }.into())
}

fn numbers(v: &Value, what: &str) -> Result<Vec<f64>, PanelError> {
    match v.as_array() {
        Some(a) => a.iter().enumerate().map(|(i, x)| number(x, &format!("{what}[{i}]"))).collect(),
        None => Err(PanelError::Refused(crate::arm::Refused::NotANumber { what: what.to_string(), value: v.to_string() })),
    }
}

fn target(body: &Value) -> Result<([f64; 3], Option<[f64; 4]>), PanelError> {
    let p = numbers(&body["position"], "position")?;
    let p: [f64; 3] =
        p.try_into().map_err(|p: Vec<f64>| PanelError::Network(format!("a target has 3 coordinates (x, y, z in m), not {}", p.len())))?;
    let orientation = match &body["rpy"] {
        Value::Null => None,
        rpy => {
            let r = numbers(rpy, "rpy")?;
            let r: [f64; 3] = r
                .try_into()
                .map_err(|r: Vec<f64>| PanelError::Network(format!("an orientation is roll, pitch, yaw (rad), not {} numbers", r.len())))?;
            Some(quaternion_of_rpy(r))
        }
    };
    Ok((p, orientation))
}

async fn act(panel: &Panel, action: &str, body: &Value) -> Result<Value, PanelError> {
    match action {
        "joint" => {
            let name = body["name"].as_str().unwrap_or_default();
            panel.set_joint(name, number(&body["position"], name)?).await
        }
        "move" => panel.move_joints(&numbers(&body["position"], "position")?, "joints").await,
        "home" => panel.home().await,
        "solve" => {
            let (p, o) = target(body)?;
            panel.solve(p, o).await
        }
        "move_to" => {
            let (p, o) = target(body)?;
            panel.move_to(p, o).await
        }
        "branch" => panel.move_joints(&numbers(&body["position"], "position")?, "branch").await,
        "gripper" => {
            let c = body["controller"].as_str().unwrap_or_default();
            panel.gripper(c, number(&body["position"], c)?).await
        }
        "estop" => panel.estop(body["engaged"].as_bool().unwrap_or(true)).await,
        other => Err(PanelError::Network(format!(
            "no action `{other}`; the page's actions are joint, move, home, solve, move_to, branch, gripper, estop"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_query_string_is_split_and_percent_decoded() {
        let q = query("/api/state?ns=lab%2Falice%2Farm_model&page=a+b&flag");
        assert_eq!(q["ns"], "lab/alice/arm_model");
        assert_eq!(q["page"], "a b");
        assert_eq!(q["flag"], "");
        assert_eq!(query("/?a=100%")["a"], "100%");
        assert_eq!(query("/?a=%zz")["a"], "%zz");
    }
}
