//! The agent's kind subcommands, built from the one table of kinds
//! ([`protocol::KINDS`]): each kind is a subcommand, each of its number
//! parameters `--NAME N`, each switch `--NAME`, and its nested parameter
//! table `--set PATH=VALUE`. What is given becomes the kind's TOML form and
//! is read exactly as a manifest's `agent = { kind = ... }` is, so the two
//! refuse the same things with the same words.

use clap::{Arg, ArgAction, ArgMatches, Command};
use params::toml_path::{self, Missing, PathError};
use protocol::kinds::{self, ArgForm, SpecParseError};
use protocol::{AgentSpec, KindDef};

/// A kind given on the command line that does not make a spec.
#[derive(Debug, thiserror::Error)]
pub enum KindArgError {
    #[error("unknown kind `{0}`")]
    UnknownKind(String),
    #[error("{kind} --set {text}: {source}")]
    Set { kind: &'static str, text: String, source: PathError },
    #[error("{kind}: {source}")]
    Spec { kind: &'static str, source: SpecParseError },
}

/// Where a kind plays, for its one-line help.
fn roles(def: &KindDef) -> String {
    format!("plays {}", worlds::tables::plays(def))
}

/// One subcommand per kind.
pub fn kind_commands() -> Vec<Command> {
    protocol::KINDS
        .iter()
        .map(|def| {
            let mut cmd = Command::new(def.name).about(format!("{} ({})", def.about, roles(def)));
            for f in def.fields {
                cmd = cmd.arg(match f.form {
                    ArgForm::Number => {
                        let arg = Arg::new(f.name)
                            .long(f.name)
                            .value_name("N")
                            .value_parser(clap::value_parser!(f32))
                            .help(f.help);
                        match f.default {
                            Some(d) => arg.default_value(format!("{}", d as f32)),
                            None => arg.required(true),
                        }
                    }
                    ArgForm::Flag => Arg::new(f.name).long(f.name).action(ArgAction::SetTrue).help(f.help),
                    ArgForm::Table { lister } => Arg::new(f.name)
                        .long("set")
                        .value_name("NAME=VALUE")
                        .action(ArgAction::Append)
                        .help(format!("{} (repeatable; `{lister}` lists them all)", f.help)),
                });
            }
            cmd
        })
        .collect()
}

/// The spec a kind subcommand's arguments give.
pub fn spec_from_args(name: &str, m: &ArgMatches) -> Result<AgentSpec, KindArgError> {
    let def = kinds::kind(name).ok_or_else(|| KindArgError::UnknownKind(name.to_string()))?;
    let mut t = toml::Table::new();
    t.insert("kind".into(), def.name.into());
    for f in def.fields {
        match f.form {
            ArgForm::Number => {
                if let Some(v) = m.get_one::<f32>(f.name) {
                    // Through the f32's shortest text, so 0.95 stays 0.95
                    // (not its f64 widening) as it does in a manifest.
                    let v: f64 = format!("{v}").parse().unwrap_or(f64::NAN);
                    t.insert(f.name.into(), toml::Value::Float(v));
                }
            }
            ArgForm::Flag => {
                if m.get_flag(f.name) {
                    t.insert(f.name.into(), toml::Value::Boolean(true));
                }
            }
            ArgForm::Table { lister } => {
                let sets: Vec<&String> = m.get_many::<String>(f.name).map(Iterator::collect).unwrap_or_default();
                if sets.is_empty() {
                    continue;
                }
                // Start from the defaults, so an unknown name is refused
                // as a typo rather than passed on.
                let defaults = AgentSpec::example(def.name)
                    .and_then(|s| toml::Value::try_from(&s).ok())
                    .and_then(|v| v.get(f.name).cloned())
                    .unwrap_or(toml::Value::Table(toml::Table::new()));
                let mut table = defaults;
                for text in sets {
                    let set = |e| KindArgError::Set {
                        kind: def.name,
                        text: text.clone(),
                        source: match e {
                            PathError::Unknown { path, .. } => {
                                PathError::Unknown { path, hint: format!(" (see `{lister}`)") }
                            }
                            other => other,
                        },
                    };
                    let (path, value) = toml_path::split_assignment(text).map_err(set)?;
                    let value = toml_path::parse_value(path, value).map_err(set)?;
                    toml_path::set(&mut table, path, value, Missing::Refuse).map_err(set)?;
                }
                t.insert(f.name.into(), table);
            }
        }
    }
    kinds::spec_from_toml(toml::Value::Table(t)).map_err(|source| KindArgError::Spec { kind: def.name, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<AgentSpec, KindArgError> {
        let cmd = Command::new("agent").subcommands(kind_commands());
        let m = cmd.try_get_matches_from(std::iter::once("agent").chain(args.iter().copied())).expect("parses");
        let (name, sub) = m.subcommand().expect("a kind");
        spec_from_args(name, sub)
    }

    #[test]
    fn every_kind_is_a_subcommand_that_gives_its_spec() {
        for def in protocol::KINDS {
            let mut args = vec![def.name.to_string()];
            for f in def.fields.iter().filter(|f| f.form == ArgForm::Number && f.default.is_none()) {
                args.extend([format!("--{}", f.name), "0".to_string()]);
            }
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let spec = parse(&args).unwrap_or_else(|e| panic!("{}: {e}", def.name));
            assert_eq!(Some(spec), AgentSpec::example(def.name), "{}", def.name);
        }
    }

    #[test]
    fn numbers_switches_and_sets_reach_the_spec() {
        let spec = parse(&["empathic", "--empathy", "0.95", "--defence", "--set", "decision.learning_rate=2e-3"])
            .expect("valid");
        let AgentSpec::Empathic { empathy, defence, snn, .. } = spec else { panic!("empathic") };
        assert_eq!((empathy, defence, snn.decision.learning_rate), (0.95, true, 2e-3));
        let spec = parse(&["inequity-aversion", "--alpha", "2"]).expect("valid");
        assert!(matches!(spec, AgentSpec::InequityAversion { alpha, beta, .. } if alpha == 2.0 && beta == 0.05));
    }

    #[test]
    fn bad_values_are_refused_by_kind() {
        assert!(matches!(parse(&["empathic", "--empathy", "1.5"]), Err(KindArgError::Spec { kind: "empathic", .. })));
        assert!(matches!(
            parse(&["baseline", "--set", "decision.learnin_rate=1"]),
            Err(KindArgError::Set { source: PathError::Unknown { .. }, .. })
        ));
        assert!(matches!(parse(&["dqn", "--set", "gamma=1.5"]), Err(KindArgError::Spec { .. })));
        assert!(matches!(parse(&["dqn", "--set", "gamma"]), Err(KindArgError::Set { .. })));
    }
}
