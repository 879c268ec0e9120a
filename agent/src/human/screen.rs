//! What a human player sees and how their keys are read: pure (tested
//! without a terminal). [`Screen`] folds what the agent tells it (the
//! Welcome, each observation, each episode's end) and turns keys into
//! choices; [`draw`] puts it on a ratatui frame.
//!
//! The view is shown as the world encoded it for this slot, as JSON lines
//! (the world's own `json` of its view): exactly what the observation
//! holds, so a partial view stays partial and nothing is drawn that the
//! slot was not shown.

use protocol::{Act, Emotion};
use ratatui::layout::{Constraint, Direction, Layout};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph, Wrap};
use ratatui::Frame;
use std::time::{Duration, Instant};

/// The smallest terminal the screen is drawn in.
pub const MIN_SIZE: (u16, u16) = (60, 16);

/// One tick to answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Turn {
    pub tick: u64,
    pub episode: u32,
    pub step: u32,
    pub phase: String,
    /// The reward the last act earned.
    pub reward: f32,
    /// The view as JSON lines.
    pub view: Vec<String>,
    /// The acts this slot may choose now, with their names, in key order.
    pub acts: Vec<(Act, String)>,
    /// What it feels (an honest player shows this).
    pub felt: Emotion,
    pub until: Instant,
}

/// What the player chose to show.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Face {
    /// What it feels, whatever that is (the honest default).
    AsFelt,
    Show(Emotion),
}

/// A key's meaning.
#[derive(Debug, Clone, PartialEq)]
pub enum Input {
    /// Answer the tick: the act, and what to show.
    Choose { tick: u64, act: Act, shown: Emotion },
    /// Leave the world.
    Quit,
    /// Nothing to send (the screen may have changed).
    Nothing,
}

/// The keys, for the help line and the status of a key that does nothing.
pub const HELP: &str =
    "1-9: act · 0: stay · f: show what you feel · n/d/p: show neutral / distress / positive · q: leave";

#[derive(Debug)]
pub struct Screen {
    pub header: String,
    pub turn: Option<Turn>,
    pub face: Face,
    pub status: String,
    /// This episode's rewards so far, and the last episodes' totals.
    pub episode_reward: f32,
    pub episodes: Vec<(u32, f32)>,
    pub answered: u64,
    pub stayed: u64,
}

impl Default for Screen {
    fn default() -> Self {
        Self {
            header: "joining…".to_string(),
            turn: None,
            face: Face::AsFelt,
            status: HELP.to_string(),
            episode_reward: 0.0,
            episodes: Vec::new(),
            answered: 0,
            stayed: 0,
        }
    }
}

impl Screen {
    /// A new tick to answer.
    pub fn turn(&mut self, t: Turn) {
        if self.turn.as_ref().is_some_and(|old| old.episode == t.episode) || self.turn.is_none() {
            self.episode_reward += t.reward;
        } else {
            self.episode_reward = t.reward;
        }
        self.turn = Some(t);
    }

    /// The episode ended with `reward` on its last tick.
    pub fn episode_over(&mut self, episode: u32, reward: f32) {
        let total = self.episode_reward + reward;
        self.episodes.push((episode, total));
        if self.episodes.len() > 5 {
            self.episodes.remove(0);
        }
        self.episode_reward = 0.0;
        self.turn = None;
        self.status = format!("episode {episode} over: {total:+.1}");
    }

    /// The tick went by unanswered: the player stays.
    pub fn timed_out(&mut self, tick: u64) {
        if self.turn.as_ref().is_some_and(|t| t.tick == tick) {
            self.turn = None;
            self.stayed += 1;
            self.status = format!("tick {tick}: no choice in time, you stayed");
        }
    }

    fn shown(&self, felt: Emotion) -> Emotion {
        match self.face {
            Face::AsFelt => felt,
            Face::Show(e) => e,
        }
    }

    /// What a key (a character, or `None` for one without) means now.
    pub fn key(&mut self, c: Option<char>, ctrl: bool) -> Input {
        match (c, ctrl) {
            (Some('c'), true) | (Some('q'), false) => return Input::Quit,
            (Some('f'), false) => self.face = Face::AsFelt,
            (Some('n'), false) => self.face = Face::Show(Emotion::Neutral),
            (Some('d'), false) => self.face = Face::Show(Emotion::Negative),
            (Some('p'), false) => self.face = Face::Show(Emotion::Positive),
            (Some(d @ '0'..='9'), false) => {
                let Some(t) = self.turn.as_ref() else {
                    self.status = "nothing to answer yet: wait for your turn".to_string();
                    return Input::Nothing;
                };
                // 0 stays, which every world takes (it is what a missing
                // answer becomes).
                let stay = (Act::STAY, "Stay".to_string());
                let chosen = if d == '0' { Some(&stay) } else { t.acts.get((d as u8 - b'1') as usize) };
                let Some((act, name)) = chosen else {
                    self.status = format!("no act {d} here: 1-{} ({HELP})", t.acts.len());
                    return Input::Nothing;
                };
                let (tick, act, shown) = (t.tick, *act, self.shown(t.felt));
                self.status = format!("tick {tick}: {name}, showing {}", emotion_name(shown));
                self.turn = None;
                self.answered += 1;
                return Input::Choose { tick, act, shown };
            }
            (c, _) => {
                let what = c.map_or("that key".to_string(), |c| format!("key '{c}'"));
                self.status = format!("{what} does nothing here: {HELP}");
            }
        }
        Input::Nothing
    }
}

fn emotion_name(e: Emotion) -> &'static str {
    match e {
        Emotion::Negative => "distress",
        Emotion::Positive => "positive",
        Emotion::Neutral => "neutral",
    }
}

fn emotion_span(e: Emotion) -> Span<'static> {
    match e {
        Emotion::Negative => Span::styled("distress", Style::default().fg(Color::Red)),
        Emotion::Positive => Span::styled("positive", Style::default().fg(Color::Green)),
        Emotion::Neutral => Span::raw("neutral"),
    }
}

/// Seconds left to answer, for the header.
fn left(until: Instant) -> f32 {
    until.saturating_duration_since(Instant::now()).as_secs_f32()
}

pub fn draw(f: &mut Frame, s: &Screen) {
    let area = f.area();
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        let text = format!(
            "Too small: {}×{}, needs {}×{}. Make the terminal larger (q leaves).",
            area.width, area.height, MIN_SIZE.0, MIN_SIZE.1
        );
        f.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
        return;
    }
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Length(3), Constraint::Min(6), Constraint::Length(3)])
        .split(area);
    let cols = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Percentage(60), Constraint::Percentage(40)])
        .split(rows[1]);
    let head = match &s.turn {
        Some(t) => format!(
            "{} · {} episode {} step {} tick {} · {:.1} s to choose",
            s.header,
            t.phase,
            t.episode,
            t.step,
            t.tick,
            left(t.until)
        ),
        None => format!("{} · waiting for the world", s.header),
    };
    f.render_widget(
        Paragraph::new(head).block(Block::default().borders(Borders::ALL).title(" human player ")),
        rows[0],
    );
    let view: Vec<Line> = match &s.turn {
        Some(t) => t.view.iter().map(|l| Line::raw(l.clone())).collect(),
        None => vec![Line::raw("(your next view comes with the next tick)")],
    };
    f.render_widget(
        Paragraph::new(view).block(Block::default().borders(Borders::ALL).title(" what you are shown ")),
        cols[0],
    );
    let mut side: Vec<Line> = Vec::new();
    if let Some(t) = &s.turn {
        side.push(Line::from(vec![Span::raw("you feel: "), emotion_span(t.felt)]));
        side.push(Line::from(vec![
            Span::raw("you show: "),
            emotion_span(s.shown(t.felt)),
            Span::raw(match s.face {
                Face::AsFelt => " (as felt)",
                Face::Show(_) => " (chosen)",
            }),
        ]));
        side.push(Line::raw(format!("last reward: {:+.2}", t.reward)));
        side.push(Line::raw(""));
        let bold = Style::default().add_modifier(Modifier::BOLD);
        for (i, (_, name)) in t.acts.iter().enumerate().take(9) {
            side.push(Line::from(Span::styled(format!("{}  {name}", i + 1), bold)));
        }
        side.push(Line::from(Span::styled("0  Stay", bold)));
    }
    side.push(Line::raw(""));
    side.push(Line::raw(format!("this episode: {:+.1}", s.episode_reward)));
    for (e, r) in s.episodes.iter().rev() {
        side.push(Line::raw(format!("episode {e}: {r:+.1}")));
    }
    side.push(Line::raw(format!("answered {} · stayed {}", s.answered, s.stayed)));
    f.render_widget(Paragraph::new(side).block(Block::default().borders(Borders::ALL).title(" you ")), cols[1]);
    f.render_widget(
        Paragraph::new(s.status.clone()).wrap(Wrap { trim: true }).block(Block::default().borders(Borders::ALL)),
        rows[2],
    );
}

/// A JSON value as indented `key: value` lines.
pub fn json_lines(v: &serde_json::Value) -> Vec<String> {
    fn walk(v: &serde_json::Value, indent: usize, key: Option<&str>, out: &mut Vec<String>) {
        let pad = "  ".repeat(indent);
        let label = key.map_or(String::new(), |k| format!("{k}: "));
        match v {
            serde_json::Value::Object(m) if !m.is_empty() => {
                if key.is_some() {
                    out.push(format!("{pad}{label}"));
                }
                let deeper = if key.is_some() { indent + 1 } else { indent };
                for (k, x) in m {
                    walk(x, deeper, Some(k), out);
                }
            }
            serde_json::Value::Array(a) if a.iter().any(|x| x.is_object() || x.is_array()) => {
                out.push(format!("{pad}{label}"));
                for x in a {
                    walk(x, indent + 1, Some("-"), out);
                }
            }
            other => out.push(format!("{pad}{label}{other}")),
        }
    }
    let mut out = Vec::new();
    walk(v, 0, None, &mut out);
    out
}

/// How long until `until`, at least zero.
pub fn remaining(until: Instant) -> Duration {
    until.saturating_duration_since(Instant::now())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn turn(tick: u64, episode: u32) -> Turn {
        Turn {
            tick,
            episode,
            step: 0,
            phase: "Task".into(),
            reward: 1.0,
            view: vec!["pos: [1, 2]".into()],
            acts: vec![(Act::STAY, "Stay".into()), (Act(1), "Up".into())],
            felt: Emotion::Neutral,
            until: Instant::now() + Duration::from_secs(1),
        }
    }

    #[test]
    fn an_act_key_answers_the_tick_with_the_face_chosen() {
        let mut s = Screen::default();
        assert_eq!(s.key(Some('1'), false), Input::Nothing, "nothing to answer yet");
        s.turn(turn(7, 0));
        assert_eq!(s.key(Some('2'), false), Input::Choose { tick: 7, act: Act(1), shown: Emotion::Neutral });
        assert_eq!(s.key(Some('1'), false), Input::Nothing, "one answer a tick");
        s.turn(turn(8, 0));
        s.key(Some('d'), false);
        assert_eq!(s.key(Some('1'), false), Input::Choose { tick: 8, act: Act::STAY, shown: Emotion::Negative });
        s.turn(turn(9, 0));
        s.key(Some('f'), false);
        assert_eq!(s.key(Some('1'), false), Input::Choose { tick: 9, act: Act::STAY, shown: Emotion::Neutral });
        s.turn(turn(10, 0));
        assert_eq!(s.key(Some('0'), false), Input::Choose { tick: 10, act: Act::STAY, shown: Emotion::Neutral });
    }

    #[test]
    fn unknown_keys_and_acts_say_what_the_keys_are() {
        let mut s = Screen::default();
        s.turn(turn(1, 0));
        assert_eq!(s.key(Some('z'), false), Input::Nothing);
        assert!(s.status.contains("key 'z' does nothing") && s.status.contains("q: leave"), "{}", s.status);
        assert_eq!(s.key(Some('5'), false), Input::Nothing);
        assert!(s.status.contains("no act 5 here: 1-2"), "{}", s.status);
        assert_eq!(s.key(Some('q'), false), Input::Quit);
        assert_eq!(s.key(Some('c'), true), Input::Quit);
    }

    #[test]
    fn rewards_add_up_by_episode_and_a_missed_tick_is_a_stay() {
        let mut s = Screen::default();
        s.turn(turn(1, 0));
        s.turn(turn(2, 0));
        assert_eq!(s.episode_reward, 2.0);
        s.episode_over(0, -1.0);
        assert_eq!(s.episodes, vec![(0, 1.0)]);
        s.turn(turn(3, 1));
        assert_eq!(s.episode_reward, 1.0);
        s.timed_out(3);
        assert!(s.turn.is_none() && s.stayed == 1, "{s:?}");
    }

    #[test]
    fn a_view_reads_as_lines() {
        let v = serde_json::json!({"pos": [1, 2], "others": [{"slot": 0, "expression": "Negative"}], "hurt": false});
        let lines = json_lines(&v);
        assert!(lines.contains(&"pos: [1,2]".to_string()), "{lines:?}");
        assert!(lines.iter().any(|l| l.contains("expression: \"Negative\"")), "{lines:?}");
    }
}
