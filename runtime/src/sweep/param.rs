//! A sweep's varied parameters as given (`--param path=v1,v2,...` or
//! `path=start:end:step`), parsed apart from the plan so that the
//! env-server's errors can name a refused one.

use params::toml_path;

/// One varied parameter: a dotted path into the manifest (array elements by
/// index, e.g. `slots.0.agent.empathy`) and the TOML values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub path: String,
    pub values: Vec<String>,
}

/// Parses `path=v1,v2,...` or `path=start:end:step` (numbers, inclusive).
pub fn parse_param(s: &str) -> std::result::Result<Param, ParamError> {
    let (path, values) = toml_path::split_assignment(s)?;
    let path = path.to_string();
    let list: Vec<String> = if let [a, b, c] = values.split(':').collect::<Vec<_>>()[..] {
        let (start, end, step): (f64, f64, f64) = (number(s, a)?, number(s, b)?, number(s, c)?);
        if !(step > 0.0 && end >= start && (end - start) / step <= 10_000.0) {
            return Err(ParamError::BadRange(s.to_string()));
        }
        let n = ((end - start) / step + 1e-9).floor() as usize;
        (0..=n).map(|i| format!("{}", ((start + i as f64 * step) * 1e6).round() / 1e6)).collect()
    } else {
        split_top_level(values).into_iter().map(|v| v.trim().to_string()).filter(|v| !v.is_empty()).collect()
    };
    if list.is_empty() {
        return Err(ParamError::NoValues(s.to_string()));
    }
    Ok(Param { path, values: list })
}

/// A `--param` refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error(transparent)]
    Path(#[from] toml_path::PathError),
    #[error("`{text}`: `{part}` is not a number")]
    NotANumber { text: String, part: String },
    #[error("`{0}`: need start ≤ end, a positive step and at most 10 000 steps")]
    BadRange(String),
    #[error("`{0}`: no values")]
    NoValues(String),
}

fn number(text: &str, part: &str) -> std::result::Result<f64, ParamError> {
    part.trim().parse().map_err(|_| ParamError::NotANumber { text: text.to_string(), part: part.to_string() })
}

/// Splits at commas outside braces, brackets and quotes, so a list may hold
/// inline tables: `{ kind = "a", x = 1 },{ kind = "b" }`.
fn split_top_level(s: &str) -> Vec<&str> {
    let (mut out, mut depth, mut quoted, mut start) = (Vec::new(), 0i32, false, 0);
    for (i, c) in s.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '{' | '[' if !quoted => depth += 1,
            '}' | ']' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_parse_lists_and_ranges() {
        let p = parse_param("slots.0.agent.empathy=0:1:0.05").expect("range");
        assert_eq!(p.values.len(), 21);
        assert_eq!((p.values[0].as_str(), p.values[3].as_str(), p.values[20].as_str()), ("0", "0.15", "1"));
        let p = parse_param("rescue.perceive_situation=true,false").expect("list");
        assert_eq!(p.values, vec!["true", "false"]);
        let p = parse_param(r#"slots.1.agent={ kind = "wanderer" },{ kind = "deceptive", deception = 0.5 }"#)
            .expect("tables");
        assert_eq!(p.values, vec![r#"{ kind = "wanderer" }"#, r#"{ kind = "deceptive", deception = 0.5 }"#]);
        assert!(matches!(parse_param("noequals"), Err(ParamError::Path(_))));
        assert_eq!(parse_param("a=1:0:0.1"), Err(ParamError::BadRange("a=1:0:0.1".into())));
        assert!(matches!(parse_param("a=1:x:0.1"), Err(ParamError::NotANumber { .. })));
    }
}
