//! `_native.Env`: one in-process session (crate `local-engine`'s
//! [`Stepper`]) whose learner slots Python plays; every other slot is its
//! manifest's Rust brain. The PettingZoo semantics (agents, resets,
//! terminations) are the Python layer's (`empathy_runtime/env.py`); this
//! is the engine's side: start, what the learners are shown, their acts,
//! advance.

use crate::encode::{info_dict, obs_dict, Encoder, Shown, EMOTIONS};
use crate::errors::{Failure, Usage};
use engine::Out;
use local_engine::{LocalError, Stepper};
use protocol::keys::Stream;
use protocol::{decode, ActSource, Applied, EpisodeEvent, Observation, SlotName, Truth};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use worlds::Manifest;

type Sink = Box<dyn FnMut(&Out)>;

/// The world's picture for `render`, and the last tick's truth.
type Drawn = (Box<dyn worlds::def::Scene>, Option<Truth>);

fn local(e: LocalError) -> PyErr {
    match e {
        LocalError::NoSuchSlot { .. } | LocalError::Exists(_) => Usage::new_err(e.to_string()),
        e => Failure::new_err(e.to_string()),
    }
}

/// One learner slot: its encoder and the mask of its last view.
struct Learner {
    slot: SlotName,
    encoder: Encoder,
    mask: Vec<u8>,
}

/// An in-process session with Python-played slots.
#[pyclass(unsendable, module = "empathy_runtime._native")]
pub struct Env {
    manifest: Manifest,
    learners: Vec<Learner>,
    stepper: Option<Stepper<Sink>>,
    /// Each slot's last applied action (from the engine's `shown` streams).
    applied: Rc<RefCell<Vec<Option<Applied>>>>,
    /// What `render` draws: the world's scene, fed by the episode and
    /// truth streams as `recorder watch` feeds it, and the last truth.
    scene: Rc<RefCell<Drawn>>,
    /// The recording of the next session (then `stem-2.mcap`, ...).
    recording: Option<PathBuf>,
    sessions: u32,
    /// Whether the scene is fed (only for `render`: it costs a decode of
    /// every tick's truth).
    draws: bool,
}

impl std::fmt::Debug for Env {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Env")
            .field("world", &self.manifest.world.id)
            .field("stepper", &self.stepper)
            .finish_non_exhaustive()
    }
}

fn source_name(s: ActSource) -> &'static str {
    match s {
        ActSource::Agent => "agent",
        ActSource::Missed => "missed",
        ActSource::Vacant => "vacant",
        ActSource::Invalid => "invalid",
    }
}

impl Env {
    fn stepper(&mut self) -> PyResult<&mut Stepper<Sink>> {
        self.stepper.as_mut().ok_or_else(|| Usage::new_err("no session: call start() first"))
    }

    fn learner(&mut self, slot: &str) -> PyResult<&mut Learner> {
        // The names are gathered only for the error: this runs every step.
        match self.learners.iter().position(|l| l.slot.as_str() == slot) {
            Some(i) => Ok(&mut self.learners[i]),
            None => {
                let names: Vec<&str> = self.learners.iter().map(|l| l.slot.as_str()).collect();
                Err(Usage::new_err(format!("`{slot}` is not a learner slot (learners: {})", names.join(", "))))
            }
        }
    }

    fn recording_path(&self) -> Option<PathBuf> {
        let base = self.recording.as_ref()?;
        if self.sessions <= 1 {
            return Some(base.clone());
        }
        let stem = base.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let ext = base.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
        Some(base.with_file_name(format!("{stem}-{}{ext}", self.sessions)))
    }
}

#[pymethods]
impl Env {
    /// Reads and checks the manifest (the CLI's file/field/reason errors)
    /// and the learner slots.
    #[new]
    #[pyo3(signature = (manifest, learners, recording=None, render=false))]
    fn new(manifest: PathBuf, learners: Vec<String>, recording: Option<PathBuf>, render: bool) -> PyResult<Self> {
        let m = Manifest::load(&manifest).map_err(|e| Usage::new_err(e.to_string()))?;
        let def = m.def();
        let mut ls = Vec::new();
        for name in learners {
            let Some(s) = m.slots.iter().find(|s| s.name.as_str() == name) else {
                let slots: Vec<&str> = m.slots.iter().map(|s| s.name.as_str()).collect();
                return Err(Usage::new_err(format!(
                    "{}: no slot `{name}` (its slots: {})",
                    manifest.display(),
                    slots.join(", ")
                )));
            };
            if ls.iter().any(|l: &Learner| l.slot == s.name) {
                return Err(Usage::new_err(format!("learner `{name}` is named twice")));
            }
            ls.push(Learner { slot: s.name.clone(), encoder: Encoder::new(def, s.role.as_str()), mask: Vec::new() });
        }
        Ok(Env {
            manifest: m,
            learners: ls,
            stepper: None,
            applied: Rc::new(RefCell::new(Vec::new())),
            scene: Rc::new(RefCell::new((def.scene(), None))),
            recording,
            sessions: 0,
            draws: render,
        })
    }

    /// The world's name.
    #[getter]
    fn world(&self) -> &'static str {
        self.manifest.def().name()
    }

    /// The manifest's root seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.manifest.world.seed
    }

    /// Every slot as (name, role, kind), in slot order.
    fn slots(&self) -> Vec<(String, String, String)> {
        self.manifest
            .slots
            .iter()
            .map(|s| (s.name.to_string(), s.role.to_string(), s.agent.kind().to_string()))
            .collect()
    }

    /// The names of the world's acts (an action's first number indexes them).
    fn act_names(&self) -> Vec<&'static str> {
        self.learners.first().map_or_else(Vec::new, |l| l.encoder.act_names())
    }

    /// The length of a learner's map (`None` before its first view, or in
    /// a world without maps).
    fn map_len(&self, slot: &str) -> Option<usize> {
        self.learners.iter().find(|l| l.slot.as_str() == slot).and_then(|l| l.encoder.map_len())
    }

    /// Starts a new session (ending a running one, whose recording closes
    /// as interrupted), with `seed` as the root seed if given.
    #[pyo3(signature = (seed=None))]
    fn start(&mut self, seed: Option<u64>) -> PyResult<()> {
        self.close()?;
        if let Some(s) = seed {
            self.manifest.world.seed = s;
        }
        self.sessions += 1;
        let applied = self.applied.clone();
        applied.borrow_mut().clear();
        applied.borrow_mut().resize(self.manifest.slots.len(), None);
        let scene = self.scene.clone();
        *scene.borrow_mut() = (self.manifest.def().scene(), None);
        let draws = self.draws;
        let sink: Sink = Box::new(move |o: &Out| match &o.stream {
            Stream::Shown(_) => {
                if let Ok(a) = decode::<Applied>(&o.bytes) {
                    let mut v = applied.borrow_mut();
                    if let Some(x) = v.get_mut(usize::from(a.slot)) {
                        *x = Some(a);
                    }
                }
            }
            Stream::Episode if draws => {
                if let Ok(EpisodeEvent::Start(s)) = decode::<EpisodeEvent>(&o.bytes) {
                    scene.borrow_mut().0.layout(s.phase, &s.layout);
                }
            }
            Stream::Truth if draws => {
                if let Ok(t) = decode::<Truth>(&o.bytes) {
                    let mut sc = scene.borrow_mut();
                    sc.0.truth(&t);
                    sc.1 = Some(t);
                }
            }
            _ => {}
        });
        let outside: Vec<SlotName> = self.learners.iter().map(|l| l.slot.clone()).collect();
        let path = self.recording_path();
        self.stepper = Some(Stepper::start_with(&self.manifest, &outside, path.as_deref(), sink).map_err(local)?);
        Ok(())
    }

    /// Whether the session goes on.
    fn running(&self) -> bool {
        self.stepper.as_ref().is_some_and(|s| s.running())
    }

    /// The session's tick.
    fn tick(&self) -> u64 {
        self.stepper.as_ref().map_or(0, |s| s.tick())
    }

    /// What the learners were shown at this tick, in order: a list of
    /// (slot, done, reward, obs, info); an episode's terminal observation
    /// comes before the next episode's first.
    fn pending<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let pending: Vec<(SlotName, Observation)> = self.stepper()?.pending().to_vec();
        let out = PyList::empty(py);
        for (slot, obs) in pending {
            let l = self.learner(slot.as_str())?;
            let shown: Shown = l.encoder.read(&obs).map_err(Failure::new_err)?;
            if !obs.done {
                l.mask.clone_from(&shown.mask);
            }
            let o = obs_dict(py, &shown)?;
            let i = info_dict(py, &obs, &shown)?;
            out.append((slot.as_str(), obs.done, obs.reward, o, i))?;
        }
        Ok(out)
    }

    /// A learner's action for this tick: an act index and an expression
    /// (0 neutral, 1 negative, 2 positive), checked against the space and
    /// the mask (`check_mask=False`: a masked act goes to the world, which
    /// records it as `Invalid` and applies Stay).
    #[pyo3(signature = (slot, act, shown, check_mask=true))]
    fn act(&mut self, slot: &str, act: i64, shown: i64, check_mask: bool) -> PyResult<()> {
        let l = self.learner(slot)?;
        let d = l.encoder.decision(act, shown, check_mask.then_some(&l.mask[..]))?;
        let name = l.slot.clone();
        self.stepper()?.act(&name, d).map_err(|e| crate::errors::ActionError::new_err(e.to_string()))
    }

    /// Ends the tick (every learner shown a live view must have acted).
    fn advance(&mut self) -> PyResult<()> {
        let waiting: Vec<String> = {
            let st = self.stepper()?;
            st.pending().iter().filter(|(_, o)| !o.done).map(|(s, _)| s.to_string()).collect()
        };
        self.stepper()?.advance().map_err(|e| match e {
            LocalError::NoAction(t) => crate::errors::ActionError::new_err(format!(
                "tick {t}: every learner shown a live view must act first (shown: {})",
                waiting.join(", ")
            )),
            e => local(e),
        })
    }

    /// Each slot's last applied action: a dict slot -> {act, shown, source}.
    fn applied<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let def = self.manifest.def();
        for (s, a) in self.manifest.slots.iter().zip(self.applied.borrow().iter()) {
            let Some(a) = a else { continue };
            let x = PyDict::new(py);
            x.set_item("act", def.act_name(a.act).unwrap_or("?"))?;
            x.set_item("shown", EMOTIONS[usize::from(crate::encode::emotion_index(a.shown))].to_string())?;
            x.set_item("source", source_name(a.source))?;
            d.set_item(s.name.as_str(), x)?;
        }
        Ok(d)
    }

    /// The world as text: its grid (marks in the world's letters, slots as
    /// their numbers), each arm's gauge, and each slot's felt emotion, last
    /// act, expression shown and its source.
    fn render(&self) -> PyResult<String> {
        if !self.draws {
            return Err(Usage::new_err("this env was made without render=True (render_mode='ansi')"));
        }
        let sc = self.scene.borrow();
        let p = sc.0.picture();
        let mut out = String::new();
        if let Some(t) = &sc.1 {
            out.push_str(&format!("tick {} · episode {} · {:?}\n", t.tick, t.episode, t.phase));
        }
        if let Some(size) = p.size {
            let mut rows = vec![vec!['.'; usize::from(size.w)]; usize::from(size.h)];
            for (c, ch) in &p.marks {
                if let Some(cell) = rows.get_mut(usize::from(c.y)).and_then(|r| r.get_mut(usize::from(c.x))) {
                    *cell = *ch;
                }
            }
            for (i, at) in p.at.iter().enumerate() {
                let Some(c) = at else { continue };
                let ch = char::from_digit((i % 36) as u32, 36).unwrap_or('?');
                if let Some(cell) = rows.get_mut(usize::from(c.y)).and_then(|r| r.get_mut(usize::from(c.x))) {
                    *cell = ch;
                }
            }
            for r in rows {
                out.extend(r);
                out.push('\n');
            }
        }
        for (slot, deg, strained) in &p.gauges {
            out.push_str(&format!("arm of slot {slot}: {deg}°{}\n", if *strained { " (strained)" } else { "" }));
        }
        let def = self.manifest.def();
        let felt: Vec<Option<protocol::Emotion>> = self
            .manifest
            .slots
            .iter()
            .enumerate()
            .map(|(i, _)| {
                sc.1.as_ref().and_then(|t| t.agents.iter().find(|a| usize::from(a.slot) == i)).map(|a| a.felt)
            })
            .collect();
        for (i, (s, a)) in self.manifest.slots.iter().zip(self.applied.borrow().iter()).enumerate() {
            let felt = felt.get(i).copied().flatten().map_or("-".to_string(), |e| e.to_string());
            let last = a.as_ref().map_or("-".to_string(), |a| {
                format!("{} showing {} ({})", def.act_name(a.act).unwrap_or("?"), a.shown, source_name(a.source))
            });
            out.push_str(&format!("{i} {} [{}]: feels {felt}; {last}\n", s.name, s.agent.kind()));
        }
        Ok(out)
    }

    /// The task episodes' measures so far, as JSON (`--results-json`'s).
    fn results_json(&self) -> String {
        let results = self.stepper.as_ref().map_or(&[][..], |s| s.results());
        self.manifest.def().measures_json(results).to_string()
    }

    /// Ends the session (a running one as interrupted) and closes its
    /// recording; returns the recording's path, if one was written.
    fn close(&mut self) -> PyResult<Option<PathBuf>> {
        let Some(mut st) = self.stepper.take() else { return Ok(None) };
        if st.running() {
            st.interrupt().map_err(local)?;
        }
        let (report, _) = st.finish().map_err(local)?;
        Ok(report.recording.map(|(p, _)| p))
    }
}
