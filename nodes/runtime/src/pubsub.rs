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
    key: String,
    _token: LivelinessToken,
    _type: PhantomData<fn(T)>,
}

impl<T: Message> Publisher<T> {
    /// Publishes a message, in the node's format.
    pub async fn put(&self, msg: &T) -> Result<(), Error> {
        let bytes = msg.encode_into(self.format, Vec::with_capacity(self.last_len.load(Ordering::Relaxed)));
        self.last_len.store(bytes.len(), Ordering::Relaxed);
        self.publisher.put(bytes).await.map_err(|e| Error::zenoh(&self.key, e))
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
    node: Node,
    /// `application/postcard;<T>`: samples with exactly this encoding take the fast path.
    postcard: zenoh::bytes::Encoding,
    key: String,
    handler: Handler,
    _token: LivelinessToken,
    _type: PhantomData<fn() -> T>,
}

impl<T: Message> Subscriber<T> {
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
                self.node.report_bad_input(sample.key_expr().as_str(), &e).await;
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
        Ok(Publisher { publisher, format, last_len: AtomicUsize::new(0), key: key.to_string(), _token: token, _type: PhantomData })
    }

    /// A subscriber to `topic`, in this node's namespace.
    pub async fn subscriber<T: Message>(&self, topic: &Topic<T>, queue: Queue) -> Result<Subscriber<T>, Error> {
        let key = self.topic_key(topic)?;
        let builder = self.session().declare_subscriber(key.clone());
        let map = |e| Error::zenoh(key.as_str(), e);
        let handler = match queue {
            Queue::KeepLast(n) => Handler::Ring(builder.with(RingChannel::new(n.max(1))).await.map_err(map)?),
            Queue::Fifo(n) => Handler::Fifo(builder.with(FifoChannel::new(n.max(1))).await.map_err(map)?),
        };
        let token = self.declare_token(Entity::Subscriber { type_name: T::TYPE.into(), topic: topic.name().into() }).await?;
        Ok(Subscriber {
            node: self.clone(),
            postcard: zenoh::bytes::Encoding::from(braco_msgs::Format::Postcard.encoding(T::TYPE)),
            key: key.to_string(),
            handler,
            _token: token,
            _type: PhantomData,
        })
    }

    pub(crate) async fn declare_token(&self, entity: Entity) -> Result<LivelinessToken, Error> {
        let key = self.token(&entity);
        self.session().liveliness().declare_token(key.clone()).await.map_err(|e| Error::zenoh(key, e))
    }
}
