//! `recorder export --format mcap-json`: a copy of each recording that
//! outside viewers decode (Foxglove's plot and raw-message panels, the
//! `mcap` readers): the same channels, topics, times and metadata, each
//! message as JSON (`message_encoding = "json"`) with its type's JSON Schema
//! declared on the channel (`schema encoding = "jsonschema"`, generated from
//! the protocol types with `schemars`, so it is the schema of exactly the
//! JSON the types serialise to, and a world's own parts — a view, a layout,
//! the truth's positions and events, an episode's measures, the names of
//! its acts — spliced in from the world's own types). Brain telemetry becomes an object with one
//! named number per value (`{"tick": …, "fe": …, "da": …}`) so a plot can
//! pick `…/brain/helper.da` by name.

use protocol::keys::{self, Stream};
use protocol::{decode, BrainSample};
use recorder::error::{Error, Result};
use recording::reader::Recording;
use std::collections::{BTreeMap, HashMap};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use worlds::part::PartKind;
use worlds::WorldDef;

/// The channel message encoding of the copy.
pub const MESSAGE_ENCODING: &str = "json";
/// The schema encoding of the copy.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// Sets the value at `path` (object keys; `*` for every element of an
/// array) to `new`, where it exists.
fn set_at(v: &mut serde_json::Value, path: &[&str], new: &serde_json::Value) {
    let Some((head, rest)) = path.split_first() else {
        *v = new.clone();
        return;
    };
    match (head, v) {
        (&"*", serde_json::Value::Array(items)) => items.iter_mut().for_each(|i| set_at(i, rest, new)),
        (key, serde_json::Value::Object(o)) => {
            if let Some(next) = o.get_mut(*key) {
                set_at(next, rest, new);
            }
        }
        _ => {}
    }
}

/// Splices a world's part schema into a message's at `path`: the part's
/// definitions join the message's.
fn splice(message: &mut serde_json::Value, path: &[&str], part: schemars::Schema) {
    let mut part = serde_json::to_value(part).unwrap_or_default();
    let defs = part.as_object_mut().and_then(|o| {
        o.remove("$schema");
        o.remove("$defs")
    });
    set_at(message, path, &part);
    if let (Some(serde_json::Value::Object(defs)), Some(o)) = (defs, message.as_object_mut()) {
        let into = o.entry("$defs").or_insert_with(|| serde_json::json!({}));
        if let Some(into) = into.as_object_mut() {
            for (k, d) in defs {
                into.entry(k).or_insert(d);
            }
        }
    }
}

/// The JSON Schema of what a stream carries in a session of `world`
/// (`names`: a brain stream's telemetry values).
fn schema(world: Option<&dyn WorldDef>, stream: Option<&Stream>, names: &[String]) -> serde_json::Value {
    let mut v = generic_schema(stream, names);
    let Some(w) = world else { return v };
    match stream {
        Some(Stream::Obs(_)) => splice(&mut v, &["properties", "view"], w.schema(PartKind::View)),
        Some(Stream::Truth) => splice(&mut v, &["properties", "world"], w.schema(PartKind::Truth)),
        Some(Stream::Episode) => {
            splice(&mut v, &["$defs", "EpisodeStart", "properties", "layout"], w.schema(PartKind::Layout));
            splice(
                &mut v,
                &["$defs", "EpisodeSummary", "oneOf", "*", "properties", "Task"],
                w.schema(PartKind::Measures),
            );
        }
        Some(Stream::Shown(_)) => {
            let acts: Vec<&str> = (0..=u8::MAX).filter_map(|a| w.act_name(protocol::Act(a))).collect();
            let act = serde_json::json!({ "anyOf": [{ "type": "string", "enum": acts }, { "type": "integer" }] });
            set_at(&mut v, &["properties", "act"], &act);
        }
        _ => {}
    }
    v
}

/// The schema of a stream's message type alone.
fn generic_schema(stream: Option<&Stream>, names: &[String]) -> serde_json::Value {
    use schemars::schema_for;
    let s = match stream {
        Some(Stream::Obs(_)) => schema_for!(protocol::Observation),
        Some(Stream::Notice(_)) => schema_for!(protocol::Notice),
        Some(Stream::Session) => schema_for!(protocol::SessionEvent),
        Some(Stream::Roster) => schema_for!(protocol::RosterEvent),
        Some(Stream::Episode) => schema_for!(protocol::EpisodeEvent),
        Some(Stream::Truth) => schema_for!(protocol::Truth),
        Some(Stream::Shown(_)) => schema_for!(protocol::Applied),
        Some(Stream::Act(_)) => schema_for!(protocol::AgentMsg),
        Some(Stream::Brain(_)) => {
            let mut props = serde_json::Map::new();
            props.insert("tick".into(), serde_json::json!({ "type": "integer", "minimum": 0 }));
            for n in names {
                props.insert(n.clone(), serde_json::json!({ "type": "number" }));
            }
            return serde_json::json!({
                "$schema": "https://json-schema.org/draft/2020-12/schema",
                "title": "BrainSample",
                "type": "object",
                "properties": props,
                "required": ["tick"],
            });
        }
        // Join queries are not recorded; anything else is kept as its size.
        Some(Stream::Join) | None => {
            return serde_json::json!({
                "type": "object",
                "properties": { "bytes": { "type": "integer", "minimum": 0 } },
            })
        }
    };
    // Foxglove wants `"type": "object"` at the top; every message is one
    // (an enum of them too: each variant is an object).
    let mut v = serde_json::to_value(&s).unwrap_or_default();
    if let Some(o) = v.as_object_mut() {
        o.entry("type").or_insert_with(|| "object".into());
    }
    v
}

/// A brain sample as an object of named values (values without a name, as
/// `v<i>`; a NaN, which JSON cannot hold, as null).
fn brain_json(data: &[u8], names: &[String]) -> serde_json::Value {
    let Ok(b) = decode::<BrainSample>(data) else { return serde_json::json!({ "bytes": data.len() }) };
    let mut o = serde_json::Map::new();
    o.insert("tick".into(), b.tick.into());
    for (i, v) in b.values.iter().enumerate() {
        let name = names.get(i).cloned().unwrap_or_else(|| format!("v{i}"));
        o.insert(name, serde_json::Number::from_f64(f64::from(*v)).map_or(serde_json::Value::Null, Into::into));
    }
    serde_json::Value::Object(o)
}

/// Writes the JSON copy of `input` into `out` as `<stem>.json.mcap`;
/// returns its path and how many messages it holds.
pub fn write(input: &Path, out: &Path) -> Result<(PathBuf, usize)> {
    let rec = Recording::read(input)?;
    let world = rec.world().or_else(|| recorder::summary::summarize(&rec).ok().map(|s| s.world));
    let def = rec.def();
    let stem = input.file_stem().map_or_else(|| "recording".into(), |s| s.to_string_lossy().into_owned());
    let path = out.join(format!("{stem}.json.mcap"));
    // Telemetry names per agent, from the session start and later joins.
    let names = world.as_ref().map(|w| super::rows::Agents::of(&rec, w).telemetry).unwrap_or_default();
    let mcap_err = |source| Error::Recording(recording::error::Error::Mcap { path: path.clone(), source });
    let mut bytes = Vec::new();
    {
        let mut w = mcap::WriteOptions::new()
            .profile("empathy-json")
            .library(format!("empathy-recorder {}", protocol::SOFTWARE_VERSION))
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .compression_level(1)
            .create(BufWriter::new(std::io::Cursor::new(&mut bytes)))
            .map_err(mcap_err)?;
        let mut channels: HashMap<&str, (u16, u32)> = HashMap::new();
        let none = Vec::new();
        for m in &rec.messages {
            let stream = world.as_ref().and_then(|w| keys::parse(w, &m.topic));
            let agent_names = match &stream {
                Some(Stream::Brain(a)) => names.get(a).unwrap_or(&none),
                _ => &none,
            };
            let (id, seq) = match channels.get_mut(&*m.topic) {
                Some(c) => c,
                None => {
                    let type_name = stream.as_ref().map_or("Unknown", |s| s.message_type());
                    let schema = serde_json::to_vec(&schema(def, stream.as_ref(), agent_names)).unwrap_or_default();
                    let sid =
                        w.add_schema(&format!("empathy.{type_name}"), SCHEMA_ENCODING, &schema).map_err(mcap_err)?;
                    let mut meta = BTreeMap::new();
                    meta.insert("protocol".to_string(), protocol::PROTOCOL_VERSION.to_string());
                    let cid = w.add_channel(sid, &m.topic, MESSAGE_ENCODING, &meta).map_err(mcap_err)?;
                    channels.entry(&*m.topic).or_insert((cid, 0))
                }
            };
            *seq += 1;
            let json = match &stream {
                Some(Stream::Brain(_)) => brain_json(&m.data, agent_names),
                s => recording::json::message_json(def, s.as_ref(), &m.data),
            };
            let data = serde_json::to_vec(&json).unwrap_or_default();
            let header = mcap::records::MessageHeader {
                channel_id: *id,
                sequence: *seq,
                log_time: m.log_time_ns,
                publish_time: m.log_time_ns,
            };
            w.write_to_known_channel(&header, &data).map_err(mcap_err)?;
        }
        for (name, fields) in &rec.metadata {
            w.write_metadata(&mcap::records::Metadata { name: name.clone(), metadata: fields.clone() })
                .map_err(mcap_err)?;
        }
        w.finish().map_err(mcap_err)?;
    }
    protocol::durable::write_atomic(&path, &bytes).map_err(Error::io("write", &path))?;
    Ok((path, rec.messages.len()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::AgentId;

    #[test]
    fn a_brain_sample_becomes_named_values() {
        let names = vec!["fe".to_string(), "da".to_string()];
        let data = protocol::encode(&BrainSample { tick: 7, values: vec![0.5, f32::NAN, 2.0] });
        let j = brain_json(&data, &names);
        assert_eq!(j, serde_json::json!({ "tick": 7, "fe": 0.5, "da": null, "v2": 2.0 }));
        let s = schema(None, Some(&Stream::Brain(AgentId::new("a").expect("id"))), &names);
        assert_eq!(s["properties"]["fe"]["type"], "number");
    }

    #[test]
    fn every_recorded_type_has_a_schema() {
        let a = AgentId::new("a").expect("id");
        let slot = protocol::SlotName::new("s").expect("id");
        for stream in [
            Stream::Obs(a.clone()),
            Stream::Notice(a.clone()),
            Stream::Session,
            Stream::Roster,
            Stream::Episode,
            Stream::Truth,
            Stream::Shown(slot),
            Stream::Act(a),
        ] {
            for world in worlds::WORLDS {
                let s = schema(Some(*world), Some(&stream), &[]);
                assert!(s.get("$schema").is_some() && s["type"] == "object", "{stream:?}: {s}");
                assert!(!s.to_string().contains("#/$defs/WorldPart"), "a world part is spliced in: {stream:?}: {s}");
            }
        }
    }
}
