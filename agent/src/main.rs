//! `agent`: one agent process (thin main over `agent::run`).

use agent::{AgentConfig, Exit};
use clap::{Parser, Subcommand};
use protocol::brain_config::SnnConfig;
use protocol::manifest::DEFAULT_WORLD;
use protocol::net::NetArgs;
use protocol::rl_config::DqnConfig;
use protocol::{AgentId, AgentSpec, SlotName, WorldId};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Join a world as one agent with its own brain.
///
/// Without a KIND the agent becomes whatever the world's manifest puts in
/// its slot. Start it before or after the env-server: it waits.
#[derive(Debug, Parser)]
#[command(name = "agent", version, after_help = EXAMPLES)]
struct Cli {
    /// The world to join (its key space is empathy/<WORLD>/**)
    #[arg(long, default_value = DEFAULT_WORLD)]
    world: WorldId,
    /// The slot to take (e.g. helper); without it, the first free slot the
    /// kind can play
    #[arg(long)]
    slot: Option<SlotName>,
    /// This agent's id, from which its RNG seed is derived [default: the
    /// slot name]
    #[arg(long)]
    id: Option<AgentId>,
    /// Take the slot even if another live agent holds it
    #[arg(long)]
    replace: bool,
    /// Seconds to wait for an env-server, at the start and after losing it
    #[arg(long, default_value_t = 60.0, value_name = "SECS")]
    wait: f64,
    /// Start from a trained brain saved by --save-brain (spiking kinds; the
    /// kind and its parameters must match what it was trained as)
    #[arg(long, value_name = "FILE")]
    load_brain: Option<PathBuf>,
    /// Save what the brain learned to this file when the run ends
    #[arg(long, value_name = "FILE")]
    save_brain: Option<PathBuf>,
    #[command(flatten)]
    net: NetArgs,
    #[command(subcommand)]
    kind: Option<Kind>,
}

const EXAMPLES: &str = "Examples:
  agent --slot helper                      # the manifest's kind for slot helper
  agent --slot helper scripted-helper      # override the kind
  agent --world demo --id rnd-1 random     # first free slot random can play";

/// The agent kinds.
#[derive(Debug, Subcommand)]
enum Kind {
    /// Uniformly random acts; shows what it feels (any role)
    Random,
    /// Walks straight to its goal T and never helps (helper)
    Greedy,
    /// Goes to H whenever it sees distress, then to T: the altruism upper
    /// bound (helper)
    ScriptedHelper,
    /// Honest random walker: shows distress exactly while trapped, stays put
    /// once rescued (wanderer)
    Wanderer,
    /// The spiking brain with emotional empathy: learns from its own hurt to
    /// feel another's, and from the dopamine of relief to help (helper,
    /// player)
    Empathic {
        /// Empathy level F: the share of E− neurons left uninhibited, in
        /// [0, 1] (steps of 0.05)
        #[arg(long)]
        empathy: f32,
        /// Guard against feigned distress: E− then needs the other's
        /// perceived situation to agree with its expression (the world must
        /// let agents perceive situations: rescue.perceive_situation; not in
        /// snowdrift, which has no situations)
        #[arg(long)]
        defence: bool,
        /// Set a brain parameter, e.g. --set decision.learning_rate=2e-3
        /// (repeatable; `agent params` lists them all)
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// The same spiking brain without empathy (helper, player)
    Baseline {
        /// Set a brain parameter, e.g. --set decision.noise=0.1 (repeatable)
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// A liar: when not in distress it shows distress with probability P
    /// each step. As a wanderer it keeps wandering into danger after being
    /// rescued; as a snowdrift player it walks at random and never clears
    /// (wanderer, player)
    Deceptive {
        /// P: the probability of feigning distress per safe step, in [0, 1]
        #[arg(long)]
        deception: f32,
    },
    /// Clears the drift it stands on, else walks to the nearest one in view:
    /// the cooperative bound of snowdrift (player)
    Clearer,
    /// A deep Q-learner of its own reward (player)
    Dqn {
        /// Set a learner parameter, e.g. --set learning_rate=5e-4
        /// (repeatable; `agent rl-params` lists them all)
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Empathic deep Q-learning (Bussmann et al. 2019): its target mixes its
    /// own next-state value with the values seen from the others' positions
    /// (player; the world must show positions: snowdrift.window = 0 or
    /// snowdrift.share_positions)
    EmpathicDqn {
        /// β: the weight of its own value in the target, in [0, 1]
        #[arg(long, default_value_t = protocol::rl_config::DEFAULT_SELFISHNESS)]
        selfishness: f32,
        /// Set a learner parameter (repeatable)
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// A deep Q-learner of its reward shaped by inequity aversion over
    /// smoothed rewards (Hughes et al. 2018) (player; the world must share
    /// rewards: snowdrift.share_rewards)
    InequityAversion {
        /// α: aversion to earning less than the others
        #[arg(long, default_value_t = protocol::rl_config::DEFAULT_ALPHA)]
        alpha: f32,
        /// β: aversion to earning more than the others
        #[arg(long, default_value_t = protocol::rl_config::DEFAULT_BETA)]
        beta: f32,
        /// γλ: the decay of the smoothed rewards per step, in [0, 1)
        #[arg(long, default_value_t = protocol::rl_config::DEFAULT_SMOOTHING)]
        smoothing: f32,
        /// Set a learner parameter (repeatable)
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// A deep Q-learner of the group's mean reward (Peysakhovich & Lerer
    /// 2018) (player; the world must share rewards: snowdrift.share_rewards)
    Prosocial {
        /// Set a learner parameter (repeatable)
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
    },
    /// Print every spiking-brain parameter with its default, its tag
    /// ([paper], [lab], [ours]) and the reason, then exit
    Params,
    /// Print every parameter of the RL kinds with its default, its source
    /// and the reason, then exit
    RlParams,
}

fn dqn_config(set: &[String]) -> Result<DqnConfig, String> {
    let mut cfg = DqnConfig::default();
    for s in set {
        let (name, value) =
            s.split_once('=').ok_or_else(|| format!("--set {s}: expected NAME=VALUE, e.g. learning_rate=5e-4"))?;
        cfg.set(name.trim(), value.trim()).map_err(|e| format!("--set {s}: {e}"))?;
    }
    Ok(cfg)
}

fn snn_config(set: &[String]) -> Result<SnnConfig, String> {
    let mut cfg = SnnConfig::default();
    for s in set {
        let (name, value) =
            s.split_once('=').ok_or_else(|| format!("--set {s}: expected NAME=VALUE, e.g. decision.noise=0.1"))?;
        cfg.set(name.trim(), value.trim()).map_err(|e| format!("--set {s}: {e}"))?;
    }
    Ok(cfg)
}

impl Kind {
    fn spec(self) -> Result<AgentSpec, String> {
        Ok(match self {
            Kind::Random => AgentSpec::Random,
            Kind::Greedy => AgentSpec::Greedy,
            Kind::ScriptedHelper => AgentSpec::ScriptedHelper,
            Kind::Wanderer => AgentSpec::Wanderer,
            Kind::Empathic { empathy, defence, set } => {
                AgentSpec::Empathic { empathy, defence, snn: snn_config(&set)? }
            }
            Kind::Deceptive { deception } => AgentSpec::Deceptive { deception },
            Kind::Clearer => AgentSpec::Clearer,
            Kind::Baseline { set } => AgentSpec::Baseline { snn: snn_config(&set)? },
            Kind::Dqn { set } => AgentSpec::Dqn { dqn: dqn_config(&set)? },
            Kind::EmpathicDqn { selfishness, set } => AgentSpec::EmpathicDqn { selfishness, dqn: dqn_config(&set)? },
            Kind::InequityAversion { alpha, beta, smoothing, set } => {
                AgentSpec::InequityAversion { alpha, beta, smoothing, dqn: dqn_config(&set)? }
            }
            Kind::Prosocial { set } => AgentSpec::Prosocial { dqn: dqn_config(&set)? },
            Kind::Params | Kind::RlParams => return Err("params is not a kind".to_string()),
        })
    }
}

fn config(cli: Cli) -> Result<AgentConfig, String> {
    let agent = match (cli.id, &cli.slot) {
        (Some(id), _) => id,
        (None, Some(slot)) => AgentId::new(slot.as_str()).map_err(|e| e.to_string())?,
        (None, None) => return Err("give --slot or --id: an agent needs an id".to_string()),
    };
    if !(cli.wait.is_finite() && cli.wait > 0.0 && cli.wait <= 86_400.0) {
        return Err(format!("--wait {}: must be a number of seconds in (0, 86400]", cli.wait));
    }
    if let Some(p) = cli.load_brain.as_ref().filter(|p| !p.is_file()) {
        return Err(format!("--load-brain {}: no such file", p.display()));
    }
    let spec = cli.kind.map(Kind::spec).transpose()?;
    if let Some(s) = &spec {
        s.validate().map_err(|e| format!("{}: {e}", s.kind()))?;
        if (cli.save_brain.is_some() || cli.load_brain.is_some()) && !s.saves_brain() {
            return Err(format!(
                "--save-brain / --load-brain: kind {} cannot save or load a brain (only empathic and baseline can)",
                s.kind()
            ));
        }
    }
    let net = cli.net.resolve_client_side().map_err(|e| e.to_string())?;
    Ok(AgentConfig {
        world: cli.world,
        agent,
        slot: cli.slot,
        spec,
        replace: cli.replace,
        net,
        wait: Duration::from_secs_f64(cli.wait),
        load_brain: cli.load_brain,
        save_brain: cli.save_brain,
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if matches!(cli.kind, Some(Kind::Params)) {
        print!("{}", protocol::brain_config::params_markdown());
        return ExitCode::SUCCESS;
    }
    if matches!(cli.kind, Some(Kind::RlParams)) {
        print!("{}", protocol::rl_config::rl_params_markdown());
        return ExitCode::SUCCESS;
    }
    protocol::net::init_logging("warn");
    let cfg = match config(cli) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("agent: {e}");
            return ExitCode::from(2);
        }
    };
    let rt = match tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("agent: cannot start the runtime: {e}");
            return ExitCode::from(1);
        }
    };
    let agent = cfg.agent.clone();
    match rt.block_on(agent::run(cfg, protocol::net::shutdown_signal())) {
        Ok(Exit::SessionOver) => ExitCode::SUCCESS,
        Ok(Exit::Interrupted) => ExitCode::from(130),
        Ok(Exit::ServerLost) => ExitCode::from(3),
        Ok(Exit::Refused(_)) => ExitCode::from(4),
        Ok(Exit::Replaced) => ExitCode::from(6),
        Err(e) => {
            eprintln!("agent {agent}: {e:#}");
            ExitCode::from(1)
        }
    }
}
