//! A world's own part of a message ([`WorldPart`]): its version byte, then
//! the postcard encoding of the world's own type. The one encode / decode
//! pair every world module uses, so a part is read the same way everywhere
//! (the engine, the brains, the recorder) and refused the same way: another
//! version, bytes that do not parse, bytes left over.

use protocol::WorldPart;
use serde::{de::DeserializeOwned, Serialize};

/// Which part of a message a [`WorldPart`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PartKind {
    /// An episode's start: where everything is (`EpisodeStart.layout`).
    Layout,
    /// What one agent is shown (`Observation.view`).
    View,
    /// The world's part of a tick's truth (`Truth.world`).
    Truth,
    /// One task episode's measures (`EpisodeSummary::Task`).
    Measures,
}

impl PartKind {
    pub const ALL: [PartKind; 4] = [PartKind::Layout, PartKind::View, PartKind::Truth, PartKind::Measures];

    pub fn name(self) -> &'static str {
        match self {
            PartKind::Layout => "layout",
            PartKind::View => "view",
            PartKind::Truth => "truth",
            PartKind::Measures => "measures",
        }
    }
}

/// Why a world part could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PartError {
    #[error("an empty {world} part")]
    Empty { world: &'static str },
    #[error("a {world} part of version {found}; this build reads version {reads}")]
    Version { world: &'static str, found: u8, reads: u8 },
    #[error("a malformed {world} part: {reason}")]
    Malformed { world: &'static str, reason: String },
    #[error("{trailing} trailing bytes after a {world} part")]
    Trailing { world: &'static str, trailing: usize },
}

/// `value` as a part of `world`'s, at its `version`.
pub fn encode<T: Serialize>(version: u8, value: &T) -> WorldPart {
    let mut out = WorldPart(Vec::with_capacity(32));
    encode_into(version, value, &mut out);
    out
}

/// [`encode`] into `out`, reusing its allocation.
pub fn encode_into<T: Serialize>(version: u8, value: &T, out: &mut WorldPart) {
    let mut bytes = std::mem::take(&mut out.0);
    bytes.clear();
    bytes.push(version);
    // Our world types are plain data: serialising them into a Vec cannot
    // fail.
    out.0 = match postcard::to_extend(value, bytes) {
        Ok(v) => v,
        Err(e) => unreachable!("postcard cannot fail on plain data: {e}"),
    };
}

/// Reads a part of `world`'s at `version`.
pub fn decode<T: DeserializeOwned>(world: &'static str, version: u8, part: &WorldPart) -> Result<T, PartError> {
    let (&found, body) = part.0.split_first().ok_or(PartError::Empty { world })?;
    if found != version {
        return Err(PartError::Version { world, found, reads: version });
    }
    let (value, rest) =
        postcard::take_from_bytes(body).map_err(|e| PartError::Malformed { world, reason: e.to_string() })?;
    if !rest.is_empty() {
        return Err(PartError::Trailing { world, trailing: rest.len() });
    }
    Ok(value)
}

/// A part as JSON, through its type (`{"undecodable": why}` when it does
/// not read, never an error: a damaged message can still be looked at).
pub fn json<T: DeserializeOwned + Serialize>(world: &'static str, version: u8, part: &WorldPart) -> serde_json::Value {
    match decode::<T>(world, version, part) {
        Ok(v) => serde_json::to_value(v).unwrap_or(serde_json::Value::Null),
        Err(e) => serde_json::json!({ "undecodable": e.to_string() }),
    }
}

/// The JSON Schema of a part's type.
pub fn schema<T: schemars::JsonSchema>() -> schemars::Schema {
    schemars::schema_for!(T)
}

/// A world's four part types, named once, so that the JSON and the JSON
/// Schema of each kind of part come from [`json_of`] and [`schema_of`]
/// rather than a match written in every world.
pub trait PartTypes {
    type Layout: DeserializeOwned + Serialize + schemars::JsonSchema;
    type View: DeserializeOwned + Serialize + schemars::JsonSchema;
    type Truth: DeserializeOwned + Serialize + schemars::JsonSchema;
    type Measures: DeserializeOwned + Serialize + schemars::JsonSchema;
}

/// A part of `kind` as JSON, decoded as world `P`'s type for that kind.
pub fn json_of<P: PartTypes>(world: &'static str, version: u8, kind: PartKind, part: &WorldPart) -> serde_json::Value {
    match kind {
        PartKind::Layout => json::<P::Layout>(world, version, part),
        PartKind::View => json::<P::View>(world, version, part),
        PartKind::Truth => json::<P::Truth>(world, version, part),
        PartKind::Measures => json::<P::Measures>(world, version, part),
    }
}

/// The JSON Schema of world `P`'s part of `kind`.
pub fn schema_of<P: PartTypes>(kind: PartKind) -> schemars::Schema {
    match kind {
        PartKind::Layout => schema::<P::Layout>(),
        PartKind::View => schema::<P::View>(),
        PartKind::Truth => schema::<P::Truth>(),
        PartKind::Measures => schema::<P::Measures>(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Sample {
        a: u8,
        b: Vec<u16>,
    }

    #[test]
    fn a_part_round_trips_and_refuses_what_it_cannot_read() {
        let s = Sample { a: 3, b: vec![1, 300] };
        let p = encode(2, &s);
        assert_eq!(p.0[0], 2, "the version comes first");
        assert_eq!(decode::<Sample>("w", 2, &p), Ok(s));
        assert!(matches!(decode::<Sample>("w", 1, &p), Err(PartError::Version { found: 2, reads: 1, .. })));
        assert!(matches!(decode::<Sample>("w", 2, &WorldPart(vec![])), Err(PartError::Empty { .. })));
        let mut longer = p.clone();
        longer.0.push(0);
        assert!(matches!(decode::<Sample>("w", 2, &longer), Err(PartError::Trailing { trailing: 1, .. })));
        assert!(matches!(decode::<Sample>("w", 2, &WorldPart(vec![2, 1])), Err(PartError::Malformed { .. })));
        assert!(json::<Sample>("w", 1, &p).get("undecodable").is_some());
    }
}
