//! A sweep's plan: the varied parameters (`--param`), the fixed settings
//! (`--set`), and one generated, validated manifest per run, written before
//! anything starts so the recordings explain themselves.

use super::SweepConfig;
use crate::error::{Error, Result};
use params::toml_path::{self, Missing};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use worlds::Manifest;

/// One generated run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run {
    pub name: String,
    pub manifest: PathBuf,
    pub recording: PathBuf,
    pub results: PathBuf,
    pub log: PathBuf,
    pub seed: u64,
    /// `(path, value)` for every varied parameter.
    pub values: Vec<(String, String)>,
}

/// Replaces `{name}` in every string of `v` by its value.
fn substitute(v: &mut toml::Value, vars: &[(String, String)]) {
    match v {
        toml::Value::String(s) if s.contains('{') => {
            for (k, val) in vars {
                *s = s.replace(&format!("{{{k}}}"), val);
            }
        }
        toml::Value::Table(t) => t.iter_mut().for_each(|(_, v)| substitute(v, vars)),
        toml::Value::Array(a) => a.iter_mut().for_each(|v| substitute(v, vars)),
        _ => {}
    }
}

/// A free loopback port (bound and released at once).
pub fn free_port() -> Result<u16> {
    let bound = std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr());
    Ok(bound.map_err(Error::io("find a free port on", "127.0.0.1"))?.port())
}

fn label(path: &str, value: &str) -> String {
    let key = path.rsplit('.').next().unwrap_or(path);
    let v: String = value
        .chars()
        .filter_map(|c| match c {
            '.' => Some('p'),
            '-' => Some('m'),
            c if c.is_ascii_alphanumeric() => Some(c),
            _ => None,
        })
        .collect();
    // An inline table (`{ kind = "wanderer" }`) reads as its values.
    let v = v.replace("kind", "");
    format!("{key}{v}")
}

/// Generates and validates every run's manifest (nothing runs yet).
pub fn plan(cfg: &SweepConfig) -> Result<Vec<Run>> {
    let base = Manifest::load(&cfg.base)?;
    let text = &base.text;
    let mut combos: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for p in &cfg.params {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                p.values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((p.path.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    let seeds = if cfg.seeds.is_empty() { vec![base.world.seed] } else { cfg.seeds.clone() };
    for dir in [cfg.out.join("manifests"), cfg.out.join("logs")] {
        std::fs::create_dir_all(&dir).map_err(Error::io("create", &dir))?;
    }
    let mut runs = Vec::new();
    for values in &combos {
        for &seed in &seeds {
            let mut name: Vec<String> = values.iter().map(|(p, v)| label(p, v)).collect();
            name.push(format!("seed{seed}"));
            let name = name.join("-");
            // Parsed once already, by Manifest::load.
            let mut doc: toml::Value =
                toml::from_str(text).map_err(|e| Error::usage(format!("{}: {}", cfg.base.display(), e.message())))?;
            let world = format!("{}-{name}", base.world.id);
            let port = free_port()?;
            for (path, v) in [
                ("world.id", toml::Value::String(world.clone())),
                ("world.seed", toml::Value::Integer(seed as i64)),
                ("network.endpoint", toml::Value::String(format!("tcp/127.0.0.1:{port}"))),
                ("recorder.required", toml::Value::Boolean(true)),
            ] {
                toml_path::set(&mut doc, path, v, Missing::Create)?;
            }
            // Strings may name the run: {run}, {out}, {seed}, and {KEY} for
            // the value of the varied parameter whose path ends in KEY. A
            // --set value may be {KEY} itself, to tie a parameter to a
            // varied one (e.g. every player's empathy to slot 0's).
            let mut vars: Vec<(String, String)> = vec![
                ("run".to_string(), name.clone()),
                ("out".to_string(), cfg.out.display().to_string()),
                ("seed".to_string(), seed.to_string()),
            ];
            for (path, v) in values {
                let key = path.rsplit('.').next().unwrap_or(path);
                vars.push((key.to_string(), v.trim_matches('"').to_string()));
            }
            for (path, v) in values {
                toml_path::set(&mut doc, path, toml_path::parse_value(path, v)?, Missing::Create)?;
            }
            for (path, v) in &cfg.sets {
                let tied =
                    values.iter().find(|(p, _)| v.trim() == format!("{{{}}}", p.rsplit('.').next().unwrap_or(p)));
                let text = tied.map_or(v.as_str(), |(_, val)| val.as_str());
                toml_path::set(&mut doc, path, toml_path::parse_value(path, text)?, Missing::Create)?;
            }
            substitute(&mut doc, &vars);
            let body = toml::to_string(&doc).map_err(|e| Error::usage(format!("run {name}: {e}")))?;
            let header = format!(
                "# generated by `env-server sweep` from {} ({})\n",
                cfg.base.display(),
                values
                    .iter()
                    .map(|(p, v)| format!("{p} = {v}"))
                    .chain([format!("seed {seed}")])
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let manifest = cfg.out.join("manifests").join(format!("{name}.toml"));
            let text = format!("{header}{body}");
            Manifest::parse(&text, &manifest)
                .map_err(|e| Error::Run { run: name.clone(), source: Box::new(e.into()) })?;
            std::fs::write(&manifest, &text).map_err(Error::io("write", &manifest))?;
            runs.push(Run {
                recording: cfg.out.join(format!("{name}.mcap")),
                results: cfg.out.join(format!("{name}.json")),
                log: cfg.out.join("logs").join(format!("{name}.log")),
                name,
                manifest,
                seed,
                values: values.clone(),
            });
        }
    }
    for r in &runs {
        if r.recording.exists() {
            return Err(Error::usage(format!(
                "{} exists already: sweep into an empty directory",
                r.recording.display()
            )));
        }
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::param::parse_param;

    #[test]
    fn strings_can_name_the_run() {
        let mut v: toml::Value =
            toml::from_str("a = \"{out}/{run}-{defence}-{seed}.brain\"\nb = [\"{seed}\"]").expect("toml");
        let vars = [("run", "r1"), ("out", "o"), ("seed", "3"), ("defence", "true")]
            .map(|(k, v)| (k.to_string(), v.to_string()));
        substitute(&mut v, &vars);
        assert_eq!(v["a"].as_str(), Some("o/r1-true-3.brain"));
        assert_eq!(v["b"][0].as_str(), Some("3"));
    }

    #[test]
    fn a_set_can_tie_a_parameter_to_a_varied_one() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let out = std::env::temp_dir().join(format!("sweep-tie-{}", std::process::id()));
        let cfg = SweepConfig {
            base: root.join("scenarios/snowdrift.toml"),
            params: vec![parse_param("slots.0.agent.empathy=0.25,1.0").expect("param")],
            sets: vec![
                ("slots.1.agent.empathy".to_string(), "{empathy}".to_string()),
                ("slots.2.agent.empathy".to_string(), "{empathy}".to_string()),
            ],
            seeds: vec![4],
            jobs: 1,
            out: out.clone(),
            bin_dir: PathBuf::new(),
            engine: super::super::Engine::Local,
            check: 1,
            check_episodes: None,
        };
        let runs = plan(&cfg).expect("plan");
        assert_eq!(runs.len(), 2);
        for (r, level) in runs.iter().zip([0.25f32, 1.0]) {
            let m = Manifest::load(&r.manifest).expect("valid");
            for s in &m.slots {
                assert!(matches!(s.agent, protocol::AgentSpec::Empathic { empathy, .. } if empathy == level), "{r:?}");
            }
        }
        let _ = std::fs::remove_dir_all(out);
    }

    #[test]
    fn labels_are_valid_ids() {
        assert_eq!(label("slots.0.agent.empathy", "0.95"), "empathy0p95");
        assert!(protocol::WorldId::new(format!("w-{}", label("a.b", "\"x y\""))).is_ok());
    }
}
