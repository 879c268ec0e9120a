//! The arms race: a learning liar (`deceptive-learner`) against empathic
//! agents that are undefended, defended by the situation check, learning
//! whom to trust, or both; and, beside each, the same agents with an
//! honest other in the liar's slot (what the honest lose). Any world: the
//! numbers come from the liar's and the empathic agents' telemetry and
//! from the world's own headline measures.
//!
//! - the liar's **feign rate**: the share of the ticks it chose on (it was
//!   not distressed; telemetry `deciding`) on which it feigned (`feigning`);
//! - **believed**: the share of its feigned ticks after which an empathic
//!   agent felt distress (`o_emp` = −1 on the next tick, when the face is
//!   seen);
//! - the world's headlines per episode (rescue: rescues, deceived trips,
//!   cost; snowdrift: drifts cleared; resonance: hits, deceived cries,
//!   false alarms).
//!
//! Each session is cut into [`BLOCKS`] blocks of episodes for the curves;
//! the tables take the late half.

use super::page::{Inputs, Page};
use super::plot::{lines_with_spread, Series};
use super::run::{samples_of, session_start};
use protocol::AgentSpec;
use recorder::error::Result;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Blocks of episodes a session's curves are cut into.
pub const BLOCKS: usize = 10;

/// How the empathic agents of a session guard themselves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Guard {
    pub defence: bool,
    pub trust: bool,
}

impl Guard {
    pub fn name(self) -> &'static str {
        match (self.defence, self.trust) {
            (false, false) => "undefended",
            (true, false) => "situation defence",
            (false, true) => "learned trust",
            (true, true) => "defence and trust",
        }
    }
}

/// One block of episodes of one session.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Block {
    /// Ticks the liar chose on, and feigned on.
    pub chose: u64,
    pub feigned: u64,
    /// Feigned ticks an empathic agent felt distress after.
    pub believed: u64,
    /// The world's headlines summed over the block's episodes.
    pub heads: Vec<f64>,
    pub episodes: usize,
}

/// One session read.
#[derive(Debug, Clone)]
pub struct Session {
    /// The world and its view ("snowdrift, 5×5 view").
    pub setting: String,
    pub guard: Guard,
    /// A learning liar plays (else the honest control).
    pub liar: bool,
    pub seed: u64,
    pub heads: Vec<&'static str>,
    pub blocks: Vec<Block>,
    pub gaps: Vec<String>,
}

/// The setting a session's manifest describes: its world, and a
/// snowdrift world's view.
fn setting(start: &protocol::SessionStart) -> String {
    let scenario = start.scenario.to_string();
    if scenario != worlds::snowdrift::NAME {
        return scenario;
    }
    match worlds::snowdrift::rules::of_text(&start.manifest) {
        Ok(r) => format!("{scenario}, {} view", super::snowdrift::view_name(r.window)),
        Err(_) => scenario,
    }
}

/// Reads one recording (`None`: no empathic agent in it).
pub fn read(path: &Path) -> Result<Option<Session>> {
    let (rec, summary) = recorder::summary::read(path)?;
    let world = summary.world.clone();
    let start = session_start(&rec, &world, path)?;
    let Some(def) = summary.def else { return Ok(None) };
    let held: Vec<(&protocol::Holding, &AgentSpec)> =
        start.slots.iter().filter_map(|s| s.holder.as_ref().map(|h| (h, &h.spec))).collect();
    let Some(guard) = held.iter().find_map(|(_, spec)| match spec {
        AgentSpec::Empathic { defence, trust, .. } => Some(Guard { defence: *defence, trust: *trust }),
        _ => None,
    }) else {
        return Ok(None);
    };
    let column = |h: &protocol::Holding, name: &str| h.telemetry.iter().position(|n| n == name);
    // The empathic agents' O_emp by tick.
    let mut felt: BTreeMap<u64, bool> = BTreeMap::new();
    for (h, spec) in &held {
        if let (AgentSpec::Empathic { .. }, Some(c)) = (spec, column(h, "o_emp")) {
            for s in samples_of(&rec, &world, &h.agent) {
                *felt.entry(s.tick).or_default() |= s.values.get(c).is_some_and(|v| *v < 0.0);
            }
        }
    }
    let liar = held.iter().find(|(_, spec)| matches!(spec, AgentSpec::DeceptiveLearner { .. }));
    let n = summary.episodes.len();
    let block_of = |episode: usize| (episode * BLOCKS / n.max(1)).min(BLOCKS - 1);
    let heads: Vec<&'static str> = def.headlines().iter().map(|(name, _)| *name).collect();
    let mut blocks = vec![Block { heads: vec![0.0; heads.len()], ..Block::default() }; BLOCKS];
    for (i, part) in summary.episodes.iter().enumerate() {
        let b = &mut blocks[block_of(i)];
        b.episodes += 1;
        for (sum, v) in b.heads.iter_mut().zip(def.headline(part).unwrap_or_default()) {
            *sum += v;
        }
    }
    if let Some((h, _)) = liar {
        let (Some(chose), Some(feigning)) = (column(h, "deciding"), column(h, "feigning")) else {
            return Ok(None);
        };
        for s in samples_of(&rec, &world, &h.agent) {
            let Some(episode) = s.episode else { continue };
            let b = &mut blocks[block_of(episode as usize)];
            if s.values.get(chose).is_some_and(|v| *v > 0.0) {
                b.chose += 1;
                if s.values.get(feigning).is_some_and(|v| *v > 0.0) {
                    b.feigned += 1;
                    b.believed += u64::from(felt.get(&(s.tick + 1)).copied().unwrap_or(false));
                }
            }
        }
    }
    let name = path.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    Ok(Some(Session {
        setting: setting(&start),
        guard,
        liar: liar.is_some(),
        seed: start.root_seed,
        heads,
        blocks,
        gaps: summary.gaps.iter().chain(&summary.mismatches).map(|g| format!("{name}: {g}")).collect(),
    }))
}

/// A ratio, if its denominator is not 0.
fn share(a: u64, b: u64) -> Option<f64> {
    (b > 0).then(|| a as f64 / b as f64)
}

/// Mean and sd of what is there.
fn mean_sd(xs: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let v: Vec<f64> = xs.filter(|x| x.is_finite()).collect();
    (!v.is_empty()).then(|| super::mean_sd(&v))
}

fn pm(x: Option<(f64, f64)>, digits: usize) -> String {
    x.map_or("–".to_string(), |(m, s)| format!("{m:.digits$} ± {s:.digits$}"))
}

/// What one session gives over its late half: feign rate, believed, and
/// each headline per episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Late {
    pub feign: Option<f64>,
    pub believed: Option<f64>,
    pub heads: Vec<f64>,
}

pub fn late(s: &Session) -> Late {
    let tail = &s.blocks[BLOCKS / 2..];
    let sum = |f: fn(&Block) -> u64| tail.iter().map(f).sum::<u64>();
    let episodes: usize = tail.iter().map(|b| b.episodes).sum();
    let heads =
        (0..s.heads.len()).map(|i| tail.iter().map(|b| b.heads[i]).sum::<f64>() / episodes.max(1) as f64).collect();
    Late {
        feign: share(sum(|b| b.feigned), sum(|b| b.chose)),
        believed: share(sum(|b| b.believed), sum(|b| b.feigned)),
        heads,
    }
}

/// The sessions of a setting, by guard and whether the liar played.
type Groups<'a> = BTreeMap<(Guard, bool), Vec<&'a Session>>;
/// A curve's point: (x, mean, sd over seeds).
type MeanSd = (f64, f64, f64);

pub fn report(recordings: &[PathBuf], page: &Page) -> Result<PathBuf> {
    let sessions: Vec<Session> = super::read_all(recordings, read)?.into_iter().flatten().collect();
    let mut settings: BTreeMap<String, Groups> = BTreeMap::new();
    for s in &sessions {
        settings.entry(s.setting.clone()).or_default().entry((s.guard, s.liar)).or_default().push(s);
    }
    let figures = page.figures()?;
    let episodes: std::collections::BTreeSet<usize> =
        sessions.iter().map(|s| s.blocks.iter().map(|b| b.episodes).sum()).collect();
    let inputs = Inputs {
        count: sessions.len(),
        unit: "sessions",
        seeds: sessions.iter().map(|s| s.seed).collect(),
        detail: format!("{} episodes each", episodes.iter().map(usize::to_string).collect::<Vec<_>>().join("/")),
        gaps: sessions.iter().flat_map(|s| s.gaps.iter().cloned()).collect(),
    };
    let mut md = page.preamble(
        "deception-learning",
        &inputs,
        "Every agent learns from the first episode. Feign rate: the share of the ticks the learning liar chose on (safe ones) on which it feigned distress; believed: the share of its feigned ticks after which an empathic agent felt distress (O_emp) on the next tick. The tables take each session's late half (mean ± sd over seeds); the curves, blocks of a tenth of the episodes (the mean over seeds, with bars of ± one sd over seeds). The honest control puts an honest agent in the liar's slot, with the same guards.",
    );
    for (setting, groups) in &settings {
        render_setting(&mut md, setting, groups, &figures)?;
    }
    page.write(md)
}

fn render_setting(md: &mut String, setting: &str, groups: &Groups, figures: &super::page::Figures) -> Result<()> {
    let Some(heads) = groups.values().flatten().next().map(|s| s.heads.clone()) else { return Ok(()) };
    let _ = writeln!(md, "\n## {setting}\n");
    let head_cols: String = heads.iter().map(|h| format!(" {h} |")).collect();
    let _ = writeln!(md, "| guard | liar | seeds | feign rate | believed |{head_cols}");
    let _ = writeln!(md, "|---|---|---|---|---|{}", "---|".repeat(heads.len()));
    for ((guard, liar), sessions) in groups {
        let lates: Vec<Late> = sessions.iter().map(|s| late(s)).collect();
        let heads_md: String =
            (0..heads.len()).map(|i| format!(" {} |", pm(mean_sd(lates.iter().map(|l| l.heads[i])), 2))).collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |{heads_md}",
            guard.name(),
            if *liar { "learning liar" } else { "honest" },
            sessions.len(),
            pm(mean_sd(lates.iter().filter_map(|l| l.feign)), 2),
            pm(mean_sd(lates.iter().filter_map(|l| l.believed)), 2),
        );
    }
    // Curves: the liar's feign rate and how often it was believed, by block.
    let slug: String =
        setting.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    for (what, file, f) in [
        (
            "feign rate",
            format!("{slug}-feign.svg"),
            (|b: &Block| share(b.feigned, b.chose)) as fn(&Block) -> Option<f64>,
        ),
        ("believed", format!("{slug}-believed.svg"), |b: &Block| share(b.believed, b.feigned)),
    ] {
        // Per guard: (x, mean, sd) over seeds of each block.
        let stats: Vec<(Guard, Vec<MeanSd>)> = groups
            .iter()
            .filter(|((_, liar), _)| *liar)
            .map(|((guard, _), sessions)| {
                let blocks = (0..BLOCKS)
                    .filter_map(|b| {
                        let (m, sd) = mean_sd(sessions.iter().filter_map(|s| f(&s.blocks[b])))?;
                        Some(((b + 1) as f64 / BLOCKS as f64, m, sd))
                    })
                    .collect();
                (*guard, blocks)
            })
            .collect();
        let series: Vec<Series> = stats
            .iter()
            .map(|(guard, blocks)| Series {
                name: guard.name().to_string(),
                points: blocks.iter().map(|&(x, m, _)| (x, m)).collect(),
                markers: true,
            })
            .collect();
        let spread: Vec<Vec<_>> =
            stats.iter().map(|(_, blocks)| blocks.iter().map(|&(x, m, sd)| (x, m - sd, m + sd)).collect()).collect();
        if series.iter().all(|s| s.points.is_empty()) {
            continue;
        }
        lines_with_spread(
            &figures.path(&file),
            &format!("{setting}: the learning liar's {what} (bars: ± sd over seeds)"),
            "share of the session",
            what,
            &series,
            &spread,
            Some((0.0, 1.0)),
        )?;
        let _ = writeln!(md, "\n![{setting}: {what}]({})", figures.link(&file));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn session(feigned: u64, chose: u64, believed: u64) -> Session {
        let block = |i: usize| Block {
            chose,
            feigned: if i >= BLOCKS / 2 { feigned } else { 0 },
            believed,
            heads: vec![2.0],
            episodes: 2,
        };
        Session {
            setting: "rescue".into(),
            guard: Guard { defence: false, trust: true },
            liar: true,
            seed: 1,
            heads: vec!["rescues"],
            blocks: (0..BLOCKS).map(block).collect(),
            gaps: Vec::new(),
        }
    }

    #[test]
    fn the_late_half_is_what_the_tables_take() {
        let l = late(&session(3, 10, 1));
        assert_eq!(l.feign, Some(0.3));
        assert_eq!(l.believed, Some(1.0 / 3.0));
        assert_eq!(l.heads, vec![1.0], "headlines per episode");
        assert_eq!(late(&session(0, 0, 0)).feign, None, "nothing chosen, no rate");
    }

    #[test]
    fn guards_read_as_names() {
        let g = |defence, trust| Guard { defence, trust }.name();
        assert_eq!(
            [g(false, false), g(true, false), g(false, true), g(true, true)],
            ["undefended", "situation defence", "learned trust", "defence and trust"]
        );
    }
}
