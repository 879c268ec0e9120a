//! Draws a [`WatchState`] with ratatui: a header (world, phase, episode,
//! tick, ticks/s, messages and drops), the board (what the world draws of
//! itself: a grid's marks and agents, or each arm's angle against its
//! limit), a table of slots (who holds each, its kind, what it feels against
//! what it shows — a liar is marked —, its act, F_e and a DA sparkline) and
//! the roster and episode events as they happen.

use super::state::{SlotView, WatchState};
use protocol::Emotion;
use ratatui::layout::{Constraint, Direction, Layout};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Borders, Paragraph, Row, Table};
use ratatui::Frame;

/// A text sparkline of the last `width` values, scaled to their range.
pub fn sparkline(values: impl Iterator<Item = f32> + Clone, width: usize) -> String {
    const BARS: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    let all: Vec<f32> = values.filter(|v| v.is_finite()).collect();
    let tail = &all[all.len().saturating_sub(width)..];
    let (lo, hi) = tail.iter().fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    tail.iter()
        .map(|&v| {
            let x = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
            BARS[((x * 7.0).round() as usize).min(7)]
        })
        .collect()
}

fn emotion(e: Option<Emotion>) -> Span<'static> {
    match e {
        Some(Emotion::Negative) => Span::styled("negative", Style::default().fg(Color::Red)),
        Some(Emotion::Positive) => Span::styled("positive", Style::default().fg(Color::Green)),
        Some(Emotion::Neutral) => Span::raw("neutral"),
        None => Span::raw("–"),
    }
}

/// The board's lines, from what the world draws of itself: a grid's cells
/// (its marks, and each slot by number where it stands), or a gauge per
/// slot (resonance's arms: the angle, 0–180° in 18 steps, the limit at 90°).
fn board_lines(s: &WatchState) -> Vec<Line<'static>> {
    let Some(p) = s.picture() else { return Vec::new() };
    if let Some(size) = p.size {
        let mut rows: Vec<Vec<(char, Style)>> =
            vec![vec![('·', Style::default()); usize::from(size.w)]; usize::from(size.h)];
        for (c, m) in &p.marks {
            if let Some(cell) = rows.get_mut(usize::from(c.y)).and_then(|r| r.get_mut(usize::from(c.x))) {
                *cell = (*m, Style::default().fg(Color::Yellow));
            }
        }
        for (i, at) in p.at.iter().enumerate() {
            let Some(c) = at else { continue };
            let digit = char::from_digit((i % 36) as u32, 36).unwrap_or('?');
            let hurt = s.slots.get(i).is_some_and(|v| v.hurt);
            let style = if hurt { Style::default().fg(Color::Red) } else { Style::default().fg(Color::Cyan) };
            if let Some(cell) = rows.get_mut(usize::from(c.y)).and_then(|r| r.get_mut(usize::from(c.x))) {
                *cell = (digit, style.add_modifier(Modifier::BOLD));
            }
        }
        return rows
            .into_iter()
            .map(|r| Line::from(r.into_iter().map(|(c, st)| Span::styled(format!("{c} "), st)).collect::<Vec<_>>()))
            .collect();
    }
    p.gauges
        .iter()
        .map(|&(slot, a, strained)| {
            let name = s.slots.get(usize::from(slot)).map_or(String::new(), |v| v.name.clone());
            let filled = (usize::try_from(a.clamp(0, 180)).unwrap_or(0) / 10).min(18);
            let bar: String = (0..18)
                .map(|i| {
                    if i < filled {
                        if i >= 9 {
                            '▓'
                        } else {
                            '█'
                        }
                    } else {
                        '·'
                    }
                })
                .collect();
            let style = if strained { Style::default().fg(Color::Red) } else { Style::default() };
            Line::from(vec![
                Span::raw(format!("{name:<9}")),
                Span::styled(bar, style),
                Span::raw(format!(" {a:>4}°{}", if strained { " bent" } else { "" })),
            ])
        })
        .collect()
}

fn slot_row(i: usize, v: &SlotView) -> Row<'static> {
    let shown = if v.lying() {
        Line::from(vec![emotion(v.shown), Span::styled(" ≠", Style::default().fg(Color::Magenta))])
    } else {
        Line::from(emotion(v.shown))
    };
    Row::new(vec![
        Line::from(format!("{i} {}", v.name)),
        Line::from(v.agent.clone().unwrap_or_else(|| "(vacant)".to_string())),
        Line::from(v.kind.clone().unwrap_or_default()),
        Line::from(emotion(v.felt)),
        shown,
        Line::from(v.act.clone().unwrap_or_default()),
        Line::from(v.fe.map_or(String::new(), |f| format!("{f:.2}"))),
        Line::from(sparkline(v.da.iter().copied(), 24)),
    ])
}

/// Draws the whole view; `mode` is the header's last words (live, or the
/// replay's speed and position).
pub fn draw(f: &mut Frame, s: &WatchState, mode: &str) {
    let rows = Layout::default()
        .direction(Direction::Vertical)
        .constraints([Constraint::Length(1), Constraint::Min(6), Constraint::Length(9)])
        .split(f.area());
    let rate = s.tick_rate().map_or("–".to_string(), |r| format!("{r:.0}"));
    let phase = s.phase.map_or("–".to_string(), |p| format!("{p:?}"));
    let header = format!(
        " world {} ({}) · {phase} · episode {} · tick {} · {rate} ticks/s · {} messages · {} dropped · {mode}",
        s.world.as_ref().map_or("?", |w| w.as_str()),
        s.scenario.as_deref().unwrap_or("?"),
        s.episode,
        s.tick,
        s.messages,
        s.dropped,
    );
    f.render_widget(Paragraph::new(header).style(Style::default().add_modifier(Modifier::REVERSED)), rows[0]);
    let board = board_lines(s);
    let board_w = board.iter().map(|l| l.width()).max().unwrap_or(20).clamp(20, 80) as u16 + 2;
    let body = Layout::default()
        .direction(Direction::Horizontal)
        .constraints([Constraint::Length(board_w), Constraint::Min(40)])
        .split(rows[1]);
    f.render_widget(Paragraph::new(board).block(Block::default().borders(Borders::ALL).title(" world ")), body[0]);
    let table = Table::new(
        s.slots.iter().enumerate().map(|(i, v)| slot_row(i, v)),
        [
            Constraint::Length(12),
            Constraint::Length(12),
            Constraint::Length(18),
            Constraint::Length(9),
            Constraint::Length(11),
            Constraint::Length(8),
            Constraint::Length(5),
            Constraint::Min(10),
        ],
    )
    .header(
        Row::new(["slot", "agent", "kind", "feels", "shows", "act", "F_e", "DA"])
            .style(Style::default().add_modifier(Modifier::BOLD)),
    )
    .block(Block::default().borders(Borders::ALL).title(" slots (≠: shows what it does not feel) "));
    f.render_widget(table, body[1]);
    let n = usize::from(rows[2].height.saturating_sub(2));
    let log: Vec<Line> = s.log.iter().skip(s.log.len().saturating_sub(n)).map(|l| Line::from(l.clone())).collect();
    f.render_widget(
        Paragraph::new(log).block(Block::default().borders(Borders::ALL).title(" events · q quits ")),
        rows[2],
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sparkline_spans_its_range() {
        assert_eq!(sparkline([0.0f32, 1.0, 0.5].into_iter(), 10), "▁█▅");
        assert_eq!(sparkline([3.0f32, 3.0].into_iter(), 10), "▅▅", "a flat line sits in the middle");
        assert_eq!(sparkline((0..100).map(|i| i as f32), 4).chars().count(), 4, "the last values only");
    }
}
