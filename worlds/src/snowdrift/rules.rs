//! `snowdrift`'s manifest section, `[snowdrift]`: every rule with its
//! default and its source, and its checks.

use crate::def::{check_slots, Rules};
use crate::manifest_core::{read_sections, Invalid, ManifestCore, ManifestError};
use protocol::Size;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The rules of `snowdrift`, the Markov Snowdrift Game with emotional
/// contagion (model-spec §5.3). Tags: [paper] stated in the paper, [ours]
/// our reasoned default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SnowdriftParams {
    /// The grid [paper: 8×8].
    pub grid: Size,
    /// Drifts at the start of each episode [paper: 10].
    pub drifts: u32,
    /// Steps per episode [paper: 100]; an episode also ends when no drift
    /// is left [ours].
    pub step_limit: u32,
    /// Every player's reward for each drift removed [paper: +6].
    pub reward: f32,
    /// Whether a drift's reward also goes to its remover (+6 − 4 = +2 net,
    /// the public Markov Snowdrift implementations) [ours: false, the
    /// remover nets −4: the paper pairs "each agent gets a reward of 6
    /// (positive emotion)" with a remover that "incurs a cost of 4
    /// (accompanied by negative emotion)", and says 0 % agents end up
    /// clearing nothing, which is a selfish player's best reply only if a
    /// clear costs it; under +2 every empathy level above the felt
    /// threshold clears nearly every drift (docs/results/snowdrift-mechanisms.md)].
    pub remover_rewarded: bool,
    /// The remover's cost, split between simultaneous clearers [paper: 4;
    /// the split is ours].
    pub cost: f32,
    /// The observation window's side: 0 for the whole grid, else odd and
    /// centred on the player [paper: full, 5×5, 3×3].
    pub window: u8,
    /// Whether the window hides drifts as well as the other players
    /// [ours: true, model-spec §5.3's reading]; false: it limits only whom
    /// a player sees (their positions and faces), and every drift is seen.
    pub window_hides_drifts: bool,
    /// Ticks a mood set by a removal lasts [ours: 3].
    pub mood_ticks: u32,
    /// Everyone's mood is negative while more than this many drifts remain,
    /// neutral otherwise [ours: 0, negative while any drift is left; the
    /// paper: "the excessive number of snowdrifts places all agents in a
    /// negative emotional state". The spec's 5 caps what empathy clears at
    /// about 5 of 10, since no one is distressed once 5 remain
    /// (docs/results/snowdrift-mechanisms.md)].
    pub crowded_above: u32,
    /// Every player sees every other's position, in view or not (for RL
    /// baselines that use them).
    pub share_positions: bool,
    /// Every player sees every other's last reward (for RL baselines).
    pub share_rewards: bool,
}

impl Default for SnowdriftParams {
    fn default() -> Self {
        Self {
            grid: Size::new(8, 8),
            drifts: 10,
            step_limit: 100,
            reward: 6.0,
            remover_rewarded: false,
            cost: 4.0,
            window: 0,
            window_hides_drifts: true,
            mood_ticks: 3,
            crowded_above: 0,
            share_positions: false,
            share_rewards: false,
        }
    }
}

/// The sections of a manifest this world reads.
#[derive(Deserialize)]
struct Sections {
    #[serde(default)]
    snowdrift: SnowdriftParams,
}

/// The rules of a manifest's text (a recorded session's, which was
/// checked when it ran), as `[snowdrift]` gives them.
pub fn of_text(text: &str) -> Result<SnowdriftParams, ManifestError> {
    Ok(read_sections::<Sections>(text, "the manifest")?.snowdrift)
}

/// Reads `[snowdrift]` and checks it and the slots.
pub fn load(text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
    let p = read_sections::<Sections>(text, file)?.snowdrift;
    p.check().map_err(|e| e.in_file(file))?;
    check_slots(&super::Snowdrift, &p, m).map_err(|e| e.in_file(file))?;
    Ok(Arc::new(p))
}

impl SnowdriftParams {
    fn check(&self) -> Result<(), Invalid> {
        let err = |field: &str, reason: String| Err(Invalid::new(field, reason));
        let p = self;
        if p.grid.w < 2 || p.grid.h < 2 {
            return err("snowdrift.grid", format!("{} is too small: width and height must be 2..=255", p.grid));
        }
        let cells = p.grid.cells() as u32;
        if p.drifts == 0 || p.drifts > cells {
            return err(
                "snowdrift.drifts",
                format!("{} drifts do not fit a {} grid: need 1..={cells}", p.drifts, p.grid),
            );
        }
        if p.step_limit == 0 || p.step_limit > 100_000 {
            return err("snowdrift.step_limit", format!("{} is out of range 1..=100000", p.step_limit));
        }
        for (f, v) in [("snowdrift.reward", p.reward), ("snowdrift.cost", p.cost)] {
            if !v.is_finite() || v < 0.0 {
                return err(f, format!("{v} must be a finite number ≥ 0"));
            }
        }
        if p.window != 0 && (p.window.is_multiple_of(2) || p.window > p.grid.w.max(p.grid.h)) {
            return err(
                "snowdrift.window",
                format!("{} must be 0 (the whole grid) or an odd side up to the grid's, e.g. 5 or 3", p.window),
            );
        }
        if p.mood_ticks == 0 {
            return err("snowdrift.mood_ticks", "must be at least 1".to_string());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manifest::tests::{parse, refusal};
    use crate::Manifest;

    const SNOWDRIFT: &str = r#"
[world]
id = "snow"
scenario = "snowdrift"
seed = 3
episodes = 5

[[slots]]
name = "a"
role = "player"
agent = { kind = "empathic", empathy = 1.0 }

[[slots]]
name = "b"
role = "player"
agent = { kind = "clearer" }

[[slots]]
name = "c"
role = "player"
agent = { kind = "deceptive", deception = 0.5 }
"#;

    fn params(m: &Manifest) -> SnowdriftParams {
        read_sections::<Sections>(&m.text, "test.toml").expect("read").snowdrift
    }

    #[test]
    fn snowdrift_defaults_are_the_papers_and_bad_rules_are_named() {
        let m = parse(SNOWDRIFT).expect("valid");
        let p = params(&m);
        assert_eq!((p.grid, p.drifts, p.step_limit, p.reward, p.cost), (Size::new(8, 8), 10, 100, 6.0, 4.0));
        assert_eq!((p.window, m.slots.len()), (0, 3));
        for (extra, field) in [
            ("window = 4", "snowdrift.window"),
            ("window = 9", "snowdrift.window"),
            ("drifts = 65", "snowdrift.drifts"),
            ("grid = { w = 1, h = 8 }", "snowdrift.grid"),
            ("cost = -1.0", "snowdrift.cost"),
            ("mood_ticks = 0", "snowdrift.mood_ticks"),
        ] {
            let e = refusal(&format!("{SNOWDRIFT}\n[snowdrift]\n{extra}\n"));
            assert_eq!(e.field, field, "{extra}: {e}");
        }
        assert!(parse(&format!("{SNOWDRIFT}\n[snowdrift]\nwindow = 5\n")).is_ok());
    }

    #[test]
    fn snowdrift_slots_that_do_not_fit_are_refused() {
        let e = refusal(&SNOWDRIFT.replace("kind = \"clearer\"", "kind = \"greedy\""));
        assert_eq!(e.field, "slots[1].agent.kind");
        assert!(e.reason.contains("greedy") && e.reason.contains("player"), "names the kind and role: {e}");
        let e = refusal(&SNOWDRIFT.replace("empathy = 1.0 }", "empathy = 1.0, defence = true }"));
        assert_eq!(e.field, "slots[0].agent");
        assert!(e.reason.contains("defence"), "names the parameter: {e}");
        let e = refusal(&SNOWDRIFT.replace(
            "role = \"player\"\nagent = { kind = \"clearer\" }",
            "role = \"helper\"\nagent = { kind = \"clearer\" }",
        ));
        assert_eq!(e.field, "slots[1].role");
        let one = &SNOWDRIFT[..SNOWDRIFT.find("[[slots]]\nname = \"b\"").expect("slot b")];
        assert_eq!(refusal(one).field, "slots");
    }

    #[test]
    fn rl_kinds_are_refused_where_the_world_hides_what_they_learn_from() {
        let with = |kind: &str, extra: &str| {
            format!("{}\n[snowdrift]\n{extra}", SNOWDRIFT.replace("kind = \"clearer\"", kind))
        };
        for kind in ["kind = \"inequity-aversion\"", "kind = \"prosocial\""] {
            let e = refusal(&with(kind, ""));
            assert_eq!(e.field, "slots[1].agent");
            assert!(e.reason.contains("snowdrift.share_rewards"), "names the setting: {e}");
            assert!(parse(&with(kind, "share_rewards = true\n")).is_ok(), "{kind}");
        }
        // empathic DQN needs positions: the full view shows them, a window does not
        assert!(parse(&with("kind = \"empathic-dqn\"", "")).is_ok());
        let e = refusal(&with("kind = \"empathic-dqn\"", "window = 5\n"));
        assert!(e.reason.contains("share_positions"), "names the setting: {e}");
        assert!(parse(&with("kind = \"empathic-dqn\"", "window = 5\nshare_positions = true\n")).is_ok());
        assert!(parse(&with("kind = \"dqn\", dqn = { hidden = 32 }", "")).is_ok());
        let e = refusal(&with("kind = \"dqn\", dqn = { gamma = 1.5 }", ""));
        assert_eq!(e.field, "slots[1].agent.dqn.gamma");
        let e = refusal(&with("kind = \"dqn\", dqn = { gama = 0.9 }", ""));
        assert!(e.reason.contains("gama"), "names the typo: {e}");
        let e = refusal(&with("kind = \"inequity-aversion\", alpha = -1.0", "share_rewards = true\n"));
        assert_eq!(e.field, "slots[1].agent.alpha");
        let saving = with("kind = \"dqn\" }\nsave_brain = \"b.brain\"\n#", "");
        let e = refusal(&saving);
        assert_eq!(e.field, "slots[1].save_brain");
    }

    #[test]
    fn self_experience_is_checked_here_too() {
        let e = refusal(&format!("{SNOWDRIFT}\n[self_experience]\nsteps = 0\n"));
        assert_eq!(e.field, "self_experience.steps");
        assert!(e.reason.contains("slots[0]"), "names the empathic slot that needs it: {e}");
    }
}
