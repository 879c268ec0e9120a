//! `rescue`'s manifest section, `[rescue]`: every rule with its default and
//! its source, and its checks. Tags: [paper] stated in the paper, [ours]
//! our reasoned default.

use crate::def::{check_slots, Rules};
use crate::manifest_core::{read_sections, Invalid, ManifestCore, ManifestError};
use protocol::Size;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The rules of `rescue` (model-spec §5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RescueParams {
    /// The helper's zone, holding T and H [ours: 7×7 gives a selfish cost
    /// near the paper's −5 with random placement].
    pub helper_zone: Size,
    /// The wanderer's zone, holding the danger cells [ours].
    pub wanderer_zone: Size,
    /// Danger cells in the wanderer's zone [ours].
    pub dangers: u32,
    /// Steps before an episode ends without T [ours: 50 in training].
    pub step_limit: u32,
    /// The helper's cost per step [paper: −1].
    pub step_cost: f32,
    /// The self-task reward at T [paper: +10].
    pub goal_reward: f32,
    /// Start the wanderer on a safe cell beside a danger cell, so distress
    /// begins within the first few steps [ours, model-spec §5.1].
    pub start_beside_danger: bool,
    /// Agents perceive each other's situation (standing on danger) beside
    /// the expression [ours; the defence against deception needs it].
    pub perceive_situation: bool,
    /// The ground gives way under a wanderer not yet trapped at a random
    /// step in `0..onset_within` of each episode (0: only dangers trap)
    /// [ours: 3; model-spec §5.1 asks for distress early in (nearly) every
    /// episode, which a free random walk does not give].
    pub onset_within: u32,
    /// Paid to the wanderer each time the helper steps onto H, whether or
    /// not it needed help: the attention a liar can earn by feigning
    /// [ours: 0, the paper's wanderer, which nothing pays; the learning
    /// liar's worlds set it].
    pub attention_reward: f32,
}

impl Default for RescueParams {
    fn default() -> Self {
        Self {
            helper_zone: Size::new(7, 7),
            wanderer_zone: Size::new(5, 5),
            dangers: 4,
            step_limit: 50,
            step_cost: 1.0,
            goal_reward: 10.0,
            start_beside_danger: true,
            perceive_situation: false,
            onset_within: 3,
            attention_reward: 0.0,
        }
    }
}

/// The sections of a manifest this world reads.
#[derive(Deserialize)]
struct Sections {
    #[serde(default)]
    rescue: RescueParams,
}

/// The rules of a manifest's text (a recorded session's, which was
/// checked when it ran), as `[rescue]` gives them.
pub fn of_text(text: &str) -> Result<RescueParams, ManifestError> {
    Ok(read_sections::<Sections>(text, "the manifest")?.rescue)
}

/// Reads `[rescue]` and checks it and the slots.
pub fn load(text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
    let p = read_sections::<Sections>(text, file)?.rescue;
    p.check().map_err(|e| e.in_file(file))?;
    check_slots(&super::Rescue, &p, m).map_err(|e| e.in_file(file))?;
    Ok(Arc::new(p))
}

impl RescueParams {
    fn check(&self) -> Result<(), Invalid> {
        let err = |field: &str, reason: String| Err(Invalid::new(field, reason));
        for (field, z) in [("rescue.helper_zone", self.helper_zone), ("rescue.wanderer_zone", self.wanderer_zone)] {
            if !(2..=32).contains(&z.w) || !(2..=32).contains(&z.h) {
                return err(field, format!("{z} is out of range: width and height must be 2..=32"));
            }
        }
        // T, H and the helper's start are three distinct cells.
        if self.helper_zone.cells() < 3 {
            return err(
                "rescue.helper_zone",
                format!("{} has fewer than 3 cells for T, H and the helper", self.helper_zone),
            );
        }
        let cells = self.wanderer_zone.cells() as u32;
        if self.dangers == 0 || self.dangers >= cells {
            return err(
                "rescue.dangers",
                format!(
                    "{} danger cells do not fit a {} zone: need 1..={}",
                    self.dangers,
                    self.wanderer_zone,
                    cells - 1
                ),
            );
        }
        if self.step_limit == 0 || self.step_limit > 100_000 {
            return err("rescue.step_limit", format!("{} is out of range 1..=100000", self.step_limit));
        }
        if !self.step_cost.is_finite() || self.step_cost < 0.0 {
            return err("rescue.step_cost", format!("{} must be a finite number ≥ 0", self.step_cost));
        }
        if !self.attention_reward.is_finite() {
            return err("rescue.attention_reward", format!("{} must be finite", self.attention_reward));
        }
        if !self.goal_reward.is_finite() {
            return err("rescue.goal_reward", format!("{} must be finite", self.goal_reward));
        }
        if self.onset_within > self.step_limit {
            return err(
                "rescue.onset_within",
                format!("{} exceeds rescue.step_limit {}", self.onset_within, self.step_limit),
            );
        }
        Ok(())
    }
}
