//! Setting one value of a TOML document by a dotted path
//! (`slots.0.agent.empathy`, `decision.learning_rate`): the one
//! implementation behind sweep parameters (`--param`, `--set`), the agent's
//! `--set`, and the parameter setters of the brain configurations.

use serde::{de::DeserializeOwned, Serialize};

/// Why a path or value was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    #[error("`{0}`: expected PATH=VALUE")]
    NotAnAssignment(String),
    #[error("`{path} = {text}`: not a TOML value ({reason}); quote strings")]
    NotAValue { path: String, text: String, reason: String },
    #[error("`{path}`: `{part}` indexes an array")]
    NotAnIndex { path: String, part: String },
    #[error("`{path}`: index {index} of {len}")]
    OutOfBounds { path: String, index: usize, len: usize },
    #[error("`{path}`: `{part}` is inside a value, not a table")]
    NotATable { path: String, part: String },
    #[error("`{path}`: no such parameter{hint}")]
    Unknown { path: String, hint: String },
    #[error("`{path} = {text}`: {reason}")]
    Rejected { path: String, text: String, reason: String },
}

/// Whether [`set`] may add keys that are not there yet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Missing {
    /// Add them (and tables on the way): a manifest's optional sections.
    Create,
    /// Refuse them: a parameter set, where a new key is a typo.
    Refuse,
}

/// Splits `PATH=VALUE`, trimming both.
pub fn split_assignment(s: &str) -> Result<(&str, &str), PathError> {
    let (path, value) = s.split_once('=').ok_or_else(|| PathError::NotAnAssignment(s.to_string()))?;
    let path = path.trim();
    if path.is_empty() {
        return Err(PathError::NotAnAssignment(s.to_string()));
    }
    Ok((path, value.trim()))
}

/// Parses one TOML value (`0.5`, `true`, `"text"`, `{ kind = "x" }`).
pub fn parse_value(path: &str, text: &str) -> Result<toml::Value, PathError> {
    let not = |reason: String| PathError::NotAValue { path: path.to_string(), text: text.to_string(), reason };
    let mut t: toml::Table =
        format!("v = {text}").parse().map_err(|e: toml::de::Error| not(e.message().trim().to_string()))?;
    t.remove("v").ok_or_else(|| not("no value".to_string()))
}

/// Sets `path` in `root` to `value`; array elements are named by index.
pub fn set(root: &mut toml::Value, path: &str, value: toml::Value, missing: Missing) -> Result<(), PathError> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut cur = root;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if !t.contains_key(*part) && missing == Missing::Refuse {
                    return Err(PathError::Unknown { path: path.to_string(), hint: String::new() });
                }
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let index: usize = part
                    .parse()
                    .map_err(|_| PathError::NotAnIndex { path: path.to_string(), part: part.to_string() })?;
                let len = a.len();
                let el = a.get_mut(index).ok_or(PathError::OutOfBounds { path: path.to_string(), index, len })?;
                if last {
                    *el = value;
                    return Ok(());
                }
                el
            }
            _ => return Err(PathError::NotATable { path: path.to_string(), part: part.to_string() }),
        };
    }
    Ok(())
}

/// Sets one parameter of a configuration struct by its dotted name from a
/// TOML value text, checking name and type: the struct is written out,
/// the value set where one already is, and the result read back.
pub fn set_field<T: Serialize + DeserializeOwned>(
    cfg: &mut T,
    path: &str,
    text: &str,
    lister: &str,
) -> Result<(), PathError> {
    let value = parse_value(path, text)?;
    let rejected = |reason: String| PathError::Rejected { path: path.to_string(), text: text.to_string(), reason };
    let mut all = toml::Value::try_from(&*cfg).map_err(|e| rejected(e.to_string()))?;
    set(&mut all, path, value, Missing::Refuse).map_err(|e| match e {
        PathError::Unknown { path, .. } => PathError::Unknown { path, hint: format!(" (see `{lister}`)") },
        other => other,
    })?;
    *cfg = all.try_into().map_err(|e: toml::de::Error| rejected(e.message().to_string()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> toml::Value {
        toml::Value::Table("[world]\nid = \"a\"\n[[slots]]\nname = \"h\"\n".parse().expect("toml"))
    }

    #[test]
    fn sets_tables_and_array_elements() {
        let mut v = doc();
        set(&mut v, "slots.0.name", "w".into(), Missing::Create).expect("set");
        set(&mut v, "rescue.episodes", toml::Value::Integer(3), Missing::Create).expect("new table");
        assert_eq!(v["slots"][0]["name"].as_str(), Some("w"));
        assert_eq!(v["rescue"]["episodes"].as_integer(), Some(3));
        assert!(matches!(set(&mut v, "slots.4.name", 1.into(), Missing::Create), Err(PathError::OutOfBounds { .. })));
        assert!(matches!(set(&mut v, "slots.x", 1.into(), Missing::Create), Err(PathError::NotAnIndex { .. })));
        assert!(matches!(set(&mut v, "world.id.x", 1.into(), Missing::Create), Err(PathError::NotATable { .. })));
        assert!(matches!(set(&mut v, "world.seeed", 1.into(), Missing::Refuse), Err(PathError::Unknown { .. })));
    }

    #[test]
    fn values_and_assignments_parse() {
        assert_eq!(parse_value("p", "2e-3"), Ok(toml::Value::Float(2e-3)));
        assert!(matches!(parse_value("p", "fast"), Err(PathError::NotAValue { .. })));
        assert_eq!(split_assignment(" a.b = 1 "), Ok(("a.b", "1")));
        assert!(split_assignment("a.b").is_err() && split_assignment("=1").is_err());
    }
}
