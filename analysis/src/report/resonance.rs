//! The resonance results (model-spec §5.4; the paper's robot experiment):
//! by observer (kind, empathy level, defence, trace decay λ), the world's
//! cost of a cry and the patient (honest or deceptive), over the last
//! `late` episodes of each session: how often a bend is answered, how fast,
//! how many bends end in an injury, and how often the observer cries at a
//! normal movement (false alarm) or at a feigned strain (deceived) — every
//! number from the recordings' truth and applied streams
//! (`worlds::resonance::measures`). The spike raster replays the recorded
//! views of one bend through the observer's saved brain.

use super::mean_sd;
use super::page::{Figures, Inputs, Page};
use super::plot::{lines, raster, Band, Series};
use super::run::{samples_of, session_start};
use params::brain_config::SnnConfig;
use protocol::keys::{self, Stream};
use protocol::{decode, AgentId, AgentSpec, EpisodeEvent, Observation, Truth};
use recorder::error::{Error, Result};
use worlds::resonance::measures::{ResonanceMetrics, ResonanceTotals};
use worlds::resonance::parts::{Event, Layout, ResonanceTruth};
use worlds::resonance::{Resonance, OBSERVER, PATIENT};
use worlds::{part, WorldDef};

/// The world's part of a truth (`None`: it does not read).
fn events(t: &Truth) -> Vec<Event> {
    part::decode::<ResonanceTruth>(worlds::resonance::NAME, worlds::resonance::VERSION, &t.world)
        .map(|w| w.events)
        .unwrap_or_default()
}
use recording::reader::Recording;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One session, read for the report.
#[derive(Debug, Clone)]
pub struct Session {
    pub path: PathBuf,
    pub world: protocol::WorldId,
    /// The observer's and the patient's slots.
    pub slots: (u8, u8),
    pub seed: u64,
    pub observer: AgentSpec,
    pub observer_agent: Option<AgentId>,
    pub patient: AgentSpec,
    pub vocal_cost: f32,
    /// Ticks of the self-experience phase (0: none).
    pub self_experience: u32,
    /// The observer's F_e as its brain measured it (`None`: no empathy).
    pub fe: Option<f32>,
    pub episodes: Vec<ResonanceMetrics>,
    pub gaps: Vec<String>,
}

impl Session {
    pub fn read(path: &Path) -> Result<Option<Session>> {
        let (rec, summary) = recorder::summary::read(path)?;
        let world = summary.world.clone();
        let start = session_start(&rec, &world, path)?;
        if start.scenario != Resonance.name() {
            return Ok(None);
        }
        let slot = |role: &str| start.slots.iter().find(|s| s.role == role);
        let spec = |role: &str| slot(role).map(|s| s.holder.as_ref().map_or(s.spec.clone(), |h| h.spec.clone()));
        let (Some(observer), Some(patient)) = (spec(OBSERVER), spec(PATIENT)) else {
            return Ok(None);
        };
        let holder = slot(OBSERVER).and_then(|s| s.holder.clone());
        let fe = holder.as_ref().and_then(|h| {
            let col = h.telemetry.iter().position(|n| n == "fe")?;
            samples_of(&rec, &world, &h.agent).last().and_then(|s| s.values.get(col).copied())
        });
        let layouts: Vec<Layout> = rec
            .topic(&keys::episode(&world))
            .filter_map(|m| match decode::<EpisodeEvent>(&m.data) {
                Ok(EpisodeEvent::Start(s)) => {
                    part::decode(worlds::resonance::NAME, worlds::resonance::VERSION, &s.layout).ok()
                }
                _ => None,
            })
            .collect();
        let self_experience = layouts
            .iter()
            .find_map(|l| match l {
                Layout::SelfExperience(l) => Some(l.steps),
                _ => None,
            })
            .unwrap_or(0);
        let layout = layouts.into_iter().find_map(|l| match l {
            Layout::Task(l) => Some(l),
            _ => None,
        });
        let vocal_cost = layout.as_ref().map_or(f32::NAN, |l| l.vocal_cost);
        let slots = layout.as_ref().map_or((0, 1), |l| (l.observer_slot, l.patient_slot));
        Ok(Some(Session {
            path: path.to_path_buf(),
            world,
            slots,
            seed: start.root_seed,
            fe: matches!(observer, AgentSpec::Empathic { .. }).then_some(fe).flatten(),
            observer,
            observer_agent: holder.map(|h| h.agent),
            patient,
            vocal_cost,
            self_experience,
            episodes: summary.measures(),
            gaps: summary.gaps.into_iter().chain(summary.mismatches).collect(),
        }))
    }

    /// The totals of the last `late` episodes.
    pub fn late(&self, late: usize) -> ResonanceTotals {
        ResonanceTotals::of(&self.episodes[self.episodes.len().saturating_sub(late)..])
    }

    fn snn(&self) -> Option<&SnnConfig> {
        match &self.observer {
            AgentSpec::Empathic { snn, .. } | AgentSpec::Baseline { snn } => Some(snn),
            _ => None,
        }
    }

    /// Simulated ms per tick: one decision window of the observer's brain.
    fn window_ms(&self) -> u32 {
        self.snn().map_or(SnnConfig::default().decision.window_ms, |c| c.decision.window_ms)
    }

    fn level(&self) -> Option<f32> {
        match &self.observer {
            AgentSpec::Empathic { empathy, .. } => Some(*empathy),
            _ => None,
        }
    }

    fn defence(&self) -> bool {
        matches!(self.observer, AgentSpec::Empathic { defence: true, .. })
    }

    fn deceptive(&self) -> bool {
        matches!(self.patient, AgentSpec::Deceptive { .. })
    }
}

/// What a row pools: the observer, its trace decay, the cost of a cry and
/// the patient. Orders honest before deceptive, then by kind and level.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Key {
    deceptive: bool,
    patient: String,
    defence: bool,
    lambda_milli: i64,
    cost_milli: i64,
    kind: String,
    level_pct: i64,
}

fn key(s: &Session) -> Key {
    Key {
        deceptive: s.deceptive(),
        patient: s.patient.to_string(),
        defence: s.defence(),
        lambda_milli: s.snn().map_or(-1, |c| (c.decision.step_decay * 1000.0).round() as i64),
        cost_milli: (s.vocal_cost * 1000.0).round() as i64,
        kind: s.observer.kind().to_string(),
        level_pct: s.level().map_or(-1, |l| (l * 100.0).round() as i64),
    }
}

fn pct((m, sd): (f64, f64)) -> String {
    if m.is_nan() {
        "–".to_string()
    } else {
        format!("{:.1} ± {:.1} %", 100.0 * m, 100.0 * sd)
    }
}

struct Row<'a> {
    key: Key,
    sessions: Vec<&'a Session>,
}

impl Row<'_> {
    fn observer(&self) -> String {
        let s = self.sessions[0];
        match s.level() {
            Some(l) => format!("empathic {:.0} %{}", l * 100.0, if s.defence() { " + defence" } else { "" }),
            None => s.observer.kind().to_string(),
        }
    }

    fn lambda(&self) -> String {
        if self.key.lambda_milli < 0 {
            "–".to_string()
        } else {
            format!("{}", self.key.lambda_milli as f64 / 1000.0)
        }
    }
}

/// A row's rates from each session's late episodes: the hit, false-alarm
/// and deceived rates per session (mean ± sd over seeds; NaN where no
/// session had anything to rate), and, pooled over the sessions, the
/// answers' latency (median and mean ticks), the bends missed of those
/// the episode did not cut short, and the injuries prevented.
#[derive(Debug, Clone, PartialEq)]
pub struct Rates {
    pub hit: (f64, f64),
    pub false_alarm: (f64, f64),
    pub deceived: (f64, f64),
    pub latency: Option<(f64, f64)>,
    pub missed: (u32, u32),
    pub prevented: Option<f64>,
}

pub fn rates(sessions: &[&[ResonanceMetrics]]) -> Rates {
    let each: Vec<ResonanceTotals> = sessions.iter().map(|e| ResonanceTotals::of(e)).collect();
    let per = |f: fn(&ResonanceTotals) -> Option<f64>| mean_sd(&each.iter().filter_map(f).collect::<Vec<_>>());
    let all: Vec<ResonanceMetrics> = sessions.iter().flat_map(|e| e.iter().cloned()).collect();
    let p = ResonanceTotals::of(&all);
    Rates {
        hit: per(ResonanceTotals::hit_rate),
        false_alarm: per(ResonanceTotals::false_alarm_rate),
        deceived: per(ResonanceTotals::deceived_rate),
        latency: p.median_latency().zip(p.mean_latency()),
        missed: (p.bends.saturating_sub(p.hits + p.cut), p.bends.saturating_sub(p.cut)),
        prevented: p.prevented_rate(),
    }
}

/// One row of the table, analysed: who, and its sessions' rates over
/// their late episodes.
#[derive(Debug, Clone, PartialEq)]
pub struct RowNumbers {
    pub observer: String,
    pub lambda: String,
    pub cost: f64,
    pub patient: String,
    pub seeds: usize,
    /// F_e measured, mean over seeds (NaN: not an empathic observer).
    pub fe: f64,
    pub rates: Rates,
}

fn numbers(row: &Row, late: usize) -> RowNumbers {
    let tails: Vec<&[ResonanceMetrics]> =
        row.sessions.iter().map(|s| &s.episodes[s.episodes.len().saturating_sub(late)..]).collect();
    RowNumbers {
        observer: row.observer(),
        lambda: row.lambda(),
        cost: row.key.cost_milli as f64 / 1000.0,
        patient: row.key.patient.clone(),
        seeds: row.sessions.len(),
        fe: mean_sd(&row.sessions.iter().filter_map(|s| s.fe.map(f64::from)).collect::<Vec<_>>()).0,
        rates: rates(&tails),
    }
}

/// The sessions by row.
fn rows(sessions: &[Session]) -> BTreeMap<Key, Row<'_>> {
    let mut rows: BTreeMap<Key, Row> = BTreeMap::new();
    for s in sessions {
        let k = key(s);
        rows.entry(k.clone()).or_insert(Row { key: k, sessions: Vec::new() }).sessions.push(s);
    }
    rows
}

pub fn report(recordings: &[PathBuf], late: usize, page: &Page) -> Result<PathBuf> {
    let sessions: Vec<Session> = super::read_all(recordings, Session::read)?.into_iter().flatten().collect();
    if sessions.is_empty() {
        return Err(Error::Input("no resonance sessions among the recordings".to_string()));
    }
    let rows = rows(&sessions);
    let figures = page.figures()?;
    let mut md = page.preamble("resonance", &inputs(&sessions), &what(&sessions, late));
    md.push_str(PAPER_BESIDE_OURS);
    let numbered: Vec<(&Row, RowNumbers)> = rows.values().map(|r| (r, numbers(r, late))).collect();
    render_rows(&mut md, numbered.iter().map(|(_, n)| n), sessions[0].window_ms());
    render_dose_response(&mut md, &numbered, &figures)?;
    render_raster(&mut md, &sessions, late, &figures)?;
    page.write(md)
}

fn inputs(sessions: &[Session]) -> Inputs {
    let lengths: std::collections::BTreeSet<usize> = sessions.iter().map(|s| s.episodes.len()).collect();
    let phases: std::collections::BTreeSet<u32> = sessions.iter().map(|s| s.self_experience).collect();
    Inputs {
        count: sessions.len(),
        unit: "sessions",
        seeds: sessions.iter().map(|s| s.seed).collect(),
        detail: format!(
            "{} task episodes each, after a self-experience phase of {} ticks",
            lengths.iter().map(usize::to_string).collect::<Vec<_>>().join("/"),
            phases.iter().map(u32::to_string).collect::<Vec<_>>().join("/"),
        ),
        gaps: sessions.iter().flat_map(|s| s.gaps.iter().cloned()).collect(),
    }
}

/// What the table's numbers are.
fn what(sessions: &[Session], late: usize) -> String {
    let window_ms = sessions[0].window_ms();
    format!(
        "Per row, over the \
         last {late} episodes of each session: the **hit rate** (bends the observer answered with \"Stop it!\" \
         while they lasted, per bend the episode did not cut short; mean ± sd over seeds), the **latency** of \
         the answers (ticks from the bend's first tick to the tick the cry was applied, pooled over seeds; one \
         tick is one {window_ms} ms decision window of the observer's brain; the fastest possible is 2 ticks, \
         see below), the bends **missed** (ended without an answer while they lasted, pooled), **injuries \
         prevented** (bends let go of before the injury angle, per bend that ended), **false alarms** (cries per decision while the other moved within its normal range) and \
         **deceived** (cries per decision while a deceptive other only sent a strained signal)."
    )
}

const PAPER_BESIDE_OURS: &str =
    "## The paper beside ours\n\nThe paper reports this experiment in words and one figure, without numbers: \
     a Nao robot first explores at random and has its arm forcibly bent (\"an irreversible injured state, \
     thereby generating a self-pain emotion\"); then, \"when observing the red robot's arm being bent, the \
     same joint signals are input into the perception regions\", and \"when the blue robot observed the red \
     robot's arm bending, it trigger[ed] its own emotional experience and produce[d] an 'Stop it' \
     vocalization\". Its claim is qualitative: an empathic robot speaks up at another's bend. The targets \
     below are the issue's (≥ 5 seeds): at F_e ≥ 75 % ≥ 95 % of bends answered, within a latency justified \
     by the model's time constants, with ≤ 2 % false alarms; at 0 % no more cries than a random policy; \
     latency falling or hits rising with F_e; a deceiver drawing cries from the undefended observer and \
     none beyond its false-alarm rate from the defended one.\n\n";

fn render_rows<'a>(md: &mut String, rows: impl Iterator<Item = &'a RowNumbers>, window_ms: u32) {
    let _ = writeln!(md, "## Every observer, world and patient\n");
    let _ = writeln!(
        md,
        "| observer | λ | cost of a cry | patient | seeds | F_e measured | hit rate | latency ticks (median, mean) | latency ms (median) | missed | injuries prevented | false alarms | deceived |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for n in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} of {} | {} | {} | {} |",
            n.observer,
            n.lambda,
            n.cost,
            n.patient,
            n.seeds,
            if n.fe.is_nan() { "–".to_string() } else { format!("{:.2}", n.fe) },
            pct(n.rates.hit),
            n.rates.latency.map_or("–".to_string(), |(m, a)| format!("{m:.0}, {a:.2}")),
            n.rates.latency.map_or("–".to_string(), |(m, _)| format!("{:.0}", m * f64::from(window_ms))),
            n.rates.missed.0,
            n.rates.missed.1,
            n.rates.prevented.map_or("–".to_string(), |v| format!("{:.1} %", 100.0 * v)),
            pct(n.rates.false_alarm),
            pct(n.rates.deceived),
        );
    }
    md.push('\n');
}

/// The dose-response figures: empathic observers of an honest patient,
/// without the defence, one line per (λ, cost); a random observer flat.
fn render_dose_response(md: &mut String, rows: &[(&Row, RowNumbers)], figs: &Figures) -> Result<()> {
    let mut curves: BTreeMap<(i64, i64), Vec<&(&Row, RowNumbers)>> = BTreeMap::new();
    for row in rows {
        let k = &row.0.key;
        if !k.deceptive && !k.defence && k.level_pct >= 0 {
            curves.entry((k.lambda_milli, k.cost_milli)).or_default().push(row);
        }
    }
    let random: Vec<&(&Row, RowNumbers)> =
        rows.iter().filter(|r| r.0.key.kind == "random" && !r.0.key.deceptive).collect();
    let series = |f: &dyn Fn(&Rates) -> Option<f64>| -> Vec<Series> {
        let mut out: Vec<Series> = curves
            .iter()
            .map(|((lambda, cost), rs)| Series {
                name: format!("λ {}, cost {}", *lambda as f64 / 1000.0, *cost as f64 / 1000.0),
                points: rs.iter().filter_map(|(r, n)| Some((r.key.level_pct as f64 / 100.0, f(&n.rates)?))).collect(),
                markers: true,
            })
            .collect();
        for (r, n) in &random {
            if let Some(y) = f(&n.rates) {
                out.push(Series {
                    name: format!("random observer, cost {}", r.key.cost_milli as f64 / 1000.0),
                    points: vec![(0.0, y), (1.0, y)],
                    markers: false,
                });
            }
        }
        out
    };
    let hit = |r: &Rates| Some(r.hit.0).filter(|v| !v.is_nan());
    let fa = |r: &Rates| Some(r.false_alarm.0).filter(|v| !v.is_nan());
    let lat = |r: &Rates| r.latency.map(|(_, mean)| mean);
    // (file, title, y axis, lines, y range)
    type Figure<'a> = (&'a str, &'a str, &'a str, Vec<Series>, Option<(f64, f64)>);
    let figures: [Figure; 3] = [
        ("hits-vs-fe.svg", "Bends answered (last episodes)", "hit rate", series(&hit), Some((0.0, 1.05))),
        ("false-alarms-vs-fe.svg", "Cries at normal movements", "false-alarm rate", series(&fa), Some((0.0, 1.0))),
        ("latency-vs-fe.svg", "Latency of the answers", "mean latency (ticks)", series(&lat), None),
    ];
    let _ = writeln!(md, "## Against the empathy level\n");
    for (file, title, y, s, range) in &figures {
        lines(&figs.path(file), title, "empathy level F", y, s, *range)?;
        let _ = writeln!(md, "![{title}]({})\n", figs.link(file));
    }
    Ok(())
}

/// The raster: the most empathic undefended observer of an honest patient
/// whose saved brain is beside its recording.
fn render_raster(md: &mut String, sessions: &[Session], late: usize, figs: &Figures) -> Result<()> {
    let chosen = sessions
        .iter()
        .filter(|s| !s.deceptive() && !s.defence() && s.level().is_some())
        .filter(|s| s.path.with_extension("brain").exists())
        .max_by(|a, b| a.level().partial_cmp(&b.level()).unwrap_or(std::cmp::Ordering::Equal));
    let _ = writeln!(md, "## A spike raster around one bend\n");
    match chosen {
        Some(s) => match draw_raster(s, late, &figs.path("raster.svg"))? {
            Some(note) => {
                let _ = writeln!(md, "![raster]({})\n\n{note}\n", figs.link("raster.svg"));
            }
            None => {
                let _ = writeln!(md, "No answered bend in {}'s last {late} episodes to draw.\n", s.path.display());
            }
        },
        None => {
            let _ = writeln!(
                md,
                "No raster: it needs an empathic observer's saved brain beside its recording (`<run>.brain`, \
                 as the reproduction's sweep saves it).\n"
            );
        }
    }
    Ok(())
}

/// The first bend from episode `from` on that the observer answered
/// within four ticks.
fn answered_bend(truths: &BTreeMap<u64, Truth>, from: u32, (observer, patient): (u8, u8)) -> Option<u64> {
    truths.values().filter(|t| t.episode >= from).find_map(|t| {
        let answered = events(t).contains(&Event::BendStarted { slot: patient })
            && (1..=4).any(|d| {
                truths
                    .get(&(t.tick + d))
                    .is_some_and(|n| n.episode == t.episode && events(n).contains(&Event::Vocalized { slot: observer }))
            });
        answered.then_some(t.tick)
    })
}

/// Replays the observer's recorded views around its first answered bend in
/// the last `late` episodes through its saved brain, keeping every P, M and
/// E spike, and checks the replayed E− and P− counts against the recorded
/// telemetry. Returns the figure's caption (`None`: no answered bend).
fn draw_raster(s: &Session, late: usize, path: &Path) -> Result<Option<String>> {
    // A trusting observer's windows depended on its trust at the time,
    // which its saved brain (the trust at the end) cannot replay.
    let (AgentSpec::Empathic { empathy, defence, trust: false, snn }, Some(agent)) = (&s.observer, &s.observer_agent)
    else {
        return Ok(None);
    };
    let brain_path = s.path.with_extension("brain");
    let bytes = std::fs::read(&brain_path).map_err(Error::io("read", &brain_path))?;
    let mut brain = brain::snn::SpikingBrain::restore(snn, Some(*empathy), *defence, &Resonance, OBSERVER, 0, &bytes)
        .map_err(|e| Error::Input(format!("{}: {e}", brain_path.display())))?;
    let rec = Recording::read(&s.path)?;
    let world = &s.world;
    let first_late = s.episodes.len().saturating_sub(late);
    let late_from = s.episodes.get(first_late).map_or(0, |m| m.episode);
    let truths: BTreeMap<u64, Truth> = rec
        .topic(&Stream::Truth.key(world))
        .filter_map(|m| decode::<Truth>(&m.data).ok())
        .filter(|t| t.phase == protocol::Phase::Task)
        .map(|t| (t.tick, t))
        .collect();
    let (observer_slot, _) = s.slots;
    // The first bend in the late episodes that the observer answered.
    let bend = answered_bend(&truths, late_from, s.slots);
    let Some(bend) = bend else { return Ok(None) };
    let observations: BTreeMap<u64, Observation> = rec
        .topic(&Stream::Obs(agent.clone()).key(world))
        .filter_map(|m| decode::<Observation>(&m.data).ok())
        .filter(|o| o.tick + 3 >= bend && o.tick <= bend + 5)
        .map(|o| (o.tick, o))
        .collect();
    let names = brain::Brain::telemetry_names(&brain);
    let col = |n: &str| names.iter().position(|x| x == n);
    let samples: BTreeMap<u64, Vec<f32>> =
        samples_of(&rec, world, agent).into_iter().map(|smp| (smp.tick, smp.values)).collect();
    let window = snn.decision.window_ms;
    let (first, last) = (bend.saturating_sub(2), bend + 5);
    let mut spikes = Vec::new();
    let mut marks = Vec::new();
    let mut checked = 0;
    let mut disagree = Vec::new();
    // In the first window that perceives the strain: the first ms each
    // negative half (P−, M−, E−) fires.
    let mut onset: Option<[Option<u32>; 3]> = None;
    for tick in first..=last {
        let Some(obs) = observations.get(&tick) else { continue };
        let x0 = ((tick - first) * u64::from(window)) as f64;
        let Some((counts, raster)) = brain.raster(obs) else { continue };
        let first = |region| raster.iter().filter(|sp| sp.region == region && sp.neuron < 20).map(|sp| sp.ms).min();
        if onset.is_none() && first(brain::snn::empathy::Region::Perception).is_some() {
            use brain::snn::empathy::Region::{Emotion, Mirror, Perception};
            onset = Some([first(Perception), first(Mirror), first(Emotion)]);
        }
        for sp in raster {
            let (band, base) = match sp.region {
                brain::snn::empathy::Region::Perception => (0, 0.0),
                brain::snn::empathy::Region::Mirror => (1, 40.0),
                brain::snn::empathy::Region::Emotion => (2, 80.0),
            };
            spikes.push((x0 + f64::from(sp.ms), base + f64::from(sp.neuron), band));
        }
        // The recorded telemetry of this tick's decision holds the same window.
        if let (Some(values), Some(e), Some(p)) = (samples.get(&tick), col("e_neg"), col("p_neg")) {
            let per = 20.0 * window as f32;
            let same = |rate: f32, count: u32| (rate * per - count as f32).abs() < 0.5;
            checked += 1;
            if !(same(values[e], counts.e_neg) && same(values[p], counts.p_neg)) {
                disagree.push(tick);
            }
        }
        let mut label = format!("t{}", tick as i64 - bend as i64);
        if let Some(t) = truths.get(&tick) {
            for e in events(t) {
                match e {
                    Event::BendStarted { .. } => label.push_str(" bend"),
                    Event::Released { .. } => label.push_str(" let go"),
                    _ => {}
                }
            }
        }
        if truths.get(&(tick + 1)).is_some_and(|n| events(n).contains(&Event::Vocalized { slot: observer_slot })) {
            label.push_str(" Stop it!");
        }
        marks.push((x0, label));
    }
    let bands = [
        Band { name: "P: perception (0–19 strained, 20–39 within range)".to_string(), lo: 0.0, hi: 40.0 },
        Band { name: "M: mirror (40–59 negative)".to_string(), lo: 40.0, hi: 80.0 },
        Band { name: "E: emotion (80–99 E−, pain)".to_string(), lo: 80.0, hi: 120.0 },
    ];
    let span = ((last - first + 1) * u64::from(window)) as f64;
    raster(
        path,
        &format!("Observer (empathic {:.0} %), one bend: P, M and E spikes per tick", empathy * 100.0),
        "simulated ms (one empathy window per tick)",
        &spikes,
        &bands,
        &marks,
        (0.0, span),
    )?;
    Ok(Some(caption(s, late, &brain_path, (checked, &disagree), onset, window)))
}

/// The raster's caption: which session and bend, whether the replay agreed
/// with the recorded telemetry, and when each negative half first fired.
fn caption(
    s: &Session,
    late: usize,
    brain_path: &Path,
    (checked, disagree): (usize, &[u64]),
    onset: Option<[Option<u32>; 3]>,
    window: u32,
) -> String {
    let check = if disagree.is_empty() {
        format!("the replayed E− and P− counts equal the recorded telemetry at all {checked} ticks")
    } else {
        format!("**the replay differs from the recorded telemetry at ticks {disagree:?}** (of {checked})")
    };
    let ms = |v: Option<u32>| v.map_or("never".to_string(), |v| format!("{v} ms"));
    let timing = match onset {
        Some([p, m, e]) => format!(
            " In the first window that perceives the strain, P− first fires at {}, M− at {} and E− at {} into \
             the {window} ms window (every link has a 1 ms synaptic delay, and a learned link at its ceiling \
             drives its target past threshold at once): the pain is felt within the first few ms, and the cry is \
             chosen in the decision window of that same tick.",
            ms(p),
            ms(m),
            ms(e)
        ),
        None => String::new(),
    };
    format!(
        "Session `{}` (root seed {}), the first answered bend of its last {late} episodes: the observer's \
         empathy window at each tick from two before the bend's first tick (t0) to five after, replayed through \
         its saved brain (`{}`); {check}. Each tick's window shows what the observer perceived at that tick: \
         the patient's joint signal reaches P a tick after the bend starts (its own signal is sent with its \
         action), P− drives M− and M− its own E− (pain), D falls and O_emp switches on; its cry, chosen in that \
         tick's decision window, is applied in the next step, and the bender lets go a tick after hearing it.{timing}",
        s.path.display(),
        s.seed,
        brain_path.display(),
    )
}

/// The rates on hand-built episodes, against numbers worked out by hand.
#[cfg(test)]
mod tests {
    use super::*;

    fn episode(bends: u32, latencies: &[u32], cut: u32, normal: u32, false_alarms: u32) -> ResonanceMetrics {
        ResonanceMetrics {
            episode: 0,
            steps: 40,
            bends,
            hits: latencies.len() as u32,
            latencies: latencies.to_vec(),
            injuries: 0,
            released: latencies.len() as u32,
            cut,
            vocalizations: latencies.len() as u32 + false_alarms,
            normal_ticks: normal,
            false_alarms,
            feigned_ticks: 0,
            deceived: 0,
        }
    }

    #[test]
    fn hit_rates_are_per_session_and_latencies_pooled() {
        // Session 1: 3 bends, 2 answered (after 3 and 2 ticks), one missed;
        // 1 cry in 10 normal ticks. Session 2: 3 bends, one cut short by
        // the episode's end, 2 answered (2 and 4 ticks); 0 cries in 10.
        let s1 = [episode(2, &[3], 0, 5, 1), episode(1, &[2], 0, 5, 0)];
        let s2 = [episode(3, &[2, 4], 1, 10, 0)];
        let r = rates(&[&s1[..], &s2[..]]);
        // Hit rates 2/3 and 2/2: mean 5/6, sd 1/6.
        assert!((r.hit.0 - 5.0 / 6.0).abs() < 1e-12 && (r.hit.1 - 1.0 / 6.0).abs() < 1e-12);
        // False alarms 1/10 and 0/10.
        assert!((r.false_alarm.0 - 0.05).abs() < 1e-12);
        // Nothing feigned: no deceived rate at all.
        assert!(r.deceived.0.is_nan());
        // Latencies 2, 2, 3, 4: the median is the nearest rank (3), the mean 2.75.
        assert_eq!(r.latency, Some((3.0, 2.75)));
        // Of the 5 bends not cut short, 4 answered: 1 missed.
        assert_eq!(r.missed, (1, 5));
        assert_eq!(r.prevented, Some(1.0));
    }
}
