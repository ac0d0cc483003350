//! Typed warnings, shared conventions.
//!
//! A marginal result is not an error: it comes back with a typed status and typed warnings. Each
//! stage has its own warning enum (for example [`crate::PlacementWarning`] and
//! [`crate::AnalysisWarning`]), every one of them with a [`Display`](std::fmt::Display) that reads
//! as a sentence and a stable snake_case [`kind`](crate::PlacementWarning::kind).
//!
//! In JSON (the CLI's `--json`, serde) a warning is an object with its `kind`, its `message` (the
//! `Display` text) and its data fields, for example
//! `{"kind": "ill_conditioned", "condition": 3.2e13, "threshold": 1e12, "message": "..."}`.
//! On deserialization the `message` is ignored (it is recomputed from the data).

/// Serde helper for a `Vec` of warnings: each element is written as its internally tagged serde
/// form plus a `message` field with its `Display` text. Use it as
/// `#[serde(with = "luenberger::warning::serde_list")]` on a field of your own report type.
pub mod serde_list {
    use serde::de::DeserializeOwned;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    use std::fmt::Display;

    #[derive(Serialize)]
    struct Out<'a, T> {
        #[serde(flatten)]
        warning: &'a T,
        message: String,
    }

    #[derive(Deserialize)]
    #[serde(bound = "T: DeserializeOwned")]
    struct In<T> {
        #[serde(flatten)]
        warning: T,
    }

    /// Writes each warning as its tagged form plus `message`.
    ///
    /// # Errors
    /// The serializer's.
    pub fn serialize<S: Serializer, T: Serialize + Display>(v: &[T], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|w| Out { warning: w, message: w.to_string() }))
    }

    /// Reads the tagged forms back (the `message` is ignored).
    ///
    /// # Errors
    /// The deserializer's, or an unknown `kind`.
    pub fn deserialize<'de, D: Deserializer<'de>, T: DeserializeOwned>(d: D) -> Result<Vec<T>, D::Error> {
        let v: Vec<In<T>> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|w| w.warning).collect())
    }
}
