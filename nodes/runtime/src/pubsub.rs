//! Typed publishers and subscribers.

use std::{
    marker::PhantomData,
    sync::atomic::{AtomicUsize, Ordering},
};

use braco_msgs::{Message, Topic};
use zenoh::{
    handlers::{FifoChannel, FifoChannelHandler, RingChannel, RingChannelHandler},
    liveliness::LivelinessToken,
    sample::Sample,
};

use crate::{graph::Entity, Error, Node};

/// A publisher of one message type on one key.
pub struct Publisher<T> {
    publisher: zenoh::pubsub::Publisher<'static>,
    format: braco_msgs::Format,
    /// Bytes of the last message: the next one's buffer starts that big.
    last_len: AtomicUsize,
    /// Puts that failed in [`Publisher::publish`].
    failed: AtomicUsize,
    key: String,
    /// A node's publisher announces itself; one without a node does not.
    _token: Option<LivelinessToken>,
    _type: PhantomData<fn(T)>,
}

impl<T> std::fmt::Debug for Publisher<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Publisher").field("key", &self.key).field("format", &self.format).finish_non_exhaustive()
    }
}

impl<T: Message> Publisher<T> {
    /// A publisher on a full key with no node behind it (no liveliness token): for tools that
    /// may not declare a node where they write, as the grader in a student's namespace. The
    /// key comes from a [`braco_msgs::Topic`] (`topic.key(&ns)`).
    pub async fn on(session: &zenoh::Session, key: String, format: braco_msgs::Format) -> Result<Publisher<T>, Error> {
        let publisher =
            session.declare_publisher(key.clone()).encoding(format.encoding(T::TYPE)).await.map_err(|e| Error::zenoh(&key, e))?;
        Ok(Publisher {
            publisher,
            format,
            last_len: AtomicUsize::new(0),
            failed: AtomicUsize::new(0),
            key,
            _token: None,
            _type: PhantomData,
        })
    }

    /// Publishes a message, in the node's format.
    pub async fn put(&self, msg: &T) -> Result<(), Error> {
        let bytes = msg.encode_into(self.format, Vec::with_capacity(self.last_len.load(Ordering::Relaxed)));
        self.last_len.store(bytes.len(), Ordering::Relaxed);
        self.publisher.put(bytes).await.map_err(|e| Error::zenoh(&self.key, e))
    }

    /// Publishes a message of a stream, where the next one supersedes it (a state, a
    /// result sent again): a put that fails is counted ([`Publisher::failed`]) and logged (the
    /// first, then every 1,000th), not returned.
    pub async fn publish(&self, msg: &T) {
        if let Err(e) = self.put(msg).await {
            let n = self.failed.fetch_add(1, Ordering::Relaxed) + 1;
            if n == 1 || n.is_multiple_of(1000) {
                tracing::warn!("{n} put(s) on `{}` failed; the last: {e}", self.key);
            }
        }
    }

    /// How many puts of [`Publisher::publish`] failed.
    pub fn failed(&self) -> usize {
        self.failed.load(Ordering::Relaxed)
    }

    /// The full key it publishes on.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Whether any subscriber on the network matches this key now (Zenoh's matching status):
    /// false while what it publishes goes nowhere (a node that is not started, or not yet
    /// known through a router).
    pub async fn has_subscribers(&self) -> bool {
        self.publisher.matching_status().await.is_ok_and(|s| s.matching())
    }

    /// Waits until a subscriber matches this key, at most `wait`; whether one did.
    pub async fn wait_for_subscriber(&self, wait: std::time::Duration) -> bool {
        wait_for_subscriber(&self.publisher, wait).await
    }
}

/// Waits until a subscriber matches `publisher` (Zenoh's matching listener, no polling), at
/// most `wait`; whether one did. What a publisher puts before then goes nowhere: a session
/// that has just opened may not know its peers' subscribers yet.
pub async fn wait_for_subscriber(publisher: &zenoh::pubsub::Publisher<'_>, wait: std::time::Duration) -> bool {
    let Ok(listener) = publisher.matching_listener().await else { return false };
    if publisher.matching_status().await.is_ok_and(|s| s.matching()) {
        return true;
    }
    let matched = async {
        while let Ok(status) = listener.recv_async().await {
            if status.matching() {
                return true;
            }
        }
        false
    };
    tokio::time::timeout(wait, matched).await.unwrap_or(false)
}

/// What a subscriber keeps when messages come faster than it reads them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Queue {
    /// Keep the newest `n`, drop the oldest: for states (only the latest matters).
    KeepLast(usize),
    /// Keep all, up to `n`; when full, the sender waits (back-pressure): for commands and
    /// goals, which must never be dropped silently.
    Fifo(usize),
}

enum Handler {
    Ring(zenoh::pubsub::Subscriber<RingChannelHandler<Sample>>),
    Fifo(zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>),
}

/// A subscriber that yields decoded messages; what does not decode is reported and skipped.
pub struct Subscriber<T> {
    /// Where bad input is reported: the node's `rosout`, or only the log for a subscriber
    /// with no node.
    node: Option<Node>,
    /// `application/postcard;<T>`: samples with exactly this encoding take the fast path.
    postcard: zenoh::bytes::Encoding,
    key: String,
    handler: Handler,
    _token: Option<LivelinessToken>,
    _type: PhantomData<fn() -> T>,
}

impl<T> std::fmt::Debug for Subscriber<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Subscriber").field("key", &self.key).finish_non_exhaustive()
    }
}

impl<T: Message> Subscriber<T> {
    /// A subscriber to a full key or pattern with no node behind it (no liveliness token;
    /// bad input goes to the log only): for tools that may not declare a node where they
    /// listen. The key comes from a [`braco_msgs::Topic`] (`topic.key(&ns)`, `topic.anywhere()`).
    pub async fn on(session: &zenoh::Session, key: String, queue: Queue) -> Result<Subscriber<T>, Error> {
        Ok(Subscriber {
            node: None,
            postcard: zenoh::bytes::Encoding::from(braco_msgs::Format::Postcard.encoding(T::TYPE)),
            handler: declare_handler(session, &key, queue).await?,
            key,
            _token: None,
            _type: PhantomData,
        })
    }

    /// The next message that decodes. A payload that does not is reported on `rosout`
    /// (with the key, the expected type and what was wrong) and skipped.
    pub async fn recv(&mut self) -> Result<T, Error> {
        loop {
            if let Received::Message(msg) = self.recv_checked().await? {
                return Ok(msg);
            }
        }
    }

    /// The next payload: a message, or what did not decode (already reported on `rosout`),
    /// for nodes that answer bad input with a result instead of only dropping it.
    pub async fn recv_checked(&mut self) -> Result<Received<T>, Error> {
        let sample = match &self.handler {
            Handler::Ring(h) => h.recv_async().await,
            Handler::Fifo(h) => h.recv_async().await,
        }
        .map_err(|_| Error::Closed(self.key.clone()))?;
        Ok(self.check(sample).await)
    }

    /// The next message, if one is waiting; never blocks. Bad payloads are reported and skipped.
    pub async fn try_recv(&mut self) -> Result<Option<T>, Error> {
        loop {
            let sample = match &self.handler {
                Handler::Ring(h) => h.try_recv(),
                Handler::Fifo(h) => h.try_recv(),
            }
            .map_err(|_| Error::Closed(self.key.clone()))?;
            let Some(sample) = sample else { return Ok(None) };
            if let Received::Message(msg) = self.check(sample).await {
                return Ok(Some(msg));
            }
        }
    }

    /// Decodes a sample; one that does not decode is reported on `rosout`.
    async fn check(&self, sample: Sample) -> Received<T> {
        match self.decode(&sample) {
            Ok(msg) => Received::Message(msg),
            Err(e) => {
                match &self.node {
                    Some(node) => node.report_bad_input(sample.key_expr().as_str(), &e).await,
                    None => tracing::warn!("dropped a message on `{}`: {e}", sample.key_expr()),
                }
                Received::Invalid { reason: e.to_string(), payload: sample.payload().to_bytes().into_owned() }
            }
        }
    }

    fn decode(&self, sample: &Sample) -> Result<T, Error> {
        if sample.encoding() == &self.postcard {
            // The common case between braco nodes: no encoding string to build or parse.
            let bytes = sample.payload().to_bytes();
            if let Ok((msg, [])) = postcard::take_from_bytes::<T>(&bytes) {
                return Ok(msg);
            }
        }
        decode_sample(sample)
    }

    /// The full key it listens on.
    pub fn key(&self) -> &str {
        &self.key
    }
}

async fn declare_handler(session: &zenoh::Session, key: &str, queue: Queue) -> Result<Handler, Error> {
    let builder = session.declare_subscriber(key.to_string());
    let map = |e| Error::zenoh(key, e);
    Ok(match queue {
        Queue::KeepLast(n) => Handler::Ring(builder.with(RingChannel::new(n.max(1))).await.map_err(map)?),
        Queue::Fifo(n) => Handler::Fifo(builder.with(FifoChannel::new(n.max(1))).await.map_err(map)?),
    })
}

/// A subscription that calls a function with each message as it arrives, in Zenoh's own
/// task (keep the function short: store the message, send it to a channel), with no node
/// behind it. Dropping it ends the subscription.
pub struct Listener {
    _subscriber: zenoh::pubsub::Subscriber<()>,
    key: String,
}

impl std::fmt::Debug for Listener {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Listener").field("key", &self.key).finish_non_exhaustive()
    }
}

impl Listener {
    /// Calls `on_message` with the key each sample came on and the sample decoded as `T`,
    /// or why it did not decode (with the key and the expected type), for every sample on
    /// `key` (a full key or a pattern such as [`braco_msgs::Topic::anywhere`]).
    pub async fn on<T, F>(session: &zenoh::Session, key: String, on_message: F) -> Result<Listener, Error>
    where
        T: Message,
        F: Fn(&str, Result<T, Error>) + Send + Sync + 'static,
    {
        let subscriber = session
            .declare_subscriber(key.clone())
            .callback(move |sample| on_message(sample.key_expr().as_str(), decode_sample::<T>(&sample)))
            .await
            .map_err(|e| Error::zenoh(&key, e))?;
        Ok(Listener { _subscriber: subscriber, key })
    }

    /// The key or pattern it listens on.
    pub fn key(&self) -> &str {
        &self.key
    }
}

/// What [`Subscriber::recv_checked`] yields.
#[derive(Debug, Clone, PartialEq)]
pub enum Received<T> {
    /// A message that decoded.
    Message(T),
    /// A payload that did not.
    Invalid {
        /// Why, with the key and the expected type.
        reason: String,
        /// The bytes as they came.
        payload: Vec<u8>,
    },
}

/// Decodes a sample as `T`, naming its key in the error.
pub(crate) fn decode_sample<T: Message>(sample: &Sample) -> Result<T, Error> {
    let encoding = sample.encoding().to_string();
    T::decode(&sample.payload().to_bytes(), Some(&encoding)).map_err(|source| Error::Decode { key: sample.key_expr().to_string(), source })
}

impl Node {
    /// A publisher on `topic`, in this node's namespace.
    pub async fn publisher<T: Message>(&self, topic: &Topic<T>) -> Result<Publisher<T>, Error> {
        let key = self.topic_key(topic)?;
        let format = self.format();
        let publisher = self
            .session()
            .declare_publisher(key.clone())
            .encoding(format.encoding(T::TYPE))
            .await
            .map_err(|e| Error::zenoh(key.as_str(), e))?;
        let token = self.declare_token(Entity::Publisher { type_name: T::TYPE.into(), topic: topic.name().into() }).await?;
        Ok(Publisher {
            publisher,
            format,
            last_len: AtomicUsize::new(0),
            failed: AtomicUsize::new(0),
            key: key.to_string(),
            _token: Some(token),
            _type: PhantomData,
        })
    }

    /// A subscriber to `topic`, in this node's namespace.
    pub async fn subscriber<T: Message>(&self, topic: &Topic<T>, queue: Queue) -> Result<Subscriber<T>, Error> {
        let key = self.topic_key(topic)?;
        let handler = declare_handler(self.session(), key.as_str(), queue).await?;
        let token = self.declare_token(Entity::Subscriber { type_name: T::TYPE.into(), topic: topic.name().into() }).await?;
        Ok(Subscriber {
            node: Some(self.clone()),
            postcard: zenoh::bytes::Encoding::from(braco_msgs::Format::Postcard.encoding(T::TYPE)),
            key: key.to_string(),
            handler,
            _token: Some(token),
            _type: PhantomData,
        })
    }

    /// A subscriber to a full key outside the node's namespace (a classroom's emergency
    /// stop, `lab/estop`): bad input is reported on the node's `rosout`; no token is
    /// declared, since tokens live under the namespace.
    pub async fn subscriber_at<T: Message>(&self, key: String, queue: Queue) -> Result<Subscriber<T>, Error> {
        let mut sub = Subscriber::on(self.session(), key, queue).await?;
        sub.node = Some(self.clone());
        Ok(sub)
    }

    pub(crate) async fn declare_token(&self, entity: Entity) -> Result<LivelinessToken, Error> {
        let key = self.token(&entity);
        self.session().liveliness().declare_token(key.clone()).await.map_err(|e| Error::zenoh(key, e))
    }
}
