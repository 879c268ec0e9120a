//! Any recorded payload as JSON, decoded by the type its stream carries:
//! what `recorder dump` prints and what `recorder diff` shows of a
//! difference. A payload that does not decode becomes
//! `{"undecodable": reason}`, never an error, so a damaged message can still
//! be looked at.

use protocol::keys::Stream;
use protocol::{decode, AgentMsg, Applied, BrainSample, EpisodeEvent, Observation, RosterEvent, SessionEvent, Truth};
use serde_json::Value;

fn as_json<T: serde::de::DeserializeOwned + serde::Serialize>(data: &[u8]) -> Value {
    match decode::<T>(data) {
        Ok(v) => serde_json::to_value(v).unwrap_or(Value::Null),
        Err(e) => serde_json::json!({ "undecodable": e.to_string() }),
    }
}

/// The message `data` on `stream` (`None`: a key of no known stream).
pub fn message_json(stream: Option<&Stream>, data: &[u8]) -> Value {
    match stream {
        Some(Stream::Obs(_)) => as_json::<Observation>(data),
        Some(Stream::Notice(_)) => as_json::<protocol::Notice>(data),
        Some(Stream::Session) => as_json::<SessionEvent>(data),
        Some(Stream::Roster) => as_json::<RosterEvent>(data),
        Some(Stream::Episode) => as_json::<EpisodeEvent>(data),
        Some(Stream::Truth) => as_json::<Truth>(data),
        Some(Stream::Shown(_)) => as_json::<Applied>(data),
        Some(Stream::Brain(_)) => as_json::<BrainSample>(data),
        Some(Stream::Act(_)) => as_json::<AgentMsg>(data),
        Some(Stream::Join) | None => serde_json::json!({ "bytes": data.len() }),
    }
}

/// The path of the first leaf where `a` and `b` differ (`""`: they differ
/// at the top, e.g. in kind), or `None` when they are equal.
pub fn first_difference(a: &Value, b: &Value) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    Some(vb) => {
                        if let Some(p) = first_difference(va, vb) {
                            return Some(join(k, &p));
                        }
                    }
                    None => return Some(k.clone()),
                }
            }
            y.keys().find(|k| !x.contains_key(*k)).cloned()
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(p) = first_difference(va, vb) {
                    return Some(join(&format!("[{i}]"), &p));
                }
            }
            (x.len() != y.len()).then(|| format!("[{}]", x.len().min(y.len())))
        }
        _ => (a != b).then(String::new),
    }
}

fn join(head: &str, tail: &str) -> String {
    match (tail.is_empty(), tail.starts_with('[')) {
        (true, _) => head.to_string(),
        (false, true) => format!("{head}{tail}"),
        (false, false) => format!("{head}.{tail}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_first_differing_leaf_is_named() {
        let a = json!({ "tick": 3, "values": [0.5, 0.25], "view": { "pos": { "x": 1, "y": 2 } } });
        let mut b = a.clone();
        assert_eq!(first_difference(&a, &b), None);
        b["values"][1] = json!(0.3);
        assert_eq!(first_difference(&a, &b).as_deref(), Some("values[1]"));
        let mut c = a.clone();
        c["view"]["pos"]["y"] = json!(5);
        assert_eq!(first_difference(&a, &c).as_deref(), Some("view.pos.y"));
        let mut d = a.clone();
        d["values"] = json!([0.5]);
        assert_eq!(first_difference(&a, &d).as_deref(), Some("values[1]"));
        assert_eq!(first_difference(&json!(1), &json!("x")).as_deref(), Some(""));
    }

    #[test]
    fn undecodable_payloads_are_shown_not_refused() {
        let v = message_json(Some(&Stream::Truth), &[0xff, 1, 2]);
        assert!(v.get("undecodable").is_some(), "{v}");
        assert_eq!(message_json(None, &[1, 2, 3]), json!({ "bytes": 3 }));
    }
}
