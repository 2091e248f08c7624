//! Parameters: named, typed, validated values that a node reads and a user sets live
//! (`braco param get|set`), served by the queryable `<namespace>/<node>/params`.
//!
//! Requests are JSON: `"list"` (or an empty query), `{"get": "p"}`, `{"set": {"name": "p",
//! "value": 120.0}}`. A value of the wrong type or outside its range is refused with a
//! reason, and the old value stays.

use std::{collections::BTreeMap, sync::Mutex};

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use serde_json::Value;
use tokio::sync::watch;

use crate::{Error, Node};

/// A request to a node's parameter service.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ParamRequest {
    /// Every parameter with its value.
    List,
    /// One parameter's value.
    Get(String),
    /// Set a parameter.
    Set {
        /// The parameter.
        name: String,
        /// The new value, as JSON.
        value: Value,
    },
}

/// A parameter as listed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamInfo {
    /// Its name.
    pub name: String,
    /// Its current value.
    pub value: Value,
    /// What it does, with its unit.
    pub description: String,
}

type Setter = Box<dyn Fn(Value) -> Result<Value, String> + Send + Sync>;

struct Entry {
    value: Value,
    description: String,
    set: Setter,
}

#[derive(Default)]
pub(crate) struct Params {
    entries: Mutex<BTreeMap<String, Entry>>,
}

impl Params {
    fn handle(&self, request: ParamRequest) -> Result<Value, String> {
        let mut entries = self.entries.lock().map_err(|_| "parameter table poisoned".to_string())?;
        match request {
            ParamRequest::List => Ok(serde_json::to_value(
                entries
                    .iter()
                    .map(|(name, e)| ParamInfo { name: name.clone(), value: e.value.clone(), description: e.description.clone() })
                    .collect::<Vec<_>>(),
            )
            .unwrap_or(Value::Null)),
            ParamRequest::Get(name) => {
                let e = entries.get(&name).ok_or_else(|| unknown(&name, &entries))?;
                Ok(serde_json::json!({ "name": name, "value": e.value }))
            }
            ParamRequest::Set { name, value } => {
                let known = entries.keys().cloned().collect::<Vec<_>>();
                let e = entries.get_mut(&name).ok_or_else(|| format!("unknown parameter `{name}`; this node has: {}", known.join(", ")))?;
                let value = (e.set)(value).map_err(|reason| format!("parameter `{name}`: {reason}"))?;
                e.value = value.clone();
                Ok(serde_json::json!({ "name": name, "value": value }))
            }
        }
    }
}

fn unknown(name: &str, entries: &BTreeMap<String, Entry>) -> String {
    format!("unknown parameter `{name}`; this node has: {}", entries.keys().cloned().collect::<Vec<_>>().join(", "))
}

/// Why a parameter's check refuses a value (`{v} is outside [lo, hi]`): the old value stays,
/// and the reply says this.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Refused(pub String);

/// A typed parameter: read it with [`Param::get`]; [`Param::changed`] wakes when a user sets it.
#[derive(Clone)]
pub struct Param<T> {
    rx: watch::Receiver<T>,
}

impl<T> std::fmt::Debug for Param<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Param").finish_non_exhaustive()
    }
}

impl<T: Clone> Param<T> {
    /// The current value.
    pub fn get(&self) -> T {
        self.rx.borrow().clone()
    }

    /// Waits until the value changes; `false` when the node is gone.
    pub async fn changed(&mut self) -> bool {
        self.rx.changed().await.is_ok()
    }
}

impl Node {
    /// Declares a parameter with its default. `check` validates a new value (a range, say)
    /// and returns a reason when it refuses it.
    pub fn declare_param<T, C>(&self, name: &str, default: T, description: &str, check: C) -> Result<Param<T>, Error>
    where
        T: Serialize + DeserializeOwned + Clone + Send + Sync + 'static,
        C: Fn(&T) -> Result<(), Refused> + Send + Sync + 'static,
    {
        check(&default).map_err(|reason| Error::Param { name: name.into(), reason: format!("default refused: {reason}") })?;
        let (tx, rx) = watch::channel(default.clone());
        let set: Setter = Box::new(move |value: Value| {
            let v: T = serde_json::from_value(value.clone()).map_err(|e| format!("wrong type ({e}): got {value}"))?;
            check(&v).map_err(|r| r.0)?;
            let normalized = serde_json::to_value(&v).map_err(|e| e.to_string())?;
            tx.send_replace(v);
            Ok(normalized)
        });
        let value = serde_json::to_value(&default).map_err(|e| Error::Param { name: name.into(), reason: e.to_string() })?;
        let mut entries = self.inner.params.entries.lock().map_err(|_| Error::Param { name: name.into(), reason: "poisoned".into() })?;
        entries.insert(name.to_string(), Entry { value, description: description.to_string(), set });
        Ok(Param { rx })
    }
}

/// A range check for numeric parameters.
pub fn in_range(lo: f64, hi: f64) -> impl Fn(&f64) -> Result<(), Refused> + Send + Sync + 'static {
    move |v: &f64| {
        if v.is_finite() && *v >= lo && *v <= hi {
            Ok(())
        } else {
            Err(Refused(format!("{v} is outside [{lo}, {hi}]")))
        }
    }
}

pub(crate) async fn serve(
    session: &zenoh::Session,
    key: &str,
    params: std::sync::Arc<Params>,
) -> Result<tokio::task::JoinHandle<()>, Error> {
    let queryable = session.declare_queryable(key.to_string()).await.map_err(|e| Error::zenoh(key, e))?;
    Ok(tokio::spawn(async move {
        while let Ok(query) = queryable.recv_async().await {
            let payload = query.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
            let request = if payload.iter().all(u8::is_ascii_whitespace) {
                Ok(ParamRequest::List)
            } else {
                serde_json::from_slice::<ParamRequest>(&payload).map_err(|e| {
                    format!(
                        "not a parameter request ({e}): send \"list\", {{\"get\": NAME}} or {{\"set\": {{\"name\": NAME, \"value\": VALUE}}}}"
                    )
                })
            };
            let sent = match request.and_then(|r| params.handle(r)) {
                Ok(value) => {
                    query
                        .reply(query.key_expr().clone(), serde_json::to_vec(&value).unwrap_or_default())
                        .encoding(braco_msgs::JSON_ENCODING)
                        .await
                }
                Err(message) => query.reply_err(message).await,
            };
            if let Err(e) = sent {
                tracing::warn!("could not answer a parameter query: {e}");
            }
        }
    }))
}
