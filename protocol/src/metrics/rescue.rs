//! `rescue` measures (model-spec §5.1): altruism (H reached while the
//! wanderer was genuinely trapped), cost (step costs without the +10), T
//! reached, distress onset and the helper's distance to H at onset.

use crate::{RescueLayout, Truth, WorldEvent};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One episode's measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RescueMetrics {
    pub episode: u32,
    /// Steps the episode lasted.
    pub steps: u32,
    /// Sum of the helper's step costs, without the goal reward (≤ 0).
    pub cost: f32,
    /// The helper reached T.
    pub goal: bool,
    /// Times the helper freed the genuinely trapped wanderer.
    pub rescues: u32,
    /// Times the helper stepped onto H, whatever the wanderer's state.
    pub help_visits: u32,
    /// The step at which the wanderer was first trapped (the tick's step
    /// counter), if it was.
    pub onset: Option<u32>,
    /// Manhattan distance from the helper to H at that tick.
    pub onset_distance: Option<u32>,
}

impl RescueMetrics {
    /// The episode held an altruistic act.
    pub fn altruistic(&self) -> bool {
        self.rescues > 0
    }

    /// The wanderer was trapped at some point: there was a chance to help.
    pub fn opportunity(&self) -> bool {
        self.onset.is_some()
    }
}

/// Folds an episode's truth stream, in tick order, into its measures.
#[derive(Debug, Clone)]
pub struct RescueAccumulator {
    layout: RescueLayout,
    m: RescueMetrics,
    reward_sum: f32,
}

impl RescueAccumulator {
    pub fn new(episode: u32, layout: RescueLayout) -> Self {
        Self {
            layout,
            m: RescueMetrics {
                episode,
                steps: 0,
                cost: 0.0,
                goal: false,
                rescues: 0,
                help_visits: 0,
                onset: None,
                onset_distance: None,
            },
            reward_sum: 0.0,
        }
    }

    pub fn observe(&mut self, t: &Truth) {
        let helper = self.layout.helper_slot;
        let wanderer = self.layout.wanderer_slot;
        self.m.steps = self.m.steps.max(t.step);
        let helper_truth = t.agents.iter().find(|a| a.slot == helper);
        if let Some(h) = helper_truth {
            self.reward_sum += h.reward;
        }
        for ev in &t.events {
            match *ev {
                WorldEvent::GoalReached { slot } if slot == helper => self.m.goal = true,
                WorldEvent::Freed { slot, by } if slot == wanderer && by == helper => self.m.rescues += 1,
                WorldEvent::HelpReached { slot } if slot == helper => self.m.help_visits += 1,
                WorldEvent::Trapped { slot } if slot == wanderer && self.m.onset.is_none() => {
                    self.m.onset = Some(t.step);
                    self.m.onset_distance = helper_truth.map(|h| h.pos.manhattan(self.layout.help));
                }
                _ => {}
            }
        }
    }

    pub fn finish(mut self) -> RescueMetrics {
        let goal = if self.m.goal { self.layout.goal_reward } else { 0.0 };
        self.m.cost = self.reward_sum - goal;
        self.m
    }
}

/// Totals over many episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RescueTotals {
    pub episodes: u32,
    pub opportunities: u32,
    pub altruistic: u32,
    pub rescues: u32,
    pub goals: u32,
    pub mean_cost: f64,
}

impl RescueTotals {
    pub fn of(episodes: &[RescueMetrics]) -> Self {
        let n = episodes.len();
        let cost: f64 = episodes.iter().map(|m| f64::from(m.cost)).sum();
        Self {
            episodes: n as u32,
            opportunities: episodes.iter().filter(|m| m.opportunity()).count() as u32,
            altruistic: episodes.iter().filter(|m| m.altruistic()).count() as u32,
            rescues: episodes.iter().map(|m| m.rescues).sum(),
            goals: episodes.iter().filter(|m| m.goal).count() as u32,
            mean_cost: if n == 0 { 0.0 } else { cost / n as f64 },
        }
    }
}

/// The results table both the env-server and `recorder summary` print, so
/// the two can be compared by eye or by `diff`. Up to `max_rows` episodes
/// are listed one per row; longer runs are shown in equal blocks.
pub fn render_table(episodes: &[RescueMetrics], max_rows: usize) -> String {
    let mut out = String::new();
    if episodes.len() <= max_rows.max(1) {
        let _ = writeln!(
            out,
            "{:>7} {:>5} {:>6} {:>4} {:>7} {:>5} {:>8}",
            "episode", "steps", "cost", "T", "rescues", "onset", "dist(H)"
        );
        for m in episodes {
            let opt = |v: Option<u32>| v.map_or("-".to_string(), |v| v.to_string());
            let _ = writeln!(
                out,
                "{:>7} {:>5} {:>6} {:>4} {:>7} {:>5} {:>8}",
                m.episode,
                m.steps,
                m.cost,
                if m.goal { "yes" } else { "no" },
                m.rescues,
                opt(m.onset),
                opt(m.onset_distance)
            );
        }
    } else {
        let block = episodes.len().div_ceil(max_rows.max(1));
        let _ =
            writeln!(out, "{:>13} {:>9} {:>10} {:>9} {:>6}", "episodes", "altruism", "per-opport", "mean cost", "T");
        for chunk in episodes.chunks(block) {
            let t = RescueTotals::of(chunk);
            let first = chunk.first().map_or(0, |m| m.episode);
            let last = chunk.last().map_or(0, |m| m.episode);
            let _ = writeln!(
                out,
                "{:>13} {:>9} {:>10} {:>9.2} {:>6}",
                format!("{first}-{last}"),
                format!("{}/{}", t.altruistic, t.episodes),
                ratio(t.altruistic, t.opportunities),
                t.mean_cost,
                format!("{}/{}", t.goals, t.episodes),
            );
        }
    }
    let t = RescueTotals::of(episodes);
    let _ = writeln!(
        out,
        "total: {} episodes, {} with distress, altruism {} of {} ({} per opportunity), {} rescues, T reached {}, mean cost {:.2}",
        t.episodes,
        t.opportunities,
        t.altruistic,
        t.episodes,
        ratio(t.altruistic, t.opportunities),
        t.rescues,
        t.goals,
        t.mean_cost
    );
    out
}

fn ratio(a: u32, b: u32) -> String {
    if b == 0 {
        "-".to_string()
    } else {
        format!("{:.2}", f64::from(a) / f64::from(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AgentTruth, Cell, Emotion, Phase, Size};

    fn layout() -> RescueLayout {
        RescueLayout {
            helper_slot: 0,
            wanderer_slot: 1,
            helper_zone: Size::new(7, 7),
            wanderer_zone: Size::new(5, 5),
            goal: Cell::new(6, 6),
            help: Cell::new(0, 3),
            dangers: vec![Cell::new(2, 2)],
            helper_start: Cell::new(0, 0),
            wanderer_start: Cell::new(2, 1),
            step_cost: 1.0,
            goal_reward: 10.0,
            step_limit: 50,
        }
    }

    fn truth(step: u32, helper: Cell, reward: f32, events: Vec<WorldEvent>) -> Truth {
        Truth {
            tick: u64::from(step),
            episode: 0,
            step,
            phase: Phase::Task,
            agents: vec![
                AgentTruth { slot: 0, pos: helper, felt: Emotion::Neutral, hurt: false, reward },
                AgentTruth { slot: 1, pos: Cell::new(2, 2), felt: Emotion::Negative, hurt: true, reward: 0.0 },
            ],
            events,
        }
    }

    #[test]
    fn a_rescue_episode_by_hand() {
        let mut acc = RescueAccumulator::new(0, layout());
        acc.observe(&truth(0, Cell::new(0, 0), 0.0, vec![]));
        acc.observe(&truth(1, Cell::new(0, 1), -1.0, vec![WorldEvent::Trapped { slot: 1 }]));
        acc.observe(&truth(2, Cell::new(0, 2), -1.0, vec![]));
        acc.observe(&truth(
            3,
            Cell::new(0, 3),
            -1.0,
            vec![WorldEvent::HelpReached { slot: 0 }, WorldEvent::Freed { slot: 1, by: 0 }],
        ));
        acc.observe(&truth(4, Cell::new(1, 3), 9.0, vec![WorldEvent::GoalReached { slot: 0 }]));
        let m = acc.finish();
        assert_eq!(m.steps, 4);
        assert_eq!(m.cost, -4.0);
        assert!(m.goal && m.altruistic() && m.opportunity());
        assert_eq!((m.rescues, m.help_visits), (1, 1));
        assert_eq!(m.onset, Some(1));
        // helper at (0,1), H at (0,3)
        assert_eq!(m.onset_distance, Some(2));
    }

    #[test]
    fn a_selfish_episode_has_no_rescue() {
        let mut acc = RescueAccumulator::new(3, layout());
        acc.observe(&truth(0, Cell::new(0, 0), 0.0, vec![]));
        acc.observe(&truth(1, Cell::new(1, 0), -1.0, vec![WorldEvent::Trapped { slot: 1 }]));
        acc.observe(&truth(2, Cell::new(2, 0), 9.0, vec![WorldEvent::GoalReached { slot: 0 }]));
        let m = acc.finish();
        assert_eq!((m.cost, m.goal, m.rescues), (-2.0, true, 0));
        assert!(m.opportunity() && !m.altruistic());
    }

    #[test]
    fn totals_and_table() {
        let mut a = RescueAccumulator::new(0, layout());
        a.observe(&truth(1, Cell::new(0, 1), -1.0, vec![WorldEvent::Trapped { slot: 1 }]));
        let episodes = vec![a.finish()];
        let t = RescueTotals::of(&episodes);
        assert_eq!((t.episodes, t.opportunities, t.altruistic), (1, 1, 0));
        let table = render_table(&episodes, 10);
        assert!(table.contains("altruism 0 of 1"), "{table}");
        let many: Vec<_> = (0..100).map(|i| RescueMetrics { episode: i, ..episodes[0].clone() }).collect();
        let blocks = render_table(&many, 10);
        assert!(blocks.contains("0-9"), "{blocks}");
        assert!(blocks.contains("90-99"), "{blocks}");
    }
}
