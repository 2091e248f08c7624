//! Encoding and decoding of messages: postcard (default) and JSON.

use serde::{de::DeserializeOwned, Serialize};

/// The Zenoh encoding of postcard payloads; the schema (after `;`) is the message type.
pub const POSTCARD_ENCODING: &str = "application/postcard";
/// The Zenoh encoding of JSON payloads.
pub const JSON_ENCODING: &str = "application/json";

/// How a publisher writes its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Compact binary, tagged `application/postcard;<Type>`. The default.
    #[default]
    Postcard,
    /// Human-readable, tagged `application/json`: for scripts without the codec module.
    Json,
}

impl Format {
    /// The Zenoh encoding string for a message of type `type_name` in this format.
    pub fn encoding(self, type_name: &str) -> String {
        match self {
            Format::Postcard => format!("{POSTCARD_ENCODING};{type_name}"),
            Format::Json => JSON_ENCODING.to_string(),
        }
    }
}

impl std::str::FromStr for Format {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        parse_name(&s.to_ascii_lowercase(), "format", "`postcard` or `json`")
    }
}

/// A name that is none of an enum's (a format, a mode), with the ones there are.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{given}`: use {known}")]
pub struct UnknownName {
    /// What was named (`format`, `mode`).
    pub what: &'static str,
    /// As given.
    pub given: String,
    /// The names there are, in words.
    pub known: &'static str,
}

/// An enum by its serde name (`"json"` → [`Format::Json`]): the one `FromStr` of braco's
/// named enums, so that a name is spelled once, in the enum's serde attributes.
///
/// ```
/// use braco_msgs::Format;
/// assert_eq!("JSON".parse::<Format>().unwrap(), Format::Json);
/// assert_eq!("xml".parse::<Format>().unwrap_err().to_string(), "unknown format `xml`: use `postcard` or `json`");
/// ```
pub fn parse_name<T: DeserializeOwned>(given: &str, what: &'static str, known: &'static str) -> Result<T, UnknownName> {
    serde_json::from_value(serde_json::Value::String(given.to_string())).map_err(|_| UnknownName { what, given: given.to_string(), known })
}

/// A payload that could not be read as the expected message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("expected a {expected} message ({encoding}): {reason}")]
pub struct DecodeError {
    /// The message type that was expected.
    pub expected: &'static str,
    /// The encoding the payload came with (`untagged` when none).
    pub encoding: String,
    /// What was wrong, in words.
    pub reason: String,
}

/// A braco message: serializable both ways, with a type name.
pub trait Message: Serialize + DeserializeOwned + Send + Sync + 'static {
    /// The type's name: the postcard schema and the CLI's `--type`.
    const TYPE: &'static str;

    /// Encodes the message in `format`.
    fn encode(&self, format: Format) -> Vec<u8> {
        self.encode_into(format, Vec::new())
    }

    /// Encodes the message in `format` at the end of `buf`. A publisher passes a buffer
    /// sized like its last message, so that the encoding allocates once.
    fn encode_into(&self, format: Format, mut buf: Vec<u8>) -> Vec<u8> {
        // Serializing these plain structs to a Vec cannot fail.
        match format {
            Format::Postcard => postcard::to_extend(self, buf).unwrap_or_default(),
            Format::Json => match serde_json::to_writer(&mut buf, self) {
                Ok(()) => buf,
                Err(_) => Vec::new(),
            },
        }
    }

    /// Builds the message from a JSON value. Types with a shorter JSON form
    /// (a bare number for [`crate::Float64`]) accept it here too.
    fn from_json(value: serde_json::Value) -> Result<Self, serde_json::Error> {
        serde_json::from_value(value)
    }

    /// Decodes a payload whatever its format, given the Zenoh encoding it came with.
    ///
    /// - `application/postcard[;Type]`: postcard; a schema naming another type is an error.
    /// - `application/json`, `text/*`, or no encoding: JSON. Untagged bytes that are not
    ///   JSON are tried as postcard, since some clients send no encoding.
    fn decode(payload: &[u8], encoding: Option<&str>) -> Result<Self, DecodeError> {
        let enc = encoding.unwrap_or("").trim();
        let err = |reason: String| DecodeError {
            expected: Self::TYPE,
            encoding: if enc.is_empty() { "untagged".into() } else { enc.to_string() },
            reason,
        };
        let (base, schema) = match enc.split_once(';') {
            Some((b, s)) => (b, Some(s)),
            None => (enc, None),
        };
        match base {
            POSTCARD_ENCODING => {
                if let Some(s) = schema.filter(|s| !s.is_empty() && *s != Self::TYPE) {
                    return Err(err(format!("the payload is a {s}, not a {}", Self::TYPE)));
                }
                decode_postcard(payload).map_err(err)
            }
            JSON_ENCODING | "text/json" | "text/plain" => decode_json(payload).map_err(err),
            "" | "zenoh/bytes" | "zenoh/string" | "application/octet-stream" => match decode_json::<Self>(payload) {
                Ok(m) => Ok(m),
                Err(json_err) => match decode_postcard::<Self>(payload) {
                    Ok(m) if std::str::from_utf8(payload).is_err() => Ok(m),
                    _ => Err(err(json_err)),
                },
            },
            other => Err(err(format!("unsupported encoding `{other}`: send {JSON_ENCODING} or {POSTCARD_ENCODING}"))),
        }
    }
}

fn decode_postcard<T: Message>(payload: &[u8]) -> Result<T, String> {
    match postcard::take_from_bytes::<T>(payload) {
        Ok((msg, [])) => Ok(msg),
        Ok((_, rest)) => Err(format!("{} trailing bytes after the message: is it another type?", rest.len())),
        Err(e) => Err(format!("not valid postcard: {e}")),
    }
}

fn decode_json<T: Message>(payload: &[u8]) -> Result<T, String> {
    let text = std::str::from_utf8(payload).map_err(|_| format!("not text ({} bytes of binary): send JSON", payload.len()))?;
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| format!("not JSON ({e}): {}", preview(text)))?;
    T::from_json(value).map_err(|e| format!("wrong JSON shape: {e}"))
}

fn preview(text: &str) -> String {
    let t: String = text.chars().take(60).collect();
    if t.len() < text.len() {
        format!("`{t}…`")
    } else {
        format!("`{t}`")
    }
}
