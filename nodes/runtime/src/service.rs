//! Services: a request and a response over a Zenoh queryable.
//!
//! The request is decoded like a topic message (postcard or JSON, by its encoding). The
//! response goes back as JSON when the request came as JSON (a script that sent JSON reads
//! JSON), otherwise in the node's format. A handler's error goes back as a Zenoh error reply
//! carrying its text.

use std::{future::Future, marker::PhantomData, time::Duration};

use braco_msgs::{Format, Message, Service, JSON_ENCODING};
use zenoh::{liveliness::LivelinessToken, query::Query};

use crate::{graph::Entity, Error, Node};

/// Keeps a service running; dropping it withdraws the service.
pub struct ServiceHandle {
    task: tokio::task::JoinHandle<()>,
    _token: LivelinessToken,
}

impl std::fmt::Debug for ServiceHandle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ServiceHandle").finish_non_exhaustive()
    }
}

impl Drop for ServiceHandle {
    fn drop(&mut self) {
        self.task.abort();
    }
}

/// Whether a query's payload is JSON (then the answer is JSON too).
pub(crate) fn wants_json(query: &Query) -> bool {
    match query.encoding() {
        Some(e) => {
            let e = e.to_string();
            e.starts_with(JSON_ENCODING) || e.starts_with("text/") || e == "zenoh/bytes" && payload_is_text(query)
        }
        None => true,
    }
}

fn payload_is_text(query: &Query) -> bool {
    query.payload().map(|p| std::str::from_utf8(&p.to_bytes()).is_ok()).unwrap_or(true)
}

impl Node {
    /// Serves `service` with `handler`, one request at a time, in arrival order. A handler's
    /// error is the caller's error reply, in its words (its `Display`); a request that does
    /// not decode is reported on `rosout` and answered with the decoding error.
    pub async fn serve<Req, Resp, E, F, Fut>(&self, service: &Service<Req, Resp>, handler: F) -> Result<ServiceHandle, Error>
    where
        Req: Message,
        Resp: Message,
        E: std::error::Error + Send,
        F: Fn(Req) -> Fut + Send + Sync + 'static,
        Fut: Future<Output = Result<Resp, E>> + Send,
    {
        let key = self.service_key(service)?;
        let queryable = self.session().declare_queryable(key.clone()).await.map_err(|e| Error::zenoh(key.as_str(), e))?;
        let token = self.declare_token(Entity::Service { name: service.name().into() }).await?;
        let node = self.clone();
        let task = tokio::spawn(async move {
            while let Ok(query) = queryable.recv_async().await {
                let json = wants_json(&query);
                let payload = query.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
                let encoding = query.encoding().map(|e| e.to_string());
                let request = if payload.is_empty() && encoding.is_none() {
                    // An empty query (`braco service call KEY` with no body) means `{}`.
                    Req::decode(b"{}", Some(JSON_ENCODING))
                } else {
                    Req::decode(&payload, encoding.as_deref())
                };
                let result = match request {
                    Ok(req) => handler(req).await.map_err(|e| e.to_string()),
                    Err(e) => {
                        node.report_bad_input(query.key_expr().as_str(), &e).await;
                        Err(e.to_string())
                    }
                };
                let sent = match result {
                    Ok(resp) => {
                        let format = if json { Format::Json } else { node.format() };
                        query.reply(query.key_expr().clone(), resp.encode(format)).encoding(format.encoding(Resp::TYPE)).await
                    }
                    Err(message) => query.reply_err(message).await,
                };
                if let Err(e) = sent {
                    tracing::warn!("could not answer a query on {}: {e}", query.key_expr());
                }
            }
        });
        Ok(ServiceHandle { task, _token: token })
    }

    /// A client of `service` in this node's namespace.
    pub fn client<Req: Message, Resp: Message>(&self, service: &Service<Req, Resp>) -> Result<Client<Req, Resp>, Error> {
        Ok(Client {
            session: self.session().clone(),
            key: self.service_key(service)?.to_string(),
            format: self.format(),
            _types: PhantomData,
        })
    }
}

/// A typed client of a service.
pub struct Client<Req, Resp> {
    session: zenoh::Session,
    key: String,
    format: Format,
    _types: PhantomData<fn(Req) -> Resp>,
}

impl<Req, Resp> std::fmt::Debug for Client<Req, Resp> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Client").field("key", &self.key).field("format", &self.format).finish_non_exhaustive()
    }
}

impl<Req: Message, Resp: Message> Client<Req, Resp> {
    /// A client of `service` in `namespace` with no node behind it: for tools (the teach
    /// page, the grader) that call a robot's services from outside its nodes.
    pub fn on(
        session: &zenoh::Session,
        service: &braco_msgs::Service<Req, Resp>,
        namespace: &braco_msgs::Namespace,
        format: Format,
    ) -> Self {
        Client { session: session.clone(), key: service.key(namespace), format, _types: PhantomData }
    }

    /// The full key it calls.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Sends a request and waits up to `timeout` for the first answer.
    pub async fn call(&self, request: &Req, timeout: Duration) -> Result<Resp, Error> {
        let replies = self
            .session
            .get(self.key.clone())
            .payload(request.encode(self.format))
            .encoding(self.format.encoding(Req::TYPE))
            .timeout(timeout)
            .await
            .map_err(|e| Error::zenoh(&self.key, e))?;
        let reply = replies.recv_async().await.map_err(|_| Error::Timeout { key: self.key.clone(), seconds: timeout.as_secs_f64() })?;
        match reply.result() {
            Ok(sample) => crate::pubsub::decode_sample(sample),
            Err(err) => {
                Err(Error::Service { key: self.key.clone(), message: String::from_utf8_lossy(&err.payload().to_bytes()).into_owned() })
            }
        }
    }
}
