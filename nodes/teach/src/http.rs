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
//! | `GET /api/report` | the teacher's: the class's report page (`braco grade report DIR`) |
//! | `POST /api/joint` `{name, position}` | one joint's controller command |
//! | `POST /api/move` `{position: [...]}` | `fk/goal` |
//! | `POST /api/home` | `fk/goal` to home |
//! | `POST /api/solve` `{position, rpy?}` | `ik/solve`: every branch, each FK-checked |
//! | `POST /api/move_to` `{position, rpy?}` | `ik/goal` |
//! | `POST /api/plan` `{position: [...]}` | `plan/goal` to joints |
//! | `POST /api/plan_to` `{position, rpy?}` | `plan/goal` to a tip target |
//! | `POST /api/gripper` `{controller, position}` | the gripper's command |
//! | `POST /api/estop` `{engaged}` | `P/estop` |
//!
//! A refused action answers 400 (403 on a read-only page) with `{"error": "..."}`, the text
//! the page shows.
//!
//! Every request is bounded, so that no client holds the page from others:
//! - its request line and headers within [`HEADER_TIMEOUT`] and [`MAX_HEADERS`] bytes (else
//!   the connection is closed; hyper answers a header too large with 431);
//! - its body within [`BODY_TIMEOUT`] (else 408) and [`MAX_BODY`] bytes (else 413); a body
//!   that is not JSON answers 400;
//! - at most [`MAX_CONNECTIONS`] connections at once; one more is closed at once. A
//!   connection is a task, not a thread: a slow client costs a few kilobytes.

use std::{collections::BTreeMap, sync::Arc, time::Duration};

use bytes::Bytes;
use http_body_util::{BodyExt, Either, Full, Limited};
use hyper::{body::Incoming, header, Method, Request, Response, StatusCode};
use hyper_util::rt::{TokioIo, TokioTimer};
use serde_json::{json, Value};

use crate::{
    access::{self, Access},
    arm::quaternion_of_rpy,
    panel::{Panel, PanelError, PlanTo},
    tls::Tls,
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
pub const MAX_BODY: usize = 64 * 1024;
/// s, how long a client may take to send its request line and headers.
pub const HEADER_TIMEOUT: Duration = Duration::from_secs(5);
/// s, how long a client may take to send its body once its headers came.
pub const BODY_TIMEOUT: Duration = Duration::from_secs(5);
/// Bytes of request line and headers taken (a browser's are under 2 KiB).
pub const MAX_HEADERS: usize = 16 * 1024;
/// Connections served at once: a class of tabs, each polling on one or two.
pub const MAX_CONNECTIONS: usize = 256;

/// Returns once `stopped` says `true` (or its sender is gone).
async fn stopped_now(stopped: &mut tokio::sync::watch::Receiver<bool>) {
    // An error: the server is gone, which stops it too. The guard `wait_for` returns is not
    // `Send`, so it is dropped here, not held across the connection's await.
    let _gone = stopped.wait_for(|s| *s).await.is_err();
}

/// Accepts connections on `listener` until `stopped` says `true`; with `tls`, each is HTTPS.
pub(crate) async fn serve(
    listener: tokio::net::TcpListener,
    site: Arc<Site>,
    tls: Option<Arc<Tls>>,
    mut stopped: tokio::sync::watch::Receiver<bool>,
) {
    let slots = Arc::new(tokio::sync::Semaphore::new(MAX_CONNECTIONS));
    loop {
        let accepted = tokio::select! {
            a = listener.accept() => a,
            _ = stopped_now(&mut stopped) => return,
        };
        let stream = match accepted {
            Ok((stream, _)) => stream,
            Err(e) => {
                // Out of file descriptors, or a connection reset before it was taken.
                tracing::debug!("teach page: a connection was not taken: {e}");
                continue;
            }
        };
        let Ok(slot) = slots.clone().try_acquire_owned() else {
            tracing::warn!("teach page: {MAX_CONNECTIONS} connections open; one more was closed");
            continue;
        };
        let (site, tls, stopped) = (site.clone(), tls.clone(), stopped.clone());
        tokio::spawn(async move {
            let _slot = slot;
            let Some(tls) = tls else { return connection(stream, site, None, stopped).await };
            // The handshake, like the headers, within HEADER_TIMEOUT.
            let secured = tokio::time::timeout(HEADER_TIMEOUT, async {
                let mut first = [0u8; 1];
                match stream.peek(&mut first).await {
                    Ok(1) if first[0] == crate::tls::HANDSHAKE => {}
                    Ok(_) => return Err(Some(stream)),
                    Err(_) => return Err(None),
                }
                tls.acceptor.accept(stream).await.map_err(|e| {
                    tracing::debug!("teach page: a TLS handshake failed: {e}");
                    None
                })
            })
            .await;
            match secured {
                Ok(Ok(stream)) => {
                    let client = stream.get_ref().1.peer_certificates().and_then(|c| c.first()).and_then(|c| crate::tls::common_name(c));
                    connection(stream, site, client, stopped).await
                }
                Ok(Err(Some(plain))) => site.plain_http_refused(plain).await,
                Ok(Err(None)) | Err(_) => {}
            }
        });
    }
}

/// Serves one connection (`client`: the name of its client certificate, if it showed one)
/// until it ends or the server stops.
async fn connection<S>(stream: S, site: Arc<Site>, client: Option<String>, mut stopped: tokio::sync::watch::Receiver<bool>)
where
    S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin + Send + 'static,
{
    let client = Arc::new(client);
    let service = hyper::service::service_fn(move |request| {
        let (site, client) = (site.clone(), client.clone());
        async move { Ok::<_, std::convert::Infallible>(site.handle(request, client.as_deref()).await) }
    });
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder.timer(TokioTimer::new()).header_read_timeout(HEADER_TIMEOUT).max_buf_size(MAX_HEADERS);
    let connection = builder.serve_connection(TokioIo::new(stream), service);
    tokio::pin!(connection);
    tokio::select! {
        r = connection.as_mut() => if let Err(e) = r {
            tracing::debug!("teach page: a connection ended: {e}");
        },
        _ = stopped_now(&mut stopped) => {
            connection.as_mut().graceful_shutdown();
            if let Err(e) = connection.await {
                tracing::debug!("teach page: a connection ended: {e}");
            }
        }
    }
}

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
    /// A teacher's server: the index lists the arms.
    pub teacher: bool,
    /// The class's report page, if this is a teacher's server.
    pub report: Option<std::path::PathBuf>,
    pub access: Access,
    /// Where it listens (its own `Host`).
    pub bind: std::net::SocketAddr,
    /// Served over HTTPS: the page's address there, for a plain request's answer (see [`crate::tls`]).
    pub https: Option<String>,
    /// Over HTTPS, the name a client certificate must have to stand for the token: the page's owner.
    pub owner: Option<String>,
}

/// The recording's gRPC-web call the page's 3D view makes, which the page passes on to the
/// recording's server (on loopback), for the token's holder only. Only this read: the
/// server's other calls (writing into the recording) are not passed on.
pub const READ_RECORDING: &str = "rerun.sdk_comms.v1alpha1.MessageProxyService/ReadMessages";

/// A request header's value.
fn header(request: &Request<Incoming>, name: header::HeaderName) -> Option<&str> {
    request.headers().get(name).and_then(|v| v.to_str().ok())
}

/// braco's own answers.
type Answer = Response<Full<Bytes>>;
/// An answer, braco's own or the recording's stream passed on from its server.
type Reply = Response<Either<Full<Bytes>, Incoming>>;

fn respond_json(status: u16, body: &Value) -> Answer {
    let mut r = Response::new(Full::new(Bytes::from(body.to_string())));
    *r.status_mut() = StatusCode::from_u16(status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    r.headers_mut().insert(header::CONTENT_TYPE, header::HeaderValue::from_static("application/json"));
    r.headers_mut().insert(header::CACHE_CONTROL, header::HeaderValue::from_static("no-store"));
    r
}

fn respond_error(status: u16, message: &str) -> Answer {
    respond_json(status, &json!({"error": message}))
}

/// A POST's body as JSON (`null` when empty), within [`MAX_BODY`] and [`BODY_TIMEOUT`]; else
/// the answer that says which bound it broke.
async fn read_body(request: Request<Incoming>) -> Result<Value, Answer> {
    let bytes = body_bytes(request.into_body()).await?;
    let text = match std::str::from_utf8(&bytes) {
        Ok(t) => t,
        Err(e) => return Err(respond_error(400, &format!("the request's body is not UTF-8: {e}"))),
    };
    if text.trim().is_empty() {
        return Ok(Value::Null);
    }
    serde_json::from_str(text).map_err(|e| respond_error(400, &format!("the request's body is not JSON: {e}")))
}

/// A request's body, within [`MAX_BODY`] and [`BODY_TIMEOUT`].
async fn body_bytes(body: Incoming) -> Result<Bytes, Answer> {
    let limited = Limited::new(body, MAX_BODY);
    let bytes = match tokio::time::timeout(BODY_TIMEOUT, limited.collect()).await {
        Err(_) => return Err(respond_error(408, &format!("the request's body did not come within {} s", BODY_TIMEOUT.as_secs()))),
        Ok(Err(e)) if e.downcast_ref::<http_body_util::LengthLimitError>().is_some() => {
            return Err(respond_error(413, &format!("the request's body is over {} KiB", MAX_BODY / 1024)))
        }
        Ok(Err(e)) => return Err(respond_error(400, &format!("the request's body: {e}"))),
        Ok(Ok(collected)) => collected.to_bytes(),
    };
    Ok(bytes)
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

    /// Answers one request; `client`: the name of the connection's client certificate.
    pub(crate) async fn handle(&self, request: Request<Incoming>, client: Option<&str>) -> Reply {
        if request.uri().path().trim_start_matches('/') == READ_RECORDING {
            return self.read_recording(request, client).await;
        }
        self.answer(request, client).await.map(Either::Left)
    }

    /// Whether the connection's client certificate stands for the token (see [`crate::tls`]).
    fn by_certificate(&self, client: Option<&str>) -> bool {
        self.owner.is_some() && self.owner.as_deref() == client
    }

    /// The recording's stream for the page's 3D view, from its server on loopback.
    async fn read_recording(&self, request: Request<Incoming>, client: Option<&str>) -> Reply {
        let refused = |status, why: &str| respond_error(status, why).map(Either::Left);
        let host = header(&request, header::HOST).unwrap_or("").to_string();
        if !self.access.host_allowed(&host, self.bind) {
            return refused(403, &format!("this page is not `{host}`: open it by its own address (or name it with `--host`)"));
        }
        let carried = Access::carried(header(&request, header::COOKIE), header(&request, header::AUTHORIZATION));
        if let Err(d) = self.access.check_api(carried, self.by_certificate(client), false, None, None, &host, self.https.is_some()) {
            return refused(d.status, &d.why);
        }
        let Some(port) = self.viewer_grpc_port else {
            return refused(404, "this page has no 3D view (braco runs without the logger)");
        };
        let (mut parts, body) = request.into_parts();
        let bytes = match body_bytes(body).await {
            Ok(b) => b,
            Err(answer) => return answer.map(Either::Left),
        };
        // The body is sent whole: its own length, no hop-by-hop headers.
        for h in [header::CONNECTION, header::TRANSFER_ENCODING, header::CONTENT_LENGTH, header::COOKIE, header::AUTHORIZATION] {
            parts.headers.remove(h);
        }
        let upstream = async {
            let stream = tokio::net::TcpStream::connect((std::net::Ipv4Addr::LOCALHOST, port)).await.map_err(|e| e.to_string())?;
            let (mut sender, link) = hyper::client::conn::http1::handshake(TokioIo::new(stream)).await.map_err(|e| e.to_string())?;
            // Ends with the stream: when the recording's server closes it, or the page goes.
            tokio::spawn(async move {
                if let Err(e) = link.await {
                    tracing::debug!("teach page: the recording's stream ended: {e}");
                }
            });
            sender.send_request(Request::from_parts(parts, Full::new(bytes))).await.map_err(|e| e.to_string())
        };
        match upstream.await {
            Ok(mut response) => {
                response.headers_mut().remove(header::CONNECTION);
                response.map(Either::Right)
            }
            Err(e) => refused(502, &format!("the recording's server (port {port}) did not answer: {e}")),
        }
    }

    /// Answers a plain HTTP request made to the HTTPS page: where the page is, and nothing more.
    pub(crate) async fn plain_http_refused(&self, mut stream: tokio::net::TcpStream) {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        let at = self.https.clone().unwrap_or_default();
        // Its request is read (within the header bounds) so that closing does not reset the
        // connection before the answer is read; nothing in it is used.
        // A client slower than the header bound gets the answer anyway.
        let _read_or_not = tokio::time::timeout(HEADER_TIMEOUT, async {
            let (mut seen, mut buf) = (Vec::new(), [0u8; 2048]);
            while seen.len() < MAX_HEADERS && !seen.windows(4).any(|w| w == b"\r\n\r\n") {
                match stream.read(&mut buf).await {
                    Ok(0) | Err(_) => break,
                    Ok(n) => seen.extend_from_slice(&buf[..n]),
                }
            }
        })
        .await;
        let body = format!(
            "this page is served over HTTPS only, with the classroom's certificates: open {at} (the URL braco printed); nothing was done\n"
        );
        let answer = format!(
            "HTTP/1.1 400 Bad Request\r\nContent-Type: text/plain; charset=utf-8\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
            body.len()
        );
        let sent = tokio::time::timeout(HEADER_TIMEOUT, async {
            stream.write_all(answer.as_bytes()).await?;
            stream.shutdown().await
        })
        .await;
        if !matches!(sent, Ok(Ok(()))) {
            tracing::debug!("teach page: the answer to a plain HTTP request was not sent whole (the client went)");
        }
    }

    /// braco's own answer to one request.
    async fn answer(&self, request: Request<Incoming>, client: Option<&str>) -> Answer {
        let url = request.uri().to_string();
        let path = request.uri().path().trim_start_matches('/').to_string();
        let q = query(&url);
        let method = request.method().clone();
        let host = header(&request, header::HOST).unwrap_or("").to_string();
        if !self.access.host_allowed(&host, self.bind) {
            let why = format!("this page is not `{host}`: open it by its own address (or name it with `--host`)");
            return respond_error(403, &why);
        }
        if let Some(api) = path.strip_prefix("api/") {
            let carried = Access::carried(header(&request, header::COOKIE), header(&request, header::AUTHORIZATION));
            let post = method == Method::POST;
            let (content_type, origin) = (header(&request, header::CONTENT_TYPE), header(&request, header::ORIGIN));
            let tls = self.https.is_some();
            if let Err(d) = self.access.check_api(carried, self.by_certificate(client), post, content_type, origin, &host, tls) {
                return respond_error(d.status, &d.why);
            }
            let ns = q.get("ns").cloned().unwrap_or_else(|| self.default.clone());
            if api == "arms" {
                return respond_json(200, &self.arms());
            }
            if api == "report" {
                return self.report();
            }
            let Some(panel) = self.panels.get(&ns).cloned() else {
                let known: Vec<&str> = self.panels.keys().map(String::as_str).collect();
                return respond_error(404, &format!("no arm `{ns}` here; this page serves: {}", known.join(", ")));
            };
            let api = api.to_string();
            let body = match method {
                Method::POST => match read_body(request).await {
                    Ok(v) => v,
                    Err(answer) => return answer,
                },
                _ => Value::Null,
            };
            return match (&method, api.as_str()) {
                (&Method::GET, "robot") => respond_json(200, &self.robot(&panel)),
                (&Method::GET, "state") => {
                    let page = q.get("page").cloned().unwrap_or_default();
                    let mut v = serde_json::to_value(panel.snapshot(&page)).unwrap_or(Value::Null);
                    v["boot"] = json!(self.boot);
                    respond_json(200, &v)
                }
                (&Method::POST, action) => match act(&panel, action, &body).await {
                    Ok(v) => respond_json(200, &v),
                    Err(PanelError::Refused(crate::arm::Refused::ReadOnly { namespace })) => {
                        respond_error(403, &crate::arm::Refused::ReadOnly { namespace }.to_string())
                    }
                    Err(e) => respond_error(400, &e.to_string()),
                },
                _ => respond_error(404, &format!("no {method} /api/{api}")),
            };
        }
        let file = self.files.get(&path).or_else(|| self.files.get(&format!("{path}index.html")));
        match file {
            Some(f) => {
                let mut response = Response::new(Full::new(Bytes::from(f.bytes.as_ref().clone())));
                if let Ok(ct) = header::HeaderValue::from_str(&f.content_type) {
                    response.headers_mut().insert(header::CONTENT_TYPE, ct);
                }
                // The printed URL's token becomes the page's cookie, for this origin only.
                if let Some(t) = q.get("token").filter(|t| self.access.is_token(t)) {
                    let secure = if self.https.is_some() { "; Secure" } else { "" };
                    let cookie = format!("{}={t}; HttpOnly; SameSite=Strict; Path=/{secure}", access::COOKIE);
                    if let Ok(c) = header::HeaderValue::from_str(&cookie) {
                        response.headers_mut().insert(header::SET_COOKIE, c);
                    }
                }
                response
            }
            None if path.starts_with("viewer") && !self.files.keys().any(|k| k.starts_with("viewer/")) => {
                respond_error(404, "this braco was built without rerun's web viewer (the `logger` feature)")
            }
            None => respond_error(404, &format!("no /{path} here")),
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
        let report = self.report.as_ref().is_some_and(|f| f.is_file());
        json!({"arms": arms, "teacher": self.teacher, "report": report})
    }

    /// The class's report page, read at each request (`braco grade report` rewrites it).
    fn report(&self) -> Answer {
        let Some(file) = &self.report else {
            return respond_error(404, "no class report on a student's page: the teacher's page (`braco teach --classroom DIR`) has it");
        };
        match std::fs::read(file) {
            Ok(bytes) => {
                let mut r = Response::new(Full::new(Bytes::from(bytes)));
                r.headers_mut().insert(header::CONTENT_TYPE, header::HeaderValue::from_static("text/html; charset=utf-8"));
                r.headers_mut().insert(header::CACHE_CONTROL, header::HeaderValue::from_static("no-store"));
                r
            }
            Err(_) => respond_error(
                404,
                &format!(
                    "no report yet at {}: grade the class (`braco grade fk --class DIR`), then `braco grade report DIR`",
                    file.display()
                ),
            ),
        }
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
        "plan" => panel.plan(PlanTo::Joints(numbers(&body["position"], "position")?)).await,
        "plan_to" => {
            let (p, o) = target(body)?;
            panel.plan(PlanTo::Target(p, o)).await
        }
        "gripper" => {
            let c = body["controller"].as_str().unwrap_or_default();
            panel.gripper(c, number(&body["position"], c)?).await
        }
        "estop" => panel.estop(body["engaged"].as_bool().unwrap_or(true)).await,
        other => Err(PanelError::Network(format!(
            "no action `{other}`; the page's actions are joint, move, home, solve, move_to, branch, plan, plan_to, gripper, estop"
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
