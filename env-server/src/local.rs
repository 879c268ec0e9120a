//! The same session, in one process: the engine and one brain per slot,
//! driven exactly as the agent processes drive them over zenoh (each brain
//! sees its observations in order, answers with a signed action, carries
//! its telemetry) but without a transport. For development, quick looks at
//! learning, and the test that shows both paths give the same episodes.

use crate::engine::{Engine, Out, State};
use anyhow::{bail, Context, Result};
use brain::Brain;
use protocol::auth::{sign, Secret};
use protocol::keys::Stream;
use protocol::manifest::Manifest;
use protocol::{
    decode, encode, AgentBody, AgentId, EpisodeSummary, Join, JoinReply, Observation, SlotName, SOFTWARE_VERSION,
};

/// A slot and the brain that played it.
pub type SlotBrain = (SlotName, Box<dyn Brain>);

struct Member {
    agent: AgentId,
    secret: Secret,
    brain: Box<dyn Brain>,
}

/// Runs the manifest's whole session in-process; `sink` sees every message
/// the engine publishes, in order. Returns the task episodes' measures.
pub fn simulate(m: &Manifest, sink: impl FnMut(&Out)) -> Result<Vec<EpisodeSummary>> {
    simulate_with_brains(m, sink).map(|(results, _)| results)
}

/// [`simulate`], also handing back every slot's brain as it ended (to
/// checkpoint, or to probe what it learned).
pub fn simulate_with_brains(m: &Manifest, mut sink: impl FnMut(&Out)) -> Result<(Vec<EpisodeSummary>, Vec<SlotBrain>)> {
    let mut engine = Engine::new(m.clone(), 0);
    let world = m.world.id.clone();
    let mut buf = Vec::new();
    let mut members = Vec::new();
    for (i, slot) in m.slots.iter().enumerate() {
        let agent = AgentId::new(slot.name.as_str())?;
        let join = Join {
            agent: agent.clone(),
            slot: Some(slot.name.clone()),
            spec: None,
            replace: false,
            software: SOFTWARE_VERSION.to_string(),
        };
        let secret = Secret([i as u8 + 1; 32]);
        let (reply, _) = engine.join(join, secret.clone());
        let JoinReply::Welcome(w) = reply else { bail!("slot {} refused its agent", slot.name) };
        // A slot's load_brain is honoured as the launcher does (--load-brain).
        let brain = match &slot.load_brain {
            Some(path) => {
                let bytes = std::fs::read(path).with_context(|| format!("load_brain {}", path.display()))?;
                brain::restore(&w.spec, w.scenario, w.seed, &bytes)
                    .map_err(|e| anyhow::anyhow!("load_brain {}: {e}", path.display()))?
            }
            None => brain::build(&w.spec, w.scenario, w.seed),
        };
        let ready = AgentBody::Ready { telemetry: brain.telemetry_names() };
        engine.agent_msg(&agent, &encode(&sign(&secret, &world, &agent, ready, &mut buf)));
        members.push(Member { agent, secret, brain });
    }
    let mut outs = engine.start(0);
    let mut telemetry = Vec::new();
    while engine.state() == State::Running {
        for o in &outs {
            sink(o);
            let Stream::Obs(agent) = &o.stream else { continue };
            let obs: Observation = decode(&o.bytes)?;
            let Some(member) = members.iter_mut().find(|x| &x.agent == agent) else { continue };
            if obs.done {
                member.brain.end_episode(&obs);
                continue;
            }
            let d = member.brain.act(&obs);
            telemetry.clear();
            member.brain.telemetry(&mut telemetry);
            let body = AgentBody::Action(protocol::ActionBody {
                tick: obs.tick,
                act: d.act,
                shown: d.shown,
                telemetry: telemetry.clone(),
            });
            let msg = sign(&member.secret, &world, &member.agent, body, &mut buf);
            engine.agent_msg(&member.agent, &encode(&msg));
        }
        if !engine.tick_complete() {
            bail!("an in-process agent did not act at tick {}", engine.tick());
        }
        outs = engine.advance();
    }
    for o in &outs {
        sink(o);
    }
    let brains = m.slots.iter().zip(members).map(|(s, member)| (s.name.clone(), member.brain)).collect();
    Ok((engine.results().to_vec(), brains))
}
