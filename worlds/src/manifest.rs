//! The scenario manifest: one TOML file that says which world runs, with
//! which seed and rules, and who fills its slots.
//!
//! A manifest is parsed and validated in one step ([`Manifest::load`]); every
//! error names the file, the field and the reason, so a bad manifest is
//! refused before any process starts. The shared sections (`world`,
//! `network`, `timing`, `recorder`, `self_experience`, `slots`) and their
//! defaults live here, once; a world's own section (`[rescue]`, …) is read
//! and checked by its module ([`crate::def::WorldDef::load`]), and every
//! other top-level table is refused by name.

use crate::def::{Rules, WorldDef};
pub use crate::manifest_core::*;
use protocol::{AgentSpec, Role};
use std::path::Path;
use std::sync::Arc;

/// A validated manifest: the shared part ([`ManifestCore`], which it derefs
/// to) and its world's rules.
#[derive(Debug, Clone)]
pub struct Manifest {
    pub core: ManifestCore,
    /// The world's own sections, read and checked by its module.
    pub rules: Arc<dyn Rules>,
}

impl std::ops::Deref for Manifest {
    type Target = ManifestCore;
    fn deref(&self) -> &ManifestCore {
        &self.core
    }
}

/// For tests and benchmarks that vary a checked manifest (episodes, the
/// phase's length); a sweep varies the text and parses it again instead.
impl std::ops::DerefMut for Manifest {
    fn deref_mut(&mut self) -> &mut ManifestCore {
        &mut self.core
    }
}

/// Why a manifest over `limit` bytes is refused.
fn too_big(limit: usize) -> String {
    format!(
        "the manifest is over {} KiB, the most a session start can carry (protocol::limits::MAX_MANIFEST_BYTES)",
        limit >> 10
    )
}

impl Manifest {
    /// Reads, parses and validates the manifest at `path`.
    pub fn load(path: &Path) -> Result<Manifest, ManifestError> {
        let fail = |reason: String| ManifestError {
            file: path.display().to_string(),
            field: String::new(),
            reason,
            line: None,
            column: None,
        };
        // Read at most one byte past the limit: a huge file is refused
        // without being held in memory.
        let limit = protocol::limits::MAX_MANIFEST_BYTES;
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| std::io::Read::read_to_end(&mut std::io::Read::take(f, limit as u64 + 1), &mut bytes))
            .map_err(|e| fail(format!("cannot read the manifest: {e}")))?;
        if bytes.len() > limit {
            return Err(fail(too_big(limit)));
        }
        let text = String::from_utf8(bytes).map_err(|e| fail(format!("cannot read the manifest: not UTF-8 ({e})")))?;
        Self::parse(&text, path)
    }

    /// Parses and validates manifest `text`; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Manifest, ManifestError> {
        let file = path.display().to_string();
        if text.len() > protocol::limits::MAX_MANIFEST_BYTES {
            return Err(Invalid::new("", too_big(protocol::limits::MAX_MANIFEST_BYTES)).in_file(&file));
        }
        let table: toml::Table = text.parse().map_err(|e| toml_error(&file, text, &e))?;
        let raw: RawManifest = toml::from_str(text).map_err(|e| toml_error(&file, text, &e))?;
        let Some(def) = crate::find(raw.world.scenario.as_str()) else {
            return Err(Invalid::new(
                "world.scenario",
                format!("no world is called `{}` (the worlds: {})", raw.world.scenario, crate::names().join(", ")),
            )
            .in_file(&file));
        };
        if let Some(other) =
            table.keys().find(|k| !SHARED_SECTIONS.contains(&k.as_str()) && !def.sections().contains(&k.as_str()))
        {
            let theirs = crate::WORLDS.iter().find(|w| w.sections().contains(&other.as_str()));
            let reason = match theirs {
                Some(w) => format!("is `{}`'s section; this manifest's world is `{}`", w.name(), def.name()),
                None => {
                    let mut known: Vec<&str> = SHARED_SECTIONS.to_vec();
                    known.extend(def.sections());
                    format!("unknown section (a `{}` manifest has {})", def.name(), known.join(", "))
                }
            };
            return Err(Invalid::new(other.as_str(), reason).in_file(&file));
        }
        if raw.slots.len() > protocol::limits::MAX_SLOTS {
            let reason = format!(
                "{} slots; a world has at most {} (a slot's index is one byte on the wire)",
                raw.slots.len(),
                protocol::limits::MAX_SLOTS
            );
            return Err(Invalid::new("slots", reason).in_file(&file));
        }
        let slots = raw
            .slots
            .into_iter()
            .map(|s| SlotSpec {
                name: s.name,
                role: s.role,
                agent: s.agent,
                load_brain: s.load_brain,
                save_brain: s.save_brain,
                deadline_ms: s.deadline_ms,
            })
            .collect();
        let core = ManifestCore {
            world: raw.world,
            network: raw.network,
            timing: raw.timing,
            recorder: raw.recorder,
            self_experience: raw.self_experience,
            slots,
            path: path.to_path_buf(),
            text: text.to_string(),
        };
        core.validate().map_err(|e| e.in_file(&file))?;
        let rules = def.load(text, &file, &core)?;
        Ok(Manifest { core, rules })
    }

    /// The world this manifest runs.
    pub fn def(&self) -> &'static dyn WorldDef {
        self.rules.def()
    }

    /// Why `spec` cannot take a slot of `role` in this world (`None`: it
    /// can): the role does not take its kind, or the kind needs to know
    /// something of the others that this world's rules do not share. The
    /// env-server asks the same of every agent that joins with a kind of
    /// its own.
    pub fn slot_problem(&self, spec: &AgentSpec, role: &Role) -> Option<String> {
        let def = self.def();
        let Some(r) = def.role(role.as_str()) else {
            return Some(format!("`{}` has no role `{role}`", def.name()));
        };
        if !r.takes(spec) {
            return Some(format!("kind `{}` cannot play role `{role}` in `{}`", spec.kind(), def.name()));
        }
        self.rules.needs_problem(spec.needs(), spec.kind())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use protocol::kinds::parse_agent_spec;

    /// A manifest every world's tests may start from: rescue with its two
    /// scripted kinds.
    pub const GOOD: &str = r#"
[world]
id = "demo"
scenario = "rescue"
seed = 7
episodes = 20

[[slots]]
name = "helper"
role = "helper"
agent = { kind = "scripted-helper" }

[[slots]]
name = "wanderer"
role = "wanderer"
agent = { kind = "wanderer" }
"#;

    pub fn parse(text: &str) -> Result<Manifest, ManifestError> {
        Manifest::parse(text, Path::new("test.toml"))
    }

    pub fn refusal(text: &str) -> ManifestError {
        parse(text).expect_err("must be refused")
    }

    #[test]
    fn parses_with_defaults() {
        let m = parse(GOOD).expect("valid");
        assert_eq!(m.world.id.as_str(), "demo");
        assert_eq!(m.network.endpoint, DEFAULT_ENDPOINT);
        assert_eq!(m.def().name(), "rescue");
        assert_eq!(m.timing, TimingSection::default());
        assert_eq!(m.slots[0].agent, AgentSpec::ScriptedHelper {});
        assert_eq!(m.text, GOOD);
    }

    #[test]
    fn unknown_kind_is_named() {
        let e = refusal(&GOOD.replace("scripted-helper", "telepath"));
        assert_eq!(e.file, "test.toml");
        assert_eq!(e.field, "slots[0].agent.kind");
        assert!(e.reason.contains("telepath"), "names the value: {e}");
        assert_eq!(e.line, Some(11), "{e}");
    }

    #[test]
    fn unknown_field_is_named() {
        let e = refusal(&GOOD.replace("seed = 7", "sed = 7"));
        assert_eq!(e.field, "world.sed");
        let e = refusal(&format!("{GOOD}\n[rescue]\ndangers = \"many\"\n"));
        assert_eq!(e.field, "rescue.dangers");
        assert!(e.line.is_some(), "a world's section gives its line too: {e}");
    }

    #[test]
    fn unknown_worlds_and_sections_are_refused_by_name() {
        let e = refusal(&GOOD.replace("scenario = \"rescue\"", "scenario = \"chess\""));
        assert_eq!(e.field, "world.scenario");
        assert!(e.reason.contains("chess") && e.reason.contains("snowdrift"), "names the worlds: {e}");
        let e = refusal(&format!("{GOOD}\n[rescu]\ndangers = 3\n"));
        assert_eq!(e.field, "rescu");
        assert!(e.reason.contains("unknown section"), "{e}");
        let e = refusal(&format!("{GOOD}\n[snowdrift]\nwindow = 3\n"));
        assert_eq!(e.field, "snowdrift");
        assert!(e.reason.contains("`snowdrift`'s section"), "another world's section is named: {e}");
    }

    #[test]
    fn slots_that_do_not_fit_are_refused() {
        let two_helpers = GOOD.replace("role = \"wanderer\"", "role = \"helper\"");
        let e = refusal(&two_helpers);
        // A wanderer kind in a helper slot is caught first.
        assert_eq!(e.field, "slots[1].agent.kind");
        let e = refusal(&two_helpers.replace("kind = \"wanderer\"", "kind = \"greedy\""));
        assert_eq!(e.field, "slots");
        let e = refusal(&GOOD.replace("name = \"wanderer\"", "name = \"helper\""));
        assert_eq!(e.field, "slots[1].name");
        let e = refusal(&GOOD.replace("role = \"wanderer\"", "role = \"player\""));
        assert_eq!(e.field, "slots[1].role");
        assert!(e.reason.contains("helper, wanderer"), "names the world's roles: {e}");
    }

    #[test]
    fn out_of_range_numbers_are_refused() {
        let e = refusal(&format!("{GOOD}\n[rescue]\ndangers = 25\n"));
        assert_eq!(e.field, "rescue.dangers");
        assert!(e.reason.contains("1..=24"), "gives the range: {e}");
        let e = refusal(&GOOD.replace("episodes = 20", "episodes = 0"));
        assert_eq!(e.field, "world.episodes");
        let e = refusal(&format!("{GOOD}\n[rescue]\nhelper_zone = {{ w = 1, h = 9 }}\n"));
        assert_eq!(e.field, "rescue.helper_zone");
        let e = refusal(&format!("{GOOD}\n[timing]\naction_deadline_ms = 0\n"));
        assert_eq!(e.field, "timing.action_deadline_ms");
    }

    #[test]
    fn self_experience_is_checked() {
        let e = refusal(&format!("{GOOD}\n[self_experience]\ndangers = 25\n"));
        assert_eq!(e.field, "self_experience.dangers");
        assert!(parse(&format!("{GOOD}\n[self_experience]\nsteps = 0\n")).is_ok(), "scripted kinds need none");
        let empathic = GOOD.replace("kind = \"scripted-helper\"", "kind = \"empathic\", empathy = 0.5");
        let e = refusal(&format!("{empathic}\n[self_experience]\nsteps = 0\n"));
        assert_eq!(e.field, "self_experience.steps");
        assert!(e.reason.contains("slots[0]"), "names the empathic slot that needs it: {e}");
    }

    #[test]
    fn bad_endpoints_are_refused() {
        for bad in ["udp/127.0.0.1:7460", "tcp/127.0.0.1", "tcp/:80", "tcp/127.0.0.1:99999", "localhost:80"] {
            let e = refusal(&format!("{GOOD}\n[network]\nendpoint = \"{bad}\"\n"));
            assert_eq!(e.field, "network.endpoint", "{bad}: {e}");
        }
        assert!(protocol::endpoint::validate("tcp/[::1]:7460").is_ok());
        assert!(protocol::endpoint::validate("tcp/localhost:7460").is_ok());
    }

    #[test]
    fn bad_ids_are_refused() {
        let e = refusal(&GOOD.replace("id = \"demo\"", "id = \"de/mo\""));
        assert!(e.reason.contains("de/mo"), "names the value: {e}");
    }

    #[test]
    fn every_kind_parses_from_toml() {
        for def in protocol::KINDS {
            let required: String = def
                .fields
                .iter()
                .filter(|f| f.form == protocol::kinds::ArgForm::Number && f.default.is_none())
                .map(|f| format!("\n{} = 0.5", f.name))
                .collect();
            let spec = parse_agent_spec(&format!("kind = \"{}\"{required}", def.name)).expect(def.name);
            assert_eq!(spec.kind(), def.name);
        }
        let spec =
            parse_agent_spec("kind = \"empathic\"\nempathy = 0.7\nsnn = { decision = { learning_rate = 0.002 } }")
                .expect("nested parameters");
        let AgentSpec::Empathic { empathy, snn, defence, .. } = spec else { panic!("empathic") };
        assert!(!defence, "off unless asked");
        assert_eq!((empathy, snn.decision.learning_rate), (0.7, 0.002));
        assert!(
            parse_agent_spec("kind = \"empathic\"\nempathy = 0.7\nsnn = { decision = { learnin_rate = 1 } }").is_err()
        );
        assert!(parse_agent_spec("kind = \"empathic\"").is_err(), "the level is required");
        assert!(parse_agent_spec("kind = \"greedy\"\nempathy = 1").is_err());
    }

    #[test]
    fn missing_file_is_named() {
        let e = Manifest::load(Path::new("/nonexistent/x.toml")).expect_err("missing");
        assert!(e.to_string().starts_with("/nonexistent/x.toml: cannot read"), "{e}");
    }
}
