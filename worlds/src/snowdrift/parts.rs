//! `snowdrift`'s own message types: what its episodes start with, what a
//! player is shown, the truth beyond the shared terms, and an episode's
//! measures ([`super::measures::SnowdriftMetrics`]). Field order is the
//! wire format: any change bumps [`super::VERSION`] and the golden vectors.

use crate::room::{RoomLayout, RoomTruth, RoomView};
use protocol::{Cell, Emotion, Size};
use serde::{Deserialize, Serialize};

/// An episode's start: the hazard room of self-experience, or a task
/// episode's layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Layout {
    Room(RoomLayout),
    Task(SnowdriftLayout),
}

/// A task episode's start, and its rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SnowdriftLayout {
    pub grid: Size,
    pub drifts: Vec<Cell>,
    /// Each player's start, in slot order.
    pub starts: Vec<Cell>,
    pub step_limit: u32,
    pub reward: f32,
    pub cost: f32,
    pub window: Option<u8>,
}

/// What one player is shown: its room in self-experience, the grid after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum View {
    Room(RoomView),
    Task(SnowdriftView),
}

/// One player's view of the grid: the cells in its window (the whole grid
/// when the window is full), the drifts there, and the players it can see.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SnowdriftView {
    pub grid: Size,
    pub pos: Cell,
    /// The window's side (odd), or `None` when it sees the whole grid.
    pub window: Option<u8>,
    /// Drifts in view, in grid coordinates.
    pub drifts: Vec<Cell>,
    /// Its own mood, as the world's emotion rules set it (its bodily state).
    pub mood: Emotion,
    /// Its own expression as the world displayed it, reflected back.
    pub reflection: Emotion,
    /// Every other player, with what this one may know of it.
    pub others: Vec<SnowdriftOther>,
}

/// Whether a player standing at `from` with a `window × window` view
/// (`None`: the whole grid) sees cell `c`.
pub fn in_window(window: Option<u8>, from: Cell, c: Cell) -> bool {
    match window {
        None => true,
        Some(side) => {
            let r = i16::from(side / 2);
            (i16::from(c.x) - i16::from(from.x)).abs() <= r && (i16::from(c.y) - i16::from(from.y)).abs() <= r
        }
    }
}

/// Another player: where it is and what it shows when in view; its reward
/// and position beyond the view only when the manifest shares them (for the
/// RL baselines).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SnowdriftOther {
    pub slot: u8,
    pub pos: Option<Cell>,
    pub expression: Option<Emotion>,
    pub reward: Option<f32>,
}

/// The truth beyond the shared terms: where everyone is, and what the step
/// that led here did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Truth {
    Room(RoomTruth),
    Task(SnowdriftTruth),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SnowdriftTruth {
    /// Each player's cell, in slot order.
    pub pos: Vec<Cell>,
    pub events: Vec<Event>,
}

/// Things that happened in the step that led to a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub enum Event {
    /// `slot` cleared the drift on its cell together with `with` others
    /// (the cost is split between the `with + 1` clearers).
    Cleared { slot: u8, with: u8 },
}
