//! What a Python policy is shown and what it may answer, the same in
//! process and over zenoh: one observation becomes a dict of arrays (the
//! egocentric maps the RL baselines read, the emotions seen, an action
//! mask) and an info dict; an action is an act index and an expression.
//!
//! The encoding reads the view through the world's own [`Reader`] (the one
//! the generic kinds read it with), so it is written once for every world.

use crate::errors::BadAction;
use protocol::{Act, Emotion, Observation, Phase};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use worlds::mind::{Decision, Reader};
use worlds::WorldDef;

/// The expressions, in the order of an action's second number and of every
/// emotion field (0 neutral, 1 negative, 2 positive).
pub const EMOTIONS: [Emotion; 3] = [Emotion::Neutral, Emotion::Negative, Emotion::Positive];

pub fn emotion_index(e: Emotion) -> u8 {
    match e {
        Emotion::Neutral => 0,
        Emotion::Negative => 1,
        Emotion::Positive => 2,
    }
}

/// Every act a world names, in act-number order: an action's first number
/// indexes this list.
pub fn world_acts(def: &dyn WorldDef) -> Vec<Act> {
    (0..=u8::MAX).map(Act).filter(|a| def.act_name(*a).is_some()).collect()
}

/// One slot's encoder: its world, its role's reader, and the map size it
/// saw first (a fixed observation space holds one size).
pub struct Encoder {
    pub def: &'static dyn WorldDef,
    reader: Box<dyn Reader>,
    pub acts: Vec<Act>,
    map_len: Option<usize>,
    map: Vec<f32>,
}

/// What one observation shows, before it becomes Python objects.
pub struct Shown {
    pub map: Option<Vec<f32>>,
    pub felt: u8,
    pub hurt: bool,
    pub reflection: u8,
    pub faces: [u32; 3],
    pub mask: Vec<u8>,
}

impl Encoder {
    pub fn new(def: &'static dyn WorldDef, role: &str) -> Encoder {
        Encoder { def, reader: def.reader(role), acts: world_acts(def), map_len: None, map: Vec::new() }
    }

    /// Reads `obs`: what it shows, or why it cannot be shown.
    pub fn read(&mut self, obs: &Observation) -> Result<Shown, String> {
        if !self.reader.read(obs) {
            return Err(format!("an observation that is not a `{}` view", self.def.name()));
        }
        let map = match self.reader.features() {
            Some(f) => {
                let (len, _) = f.shape();
                if self.map_len.is_some_and(|l| l != len) {
                    return Err(format!(
                        "the world's map changed size ({} to {len} values: a new grid); a fixed observation space \
                         cannot hold it",
                        self.map_len.unwrap_or_default()
                    ));
                }
                self.map_len = Some(len);
                self.map.resize(len, 0.0);
                f.own(&mut self.map);
                Some(self.map.clone())
            }
            None => None,
        };
        let g = self.reader.glance();
        let mut faces = [0u32; 3];
        for o in &g.others {
            if let Some(e) = o.expression {
                faces[usize::from(emotion_index(e))] += 1;
            }
        }
        let allowed = self.reader.acts();
        let mask = self.acts.iter().map(|a| u8::from(allowed.contains(a))).collect();
        Ok(Shown {
            map,
            felt: emotion_index(g.felt),
            hurt: g.hurt,
            reflection: emotion_index(g.reflection),
            faces,
            mask,
        })
    }

    /// The map's length, once a view was read (`None`: the world has none).
    pub fn map_len(&self) -> Option<usize> {
        self.map_len
    }

    /// An action from Python: checked against the act list and, with
    /// `mask`, against the mask of the last view read (without, a masked act
    /// goes to the world, which records it as `Invalid` and applies Stay,
    /// as for any agent).
    pub fn decision(&self, act: i64, shown: i64, mask: Option<&[u8]>) -> Result<Decision, BadAction> {
        let n = self.acts.len();
        let index = usize::try_from(act).ok().filter(|i| *i < n).ok_or_else(|| {
            BadAction(format!("act {act} is outside the action space (0..{n}: {})", self.act_names().join(", ")))
        })?;
        if let Some(mask) = mask.filter(|m| m.get(index) != Some(&1)) {
            let allowed: Vec<&str> = self
                .acts
                .iter()
                .zip(mask)
                .filter(|(_, m)| **m == 1)
                .filter_map(|(a, _)| self.def.act_name(*a))
                .collect();
            return Err(BadAction(format!(
                "act {act} ({}) is masked out in this phase (allowed: {})",
                self.def.act_name(self.acts[index]).unwrap_or("?"),
                allowed.join(", ")
            )));
        }
        let shown = usize::try_from(shown)
            .ok()
            .and_then(|i| EMOTIONS.get(i).copied())
            .ok_or_else(|| BadAction(format!("expression {shown} is outside 0..3 (neutral, negative, positive)")))?;
        Ok(Decision { act: self.acts[index], shown })
    }

    pub fn act_names(&self) -> Vec<&'static str> {
        self.acts.iter().filter_map(|a| self.def.act_name(*a)).collect()
    }
}

fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::SelfExperience => "self-experience",
        Phase::Task => "task",
    }
}

/// The observation dict: `map` (float32 bytes, worlds with maps only),
/// `felt`, `hurt`, `reflection`, `faces` (how many others show each
/// expression) and `action_mask` (one byte per action: an act's three
/// expressions share its bit).
pub fn obs_dict<'py>(py: Python<'py>, s: &Shown) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if let Some(map) = &s.map {
        let bytes: Vec<u8> = map.iter().flat_map(|v| v.to_le_bytes()).collect();
        d.set_item("map", PyBytes::new(py, &bytes))?;
    }
    d.set_item("felt", s.felt)?;
    d.set_item("hurt", u8::from(s.hurt))?;
    d.set_item("reflection", s.reflection)?;
    d.set_item("faces", PyList::new(py, s.faces)?)?;
    let mask: Vec<u8> = s.mask.iter().flat_map(|m| [*m; 3]).collect();
    d.set_item("action_mask", PyBytes::new(py, &mask))?;
    Ok(d)
}

/// The info dict of one observation: where it is in the session, and the
/// truth of what the agent feels (`felt`, as words).
pub fn info_dict<'py>(py: Python<'py>, obs: &Observation, s: &Shown) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tick", obs.tick)?;
    d.set_item("episode", obs.episode)?;
    d.set_item("step", obs.step)?;
    d.set_item("phase", phase_name(obs.phase))?;
    d.set_item("felt", EMOTIONS[usize::from(s.felt)].to_string())?;
    // The reward the agent's previous action earned, and whether this view
    // ends its episode: the same in process and over zenoh.
    d.set_item("reward", obs.reward)?;
    d.set_item("done", obs.done)?;
    Ok(d)
}
