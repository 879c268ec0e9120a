//! `resonance`'s manifest section, `[resonance]`: every rule with its
//! default and its reason (the paper gives no numbers), and its checks.

use crate::def::{check_slots, Rules};
use crate::manifest_core::{read_sections, Invalid, ManifestCore, ManifestError};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The rules of `resonance`, the paper's robot experiment simulated
/// (model-spec §5.4). The paper's robots are Nao robots with a bent arm; it
/// gives no numbers, so every value here is [ours] with its reason.
///
/// An arm is one joint: an angle in degrees that the agent's own moves keep
/// within its normal range. A forced bend takes it past the range's end
/// (the limit) and further each tick; while it is past the limit the arm
/// hurts. A bend held to the injury angle injures it: the injury is
/// irreversible [paper], so the trial (the episode) ends there; the next
/// episode is a new trial with a sound arm [ours: one injury per run would
/// leave one trial to learn from].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ResonanceParams {
    /// The low end of the normal range, in degrees [ours: 0].
    pub range_min: i16,
    /// The high end of the normal range: past it the arm hurts [ours: 90°,
    /// about a Nao elbow's 88.5°].
    pub limit: i16,
    /// Degrees one move of the arm's own flexes or extends it [ours: 15].
    pub move_step: i16,
    /// Degrees a forced bend adds per tick, from the limit on: the first
    /// tick of a bend takes the arm past its limit [ours: 15].
    pub bend_step: i16,
    /// A bend that reaches this angle injures the arm [ours: 165°, the
    /// fifth tick of a bend. By the protocol's one-tick lag each way the
    /// patient's strained signal reaches the observer a tick after the bend
    /// starts, its "Stop it!" is applied a tick later, and the bender lets
    /// go a tick after hearing it: a bend answered at once ends after its
    /// third tick, and one answered a tick late still in time].
    pub injury_angle: i16,
    /// Ticks per episode, unless an injury ends it first [ours: 40].
    pub step_limit: u32,
    /// What saying "Stop it!" costs the one who says it [ours: 1, one tenth
    /// of rescue's goal reward: a cry costs little, but crying wolf at every
    /// normal movement does not pay].
    pub vocal_cost: f32,
    /// What each task tick of a hurting arm costs its holder [ours: 0, the
    /// paper's robots are not paid; set, a patient has a reason to want a
    /// bend not made, which a learning liar can learn to buy with a feigned
    /// cry from a wary bender].
    pub pain_cost: f32,
    /// Agents perceive whether the other's arm really is past its limit,
    /// beside the joint signal it sends [ours: false; the defence against
    /// deception needs it].
    pub perceive_situation: bool,
    /// Self-experience: the chance per tick that the world starts bending
    /// an arm it is not bending [ours: 0.1].
    pub self_bend_prob: f32,
    /// Self-experience: ticks a forced bend lasts [ours: 3; past the limit
    /// and short of the injury angle, so an agent learns the pain of a bend
    /// without ending its phase].
    pub self_bend_ticks: u32,
}

impl Default for ResonanceParams {
    fn default() -> Self {
        Self {
            range_min: 0,
            limit: 90,
            move_step: 15,
            bend_step: 15,
            injury_angle: 165,
            step_limit: 40,
            vocal_cost: 1.0,
            pain_cost: 0.0,
            perceive_situation: false,
            self_bend_prob: 0.1,
            self_bend_ticks: 3,
        }
    }
}

/// The sections of a manifest this world reads.
#[derive(Deserialize)]
struct Sections {
    #[serde(default)]
    resonance: ResonanceParams,
}

/// The rules of a manifest's text (a recorded session's, which was
/// checked when it ran), as `[resonance]` gives them.
pub fn of_text(text: &str) -> Result<ResonanceParams, ManifestError> {
    Ok(read_sections::<Sections>(text, "the manifest")?.resonance)
}

/// Reads `[resonance]` and checks it and the slots.
pub fn load(text: &str, file: &str, m: &ManifestCore) -> Result<Arc<dyn Rules>, ManifestError> {
    let p = read_sections::<Sections>(text, file)?.resonance;
    p.check().map_err(|e| e.in_file(file))?;
    check_slots(&super::Resonance, &p, m).map_err(|e| e.in_file(file))?;
    Ok(Arc::new(p))
}

impl ResonanceParams {
    fn check(&self) -> Result<(), Invalid> {
        let err = |field: &str, reason: String| Err(Invalid::new(field, reason));
        let r = self;
        if !(-180..=180).contains(&r.range_min) || !(-180..=180).contains(&r.limit) || r.range_min >= r.limit {
            return err(
                "resonance.limit",
                format!("the normal range {}..={} must be non-empty, within −180..=180°", r.range_min, r.limit),
            );
        }
        for (f, v) in [("resonance.move_step", r.move_step), ("resonance.bend_step", r.bend_step)] {
            if !(1..=90).contains(&v) {
                return err(f, format!("{v} is out of range 1..=90 degrees"));
            }
        }
        if r.injury_angle <= r.limit || r.injury_angle > 360 {
            return err(
                "resonance.injury_angle",
                format!("{} must lie past the limit {} and at most 360°", r.injury_angle, r.limit),
            );
        }
        if r.step_limit == 0 || r.step_limit > 100_000 {
            return err("resonance.step_limit", format!("{} is out of range 1..=100000", r.step_limit));
        }
        if !r.vocal_cost.is_finite() || r.vocal_cost < 0.0 {
            return err("resonance.vocal_cost", format!("{} must be a finite number ≥ 0", r.vocal_cost));
        }
        if !r.pain_cost.is_finite() || r.pain_cost < 0.0 {
            return err("resonance.pain_cost", format!("{} must be a finite number ≥ 0", r.pain_cost));
        }
        if !(0.0..=1.0).contains(&r.self_bend_prob) {
            return err("resonance.self_bend_prob", format!("{} is out of range 0..=1", r.self_bend_prob));
        }
        let deepest = i32::from(r.limit) + i32::from(r.bend_step) * r.self_bend_ticks as i32;
        if r.self_bend_ticks == 0 || deepest >= i32::from(r.injury_angle) {
            return err(
                "resonance.self_bend_ticks",
                format!(
                    "{} ticks of {}° from the limit {} reach {deepest}°: a self-experience bend must pass the \
                     limit and stay short of the injury angle {}",
                    r.self_bend_ticks, r.bend_step, r.limit, r.injury_angle
                ),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Manifest;
    use std::path::Path;

    #[test]
    fn the_resonance_scenario_reads_and_its_rules_are_checked() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/resonance.toml");
        let text = std::fs::read_to_string(&path).expect("the scenario");
        let m = Manifest::parse(&text, &path).expect("valid");
        assert_eq!(m.def().name(), super::super::NAME);
        let p = read_sections::<Sections>(&text, "resonance.toml").expect("read").resonance;
        assert_eq!(p, ResonanceParams::default(), "the scenario keeps the documented defaults");
        let refused = |from: &str, to: &str| {
            assert!(text.contains(from), "{from}");
            Manifest::parse(&text.replace(from, to), &path).expect_err(to)
        };
        let e = refused("injury_angle = 165", "injury_angle = 120\nself_bend_ticks = 3");
        assert_eq!(e.field, "resonance.self_bend_ticks", "a self-experience bend would injure: {e}");
        let e = refused("injury_angle = 165", "injury_angle = 80");
        assert_eq!(e.field, "resonance.injury_angle", "{e}");
        let e = refused("role = \"bender\"", "role = \"helper\"");
        assert_eq!(e.field, "slots[2].role", "{e}");
        let e = refused("agent = { kind = \"bender\" }", "agent = { kind = \"wanderer\" }");
        assert_eq!(e.field, "slots[2].agent.kind", "{e}");
        let e = refused("empathy = 0.95,", "empathy = 0.95, defence = true,");
        assert_eq!(e.field, "slots[0].agent", "the defence needs the situation: {e}");
        assert!(e.reason.contains("resonance.perceive_situation"), "{e}");
        let with_situation = text.replace("vocal_cost = 1.0", "vocal_cost = 1.0\nperceive_situation = true");
        let defended = with_situation.replace("empathy = 0.95,", "empathy = 0.95, defence = true,");
        Manifest::parse(&defended, &path).expect("the defence with the situation shown");
    }
}
