//! The worlds: one table ([`WORLDS`]) and one module per world, each
//! owning everything about it — its manifest section, its state machine,
//! what its agents are shown, its measures, its scripted kinds and how the
//! generic kinds read it, and how the recorder shows it — behind one trait
//! ([`def::WorldDef`]). Nothing outside this table and a world's own module
//! names a world (a test below holds it).
//!
//! - the contract: [`def`] (the world's trait, its roles, its rules, its
//!   measures, its picture), [`world`] (the state machine), [`mind`] (the
//!   brain trait and how generic kinds read a world), [`part`] (a world's
//!   own message parts on the wire), [`manifest`] (the shared sections);
//! - the worlds: [`rescue`], [`snowdrift`], [`resonance`], [`cleanup`], and [`room`],
//!   the self-experience hazard room the grid worlds open with.
//!
//! Architecture invariant: no zenoh, no tokio, no clock (`cargo tree -p
//! worlds` shows neither; CI checks it). Worlds and scripted brains are
//! pure and seeded.

pub mod def;
pub mod manifest;
pub mod manifest_core;
pub mod mind;
pub mod part;
pub mod perceived;
pub mod room;
pub mod steer;
pub mod tables;
pub mod world;

#[cfg(test)]
mod golden;

pub mod cleanup;
pub mod rescue;
pub mod resonance;
pub mod snowdrift;

pub use def::{Rules, WorldDef};
pub use manifest::Manifest;
pub use mind::{Brain, Decision};
pub use world::World;

use protocol::Cell;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The table of worlds, in the order `--help` and the README list them.
pub static WORLDS: &[&dyn WorldDef] =
    &[&rescue::Rescue, &snowdrift::Snowdrift, &resonance::Resonance, &cleanup::Cleanup];

/// The world called `name`.
pub fn find(name: &str) -> Option<&'static dyn WorldDef> {
    WORLDS.iter().copied().find(|w| w.name() == name)
}

/// Every world's name.
pub fn names() -> Vec<&'static str> {
    WORLDS.iter().map(|w| w.name()).collect()
}

/// The world a session of `scenario` runs, or why there is none.
pub fn lookup(scenario: &protocol::Scenario) -> Result<&'static dyn WorldDef, UnknownWorld> {
    find(scenario.as_str()).ok_or_else(|| UnknownWorld { name: scenario.to_string() })
}

/// A scenario no world of this build answers to.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no world is called `{name}` in this build (the worlds: {})", names().join(", "))]
pub struct UnknownWorld {
    pub name: String,
}

/// `k` distinct cells drawn uniformly from `cells` (partial Fisher–Yates
/// with `gen_range`, so the draw depends only on ChaCha8's stream, not on a
/// crate's sampling algorithm).
pub fn draw(rng: &mut ChaCha8Rng, mut cells: Vec<Cell>, k: usize) -> Vec<Cell> {
    for i in 0..k {
        let j = rng.gen_range(i..cells.len());
        cells.swap(i, j);
    }
    cells.truncate(k);
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Architecture invariant: this table and each world's own module are
    /// the only places that know the worlds. No other source file names two
    /// or more worlds outside its tests — as a string (`"rescue"`) or a path
    /// (`rescue::`) — so a new world touches this table, its module, and
    /// what ARCHITECTURE.md lists under "Adding a world". The exceptions
    /// say why.
    #[test]
    fn the_table_is_the_only_list_of_worlds() {
        const ALLOWED: [(&str, &str); 5] = [
            ("worlds/src/lib.rs", "the table itself"),
            ("bench/src/zenoh.rs", "the benchmarks: a rescue tick, and snowdrift worlds of 2-64 players"),
            ("recording/src/upgrade/v8.rs", "the frozen reader of protocol 8, whose shared enums listed its worlds"),
            ("analysis/src/cli.rs", "`recorder report`: the paper's analyses, one per results page, each of one world"),
            (
                "analysis/src/report/mechanisms.rs",
                "the mechanisms page: each brain variant judged in both of the paper's worlds",
            ),
        ];
        fn rust_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
                let p = e.path();
                if p.is_dir() {
                    rust_files(&p, out);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    out.push(p);
                }
            }
        }
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let mut files = Vec::new();
        for e in std::fs::read_dir(&root).expect("workspace").flatten() {
            let src = e.path().join("src");
            if src.is_dir() {
                rust_files(&src, &mut files);
            }
        }
        assert!(files.len() > 50, "the scan found the workspace: {}", files.len());
        let names = names();
        let named = |code: &str, w: &str| {
            let path = format!("{w}::");
            code.contains(&format!("\"{w}\""))
                || code
                    .match_indices(&path)
                    .any(|(i, _)| !code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_'))
        };
        for f in files {
            let rel = f.strip_prefix(&root).unwrap_or(&f).to_string_lossy().replace('\\', "/");
            let own = names.iter().any(|w| rel.starts_with(&format!("worlds/src/{w}/")));
            if own || ALLOWED.iter().any(|(a, _)| *a == rel) || rel.ends_with("tests.rs") || rel.contains("/tests/") {
                continue;
            }
            let text = std::fs::read_to_string(&f).expect("read");
            let code: String = text
                .split("#[cfg(test)]")
                .next()
                .unwrap_or("")
                .lines()
                .map(|l| l.split("//").next().unwrap_or(""))
                .collect::<Vec<_>>()
                .join("\n");
            let listed: Vec<&str> = names.iter().copied().filter(|w| named(&code, w)).collect();
            assert!(listed.len() < 2, "{rel} lists worlds ({listed:?}): ask the table of worlds (worlds::WORLDS)");
        }
    }
}
