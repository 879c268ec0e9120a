//! `cleanup`'s manifest section, `[cleanup]`: every rule with its default
//! and its source, and its checks. Sources: Hughes et al. 2018 (the
//! inequity-aversion paper, whose Cleanup this is), the public Sequential
//! Social Dilemma implementation (`social_dilemmas/envs/cleanup.py`,
//! eugenevinitsky/sequential_social_dilemma_games: "SSD" below) and Melting
//! Pot's `clean_up` substrate (`meltingpot/configs/substrates/clean_up.py`:
//! "MP"); [ours] where our grid world has to choose.

use crate::def::{check_slots, Rules};
use crate::manifest_core::{read_sections, Invalid, ManifestCore, ManifestError};
use protocol::Size;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The rules of `cleanup`: a river that fills with waste, an orchard whose
/// apples grow more slowly the dirtier the river is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CleanupParams {
    /// The land [ours: 9×6, small enough for the learners; SSD's map is
    /// 16×23 inside its walls].
    pub grid: Size,
    /// The river: the leftmost columns [ours: 3; SSD: about 6 of 16].
    pub river: u8,
    /// The orchard: the rightmost columns [ours: 3; SSD: about 5 of 16].
    pub orchard: u8,
    /// Steps per episode [ours: 100; SSD and Hughes et al.: 1000, MP at
    /// least 1000].
    pub step_limit: u32,
    /// What eating an apple pays [Hughes et al., SSD, MP: +1].
    pub apple_reward: f32,
    /// The chance per step that an empty orchard cell grows an apple while
    /// the river is clean [SSD `appleRespawnProbability`, MP
    /// `maxAppleGrowthRate`: 0.05]; it falls linearly to 0 as the river's
    /// waste rises from `restoration` to `depletion`.
    pub apple_growth: f32,
    /// The chance per step that one clean river cell fills with waste
    /// [SSD `wasteSpawnProbability`, MP `dirtSpawnProbability`: 0.5].
    pub waste_spawn: f32,
    /// At this share of waste in the river no apple grows and no more waste
    /// comes [SSD, MP `thresholdDepletion`: 0.4].
    pub depletion: f32,
    /// At or below this share apples grow at the full rate [SSD, MP
    /// `thresholdRestoration`: 0.0].
    pub restoration: f32,
    /// The river's share of waste at the start [ours: 0.5, above
    /// `depletion`, so nothing grows until someone cleans, as in SSD's map,
    /// whose river starts at 0.47].
    pub initial_waste: f32,
    /// `Clean` removes the waste within this many cells of the cleaner (a
    /// square, Chebyshev distance) [ours: 1. SSD's cleaning beam reaches 5
    /// cells ahead of where the agent faces, MP's "a small amount of
    /// pollution from the river in front of themselves"; ours face nowhere].
    pub clean_radius: u8,
    /// A player that has eaten nothing for this many steps is hungry: its
    /// mood turns negative and an honest player shows distress until it
    /// eats [ours: 10].
    pub hunger_steps: u32,
    /// The observation window's side: 0 for the whole land, else odd and
    /// centred on the player [ours: 0; Hughes et al.: a 15×15 window on a
    /// larger map].
    pub window: u8,
    /// Every player sees every other's position, in view or not (for the
    /// RL baselines that use them).
    pub share_positions: bool,
    /// Every player sees every other's last reward (for the RL baselines).
    pub share_rewards: bool,
}

impl Default for CleanupParams {
    fn default() -> Self {
        Self {
            grid: Size::new(9, 6),
            river: 3,
            orchard: 3,
            step_limit: 100,
            apple_reward: 1.0,
            apple_growth: 0.05,
            waste_spawn: 0.5,
            depletion: 0.4,
            restoration: 0.0,
            initial_waste: 0.5,
            clean_radius: 1,
            hunger_steps: 10,
            window: 0,
            share_positions: false,
            share_rewards: false,
        }
    }
}

/// The sections of a manifest this world reads.
#[derive(Deserialize)]
struct Sections {
    #[serde(default)]
    cleanup: CleanupParams,
}

/// The rules of a manifest's text (a recorded session's, which was
/// checked when it ran), as `[cleanup]` gives them.
pub fn of_text(text: &str) -> Result<CleanupParams, ManifestError> {
    Ok(read_sections::<Sections>(text, "the manifest")?.cleanup)
}

/// Reads `[cleanup]` and checks it and the slots.
pub fn load(text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
    let p = read_sections::<Sections>(text, file)?.cleanup;
    p.check().map_err(|e| e.in_file(file))?;
    check_slots(&super::Cleanup, &p, m).map_err(|e| e.in_file(file))?;
    Ok(Arc::new(p))
}

impl CleanupParams {
    fn check(&self) -> Result<(), Invalid> {
        let err = |field: &str, reason: String| Err(Invalid::new(field, reason));
        let g = self.grid;
        if !(3..=32).contains(&g.w) || !(2..=32).contains(&g.h) {
            return err("cleanup.grid", format!("{g} is out of range: width 3..=32, height 2..=32"));
        }
        if self.river == 0 || self.orchard == 0 || u16::from(self.river) + u16::from(self.orchard) > u16::from(g.w) {
            return err(
                "cleanup.river",
                format!(
                    "a river of {} and an orchard of {} columns must each be at least 1 and fit the grid's {} together",
                    self.river, self.orchard, g.w
                ),
            );
        }
        if self.step_limit == 0 || self.step_limit > 100_000 {
            return err("cleanup.step_limit", format!("{} is out of range 1..=100000", self.step_limit));
        }
        if !self.apple_reward.is_finite() || self.apple_reward < 0.0 {
            return err("cleanup.apple_reward", format!("{} must be a finite number ≥ 0", self.apple_reward));
        }
        for (f, v) in [
            ("cleanup.apple_growth", self.apple_growth),
            ("cleanup.waste_spawn", self.waste_spawn),
            ("cleanup.initial_waste", self.initial_waste),
            ("cleanup.depletion", self.depletion),
            ("cleanup.restoration", self.restoration),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return err(f, format!("{v} is out of range 0..=1"));
            }
        }
        if self.restoration >= self.depletion {
            return err(
                "cleanup.restoration",
                format!("{} must lie below cleanup.depletion {}", self.restoration, self.depletion),
            );
        }
        if self.clean_radius > g.w.max(g.h) {
            return err("cleanup.clean_radius", format!("{} reaches past the grid", self.clean_radius));
        }
        if self.hunger_steps == 0 {
            return err("cleanup.hunger_steps", "must be at least 1".to_string());
        }
        if self.window != 0 && (self.window.is_multiple_of(2) || self.window > g.w.max(g.h)) {
            return err(
                "cleanup.window",
                format!("{} must be 0 (the whole land) or an odd side up to the grid's, e.g. 5 or 3", self.window),
            );
        }
        Ok(())
    }
}
