//! `agent human`: a person plays a slot from a terminal.
//!
//! The screen runs on a thread of its own ([`Terminal`]): it draws and reads
//! keys, and never touches zenoh. The agent's loop sees a [`Brain`] like
//! any other ([`Player`]): each observation goes to the screen, and `act`
//! waits for the person's choice up to the kind's `think` seconds, after
//! which the player stays and shows what it feels (the slot's deadline
//! leaves [`worlds::manifest_core::HUMAN_MARGIN_MS`] more for the answer to
//! arrive, so an idle person never makes the world wait past it, and is
//! never counted as missing). `q`, Ctrl-C, a closed terminal (its read
//! fails, or SIGHUP) make the agent leave (`Leave`), never hang.
//!
//! Waiting in `act` blocks one of the agent runtime's two worker threads
//! for at most `think`: the other one, and zenoh's own, go on.

pub mod screen;

use protocol::{Act, AgentSpec, Emotion, Observation, Welcome};
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};
use screen::{Input, Screen, Turn};
use std::io::IsTerminal;
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};
use worlds::mind::{Brain, Decision, Reader};
use worlds::part::PartKind;
use worlds::WorldDef;

/// Why a person cannot play here.
#[derive(Debug, thiserror::Error)]
pub enum HumanError {
    #[error("agent human plays at a terminal: run it in one (its standard input and output are not a terminal)")]
    NotATerminal,
    #[error("the terminal: {0}")]
    Terminal(std::io::Error),
}

/// What the agent tells the screen.
#[derive(Debug)]
enum ToScreen {
    Header(String),
    Turn(Turn),
    TimedOut(u64),
    EpisodeOver { episode: u32, reward: f32 },
}

/// What the screen tells the agent.
#[derive(Debug)]
enum FromScreen {
    Choice { tick: u64, act: Act, shown: Emotion },
    Quit,
}

/// The screen's thread, and the two ends to talk to it.
#[derive(Debug)]
pub struct Terminal {
    to: Sender<ToScreen>,
    from: Option<Receiver<FromScreen>>,
    thread: Option<std::thread::JoinHandle<()>>,
    /// Disconnected when the screen's thread has ended.
    ended: Receiver<()>,
}

/// How long the agent waits, when it leaves, for the screen to give the
/// terminal back [ours]. A terminal that has been closed can keep
/// crossterm's read of it busy for ever (seen: a killed tmux session left
/// the thread spinning inside `event::poll`); the agent then leaves
/// without it rather than hang.
const SCREEN_GRACE: Duration = Duration::from_secs(1);

impl Terminal {
    /// Takes over the terminal (its alternate screen); `leave` is notified
    /// when the person quits or the terminal closes.
    pub fn start(leave: Arc<tokio::sync::Notify>) -> Result<Terminal, HumanError> {
        if !(std::io::stdin().is_terminal() && std::io::stdout().is_terminal()) {
            return Err(HumanError::NotATerminal);
        }
        let term = terminal::Screen::take().map_err(HumanError::Terminal)?;
        let (to, inbox) = channel();
        let (outbox, from) = channel();
        let (alive, ended) = channel::<()>();
        let thread = std::thread::spawn(move || {
            screen_loop(term, inbox, outbox, leave);
            drop(alive);
        });
        Ok(Terminal { to, from: Some(from), thread: Some(thread), ended })
    }

    /// The brain for the Welcome's slot (once: the choices come back to
    /// one player).
    pub fn player(&mut self, welcome: &Welcome) -> Option<Player> {
        let def = worlds::lookup(&welcome.scenario).ok()?;
        let AgentSpec::Human { think } = welcome.spec else { return None };
        let _ = self.to.send(ToScreen::Header(format!(
            "world {} · slot {} ({}) · {}",
            welcome.world,
            welcome.slot,
            welcome.role,
            def.name()
        )));
        Some(Player {
            def,
            reader: def.reader(welcome.role.as_str()),
            think: Duration::from_secs_f32(think),
            to: self.to.clone(),
            from: self.from.take()?,
            last: (0.0, 0.0),
        })
    }
}

impl Drop for Terminal {
    fn drop(&mut self) {
        // Closing the channel ends the screen's loop, which gives the
        // terminal back.
        let (to, _) = channel();
        drop(std::mem::replace(&mut self.to, to));
        let Some(t) = self.thread.take() else { return };
        match self.ended.recv_timeout(SCREEN_GRACE) {
            Err(RecvTimeoutError::Timeout) => {
                // Left to the process's exit; the terminal is gone anyway.
                tracing::warn!(event = "screen_stuck", "the terminal did not answer; leaving without it");
                terminal::restore();
            }
            _ => {
                let _ = t.join();
            }
        }
    }
}

fn screen_loop(
    mut term: terminal::Screen,
    inbox: Receiver<ToScreen>,
    outbox: Sender<FromScreen>,
    leave: Arc<tokio::sync::Notify>,
) {
    let mut s = Screen::default();
    let quit = |s: &mut Screen| {
        s.status = "leaving the world…".to_string();
        let _ = outbox.send(FromScreen::Quit);
        leave.notify_one();
    };
    'run: loop {
        loop {
            match inbox.try_recv() {
                Ok(ToScreen::Header(h)) => s.header = h,
                Ok(ToScreen::Turn(t)) => s.turn(t),
                Ok(ToScreen::TimedOut(tick)) => s.timed_out(tick),
                Ok(ToScreen::EpisodeOver { episode, reward }) => s.episode_over(episode, reward),
                Err(std::sync::mpsc::TryRecvError::Empty) => break,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => break 'run,
            }
        }
        if term.draw(|f| screen::draw(f, &s)).is_err() {
            quit(&mut s);
            break;
        }
        // A read that fails is a terminal gone: the player leaves.
        match event::poll(Duration::from_millis(50)) {
            Ok(false) => {}
            Ok(true) => match event::read() {
                Ok(Event::Key(k)) if k.kind == KeyEventKind::Press => {
                    let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
                    let c = match k.code {
                        KeyCode::Char(c) => Some(c),
                        KeyCode::Esc => Some('q'),
                        _ => None,
                    };
                    match s.key(c, ctrl) {
                        Input::Choose { tick, act, shown } => {
                            let _ = outbox.send(FromScreen::Choice { tick, act, shown });
                        }
                        Input::Quit => quit(&mut s),
                        Input::Nothing => {}
                    }
                }
                Ok(_) => {}
                Err(_) => {
                    quit(&mut s);
                    break;
                }
            },
            Err(_) => {
                quit(&mut s);
                break;
            }
        }
    }
    // Given back as `term` drops (a closed terminal: left as it is).
    drop(term);
}

/// The person, as the agent's loop sees them.
pub struct Player {
    def: &'static dyn WorldDef,
    reader: Box<dyn Reader>,
    think: Duration,
    to: Sender<ToScreen>,
    from: Receiver<FromScreen>,
    /// The last answer's time in ms, and whether it was chosen (1) or the
    /// wait ran out (0): the reaction times a study of people needs.
    last: (f32, f32),
}

impl std::fmt::Debug for Player {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Player({:?})", self.think)
    }
}

impl Brain for Player {
    fn act(&mut self, obs: &Observation) -> Decision {
        if !self.reader.read(obs) {
            return Decision { act: Act::STAY, shown: Emotion::Neutral };
        }
        let felt = self.reader.glance().felt;
        let stay = Decision { act: Act::STAY, shown: felt };
        let acts = self
            .reader
            .acts()
            .iter()
            .map(|a| (*a, self.def.act_name(*a).map_or_else(|| format!("act {}", a.0), str::to_string)))
            .collect();
        let asked = Instant::now();
        let until = asked + self.think;
        let turn = Turn {
            tick: obs.tick,
            episode: obs.episode,
            step: obs.step,
            phase: format!("{:?}", obs.phase),
            reward: obs.reward,
            view: screen::json_lines(&self.def.json(PartKind::View, &obs.view)),
            acts,
            felt,
            until,
        };
        if self.to.send(ToScreen::Turn(turn)).is_err() {
            return stay;
        }
        loop {
            match self.from.recv_timeout(screen::remaining(until)) {
                Ok(FromScreen::Choice { tick, act, shown }) if tick == obs.tick => {
                    self.last = (asked.elapsed().as_secs_f32() * 1000.0, 1.0);
                    return Decision { act, shown };
                }
                // A choice for a tick gone by.
                Ok(FromScreen::Choice { .. }) => continue,
                Ok(FromScreen::Quit) | Err(RecvTimeoutError::Disconnected) => return stay,
                Err(RecvTimeoutError::Timeout) => {
                    let _ = self.to.send(ToScreen::TimedOut(obs.tick));
                    self.last = (self.think.as_secs_f32() * 1000.0, 0.0);
                    return stay;
                }
            }
        }
    }

    fn end_episode(&mut self, obs: &Observation) {
        let _ = self.to.send(ToScreen::EpisodeOver { episode: obs.episode, reward: obs.reward });
    }

    fn telemetry_names(&self) -> Vec<String> {
        vec!["answer_ms".to_string(), "chose".to_string()]
    }

    fn telemetry(&self, out: &mut Vec<f32>) {
        out.extend_from_slice(&[self.last.0, self.last.1]);
    }
}
