//! The zenoh glue the three binaries share: the same connection flags
//! everywhere (after zenoh's own examples), validated into a [`NetConfig`],
//! and one place that turns it into a zenoh session.
//!
//! The embedded default is peer mode on loopback with multicast scouting and
//! gossip off: the env-server listens on one endpoint and everyone else
//! connects to it (a star). Peers do not forward for each other, which is why
//! the env-server republishes everything a recording needs.

use crate::endpoint::DEFAULT_ENDPOINT;
use std::path::PathBuf;

/// zenoh's role for this process.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Embedded: no router; connect straight to the env-server.
    Peer,
    /// Through a zenoh router named by `--connect` (`env-server router`,
    /// or zenoh's `zenohd`).
    Client,
    /// A zenoh router itself (`env-server router`): forwards between its
    /// clients and to the routers it connects to. Not a flag of the other
    /// commands.
    #[value(skip)]
    Router,
}

/// How long (µs) a router waits to forward a blocking message on a link
/// that takes nothing before it closes that link: 1 s, not zenoh's 5 s. A
/// router forwards a publisher's messages in turn, so one dead subscriber
/// link (a recorder whose network stopped) holds up everything through it
/// until the link is closed; at 5 s every agent misses three 2 s deadlines
/// and loses its slot (measured in tests/tests/it/routers.rs), at 1 s the
/// world waits about a second once and goes on. The deploy/ configs set the
/// same.
pub const ROUTER_BLOCK_CLOSE_US: u64 = 1_000_000;

/// Connection flags, the same in every binary.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct NetArgs {
    /// zenoh mode: `peer` (embedded, no router) or `client` (through a
    /// router named by --connect: `env-server router` or zenohd)
    /// [default: peer]
    #[arg(long, value_enum)]
    pub mode: Option<Mode>,
    /// Endpoint to connect to, `tcp/HOST:PORT` (repeatable). Agents and the
    /// recorder default to tcp/127.0.0.1:7460; the env-server connects to
    /// nothing unless told
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Endpoint to listen on, `tcp/HOST:PORT` (repeatable). The env-server
    /// defaults to its manifest's `network.endpoint`; others listen on nothing
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// A zenoh JSON5 configuration file, used as is except for the flags
    /// above (for TLS, access control or a multi-host router setup)
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
}

/// Validated connection settings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NetConfig {
    pub mode: Mode,
    pub connect: Vec<String>,
    pub listen: Vec<String>,
    pub file: Option<PathBuf>,
}

/// A connection flag refused.
#[derive(Debug, thiserror::Error)]
pub enum NetError {
    #[error("--{flag} {endpoint}: {source}")]
    BadEndpoint { flag: &'static str, endpoint: String, source: crate::endpoint::EndpointError },
    #[error("--{flag} {endpoint}: {source}")]
    NotZenoh { flag: &'static str, endpoint: String, source: zenoh::Error },
    #[error("--mode client needs --connect naming the zenoh router")]
    ClientWithoutRouter,
    #[error("--mode client listens on nothing (its router is reached with --connect): drop --listen")]
    ClientListens,
    #[error("--zenoh-config {path}: {reason}")]
    BadConfigFile { path: String, reason: String },
    #[error("{}: {reason}", ZENOH_SET_ENV)]
    BadZenohSet { reason: String },
    #[error("cannot open the zenoh session ({endpoints}): {source}")]
    Open { endpoints: String, source: zenoh::Error },
    #[error("the zenoh configuration ({endpoints}): {source}")]
    Config { endpoints: String, source: zenoh::Error },
}

impl NetArgs {
    /// Validates the flags. `default_connect` / `default_listen` apply when
    /// the flag is absent.
    pub fn resolve(&self, default_connect: &[String], default_listen: &[String]) -> Result<NetConfig, NetError> {
        let pick = |given: &Vec<String>, default: &[String]| {
            if given.is_empty() {
                default.to_vec()
            } else {
                given.clone()
            }
        };
        let mode = self.mode.unwrap_or(Mode::Peer);
        if mode == Mode::Client && !self.listen.is_empty() {
            return Err(NetError::ClientListens);
        }
        let connect = pick(&self.connect, default_connect);
        // A client listens on nothing: everyone reaches it through its router.
        let listen = if mode == Mode::Client { Vec::new() } else { pick(&self.listen, default_listen) };
        for (flag, eps) in [("connect", &connect), ("listen", &listen)] {
            for ep in eps {
                check_endpoint(flag, ep)?;
            }
        }
        if mode == Mode::Client && connect.is_empty() {
            return Err(NetError::ClientWithoutRouter);
        }
        if let Some(path) = &self.zenoh_config {
            if !path.is_file() {
                return Err(NetError::BadConfigFile {
                    path: path.display().to_string(),
                    reason: "no such file".to_string(),
                });
            }
        }
        Ok(NetConfig { mode, connect, listen, file: self.zenoh_config.clone() })
    }

    /// The settings of a process that connects to an env-server.
    pub fn resolve_client_side(&self) -> Result<NetConfig, NetError> {
        self.resolve(&[DEFAULT_ENDPOINT.to_string()], &[])
    }
}

/// Syntax, then whether the host resolves to an address at all (a name that
/// does not resolve can never be reached; refuse it before starting).
fn check_endpoint(flag: &'static str, ep: &str) -> Result<(), NetError> {
    let bad = |source| NetError::BadEndpoint { flag, endpoint: ep.to_string(), source };
    let parsed = crate::endpoint::TcpEndpoint::parse(ep).map_err(bad)?;
    if let Err(source) = ep.parse::<zenoh::config::EndPoint>() {
        return Err(NetError::NotZenoh { flag, endpoint: ep.to_string(), source });
    }
    parsed.resolve().map(drop).map_err(bad)
}

/// The environment variable that sets zenoh configuration paths in every
/// process that reads it: `path=json5;path=json5`, e.g.
/// `transport/unicast/lowlatency=true;transport/unicast/qos/enabled=false`.
/// For measuring zenoh's settings (docs/benchmarks.md), not for use.
pub const ZENOH_SET_ENV: &str = "EMPATHY_ZENOH_SET";

/// [`ZENOH_SET_ENV`]'s pairs.
fn zenoh_settings(set: &str) -> Result<Vec<(&str, &str)>, String> {
    set.split(';')
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .map(|p| p.split_once('=').map(|(k, v)| (k.trim(), v.trim())).ok_or_else(|| format!("`{p}` is not path=value")))
        .collect()
}

fn json_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", quoted.join(","))
}

impl NetConfig {
    /// The zenoh configuration for these settings.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, NetError> {
        let bad = |source: zenoh::Error| NetError::Config { endpoints: self.describe(), source };
        let mut c = match &self.file {
            Some(path) => zenoh::Config::from_file(path)
                .map_err(|e| NetError::BadConfigFile { path: path.display().to_string(), reason: e.to_string() })?,
            None => {
                let mut c = zenoh::Config::default();
                // Never let zenoh pick an interface or find other sessions
                // by itself: explicit loopback endpoints only.
                c.insert_json5("scouting/multicast/enabled", "false").map_err(bad)?;
                c.insert_json5("scouting/gossip/enabled", "false").map_err(bad)?;
                // Without this open() sometimes sleeps 500 ms.
                c.insert_json5("scouting/delay", "0").map_err(bad)?;
                // Reconnect within ~0.25 s of the other side coming back.
                c.insert_json5(
                    "connect/retry",
                    "{ period_init_ms: 100, period_max_ms: 500, period_increase_factor: 2 }",
                )
                .map_err(bad)?;
                c
            }
        };
        let mode = match self.mode {
            Mode::Peer => "\"peer\"",
            Mode::Client => "\"client\"",
            Mode::Router => "\"router\"",
        };
        c.insert_json5("mode", mode).map_err(bad)?;
        // Bigger messages are dropped by the transport, before our code.
        c.insert_json5("transport/link/rx/max_message_size", &crate::limits::MAX_MESSAGE_BYTES.to_string())
            .map_err(bad)?;
        // Endpoints from the flags; a configuration file keeps its own when
        // a flag names none.
        for (path, eps) in [("connect/endpoints", &self.connect), ("listen/endpoints", &self.listen)] {
            if self.file.is_none() || !eps.is_empty() {
                c.insert_json5(path, &json_list(eps)).map_err(bad)?;
            }
        }
        if self.mode == Mode::Router && self.file.is_none() {
            c.insert_json5(
                "transport/link/tx/queue/congestion_control/block/wait_before_close",
                &ROUTER_BLOCK_CLOSE_US.to_string(),
            )
            .map_err(bad)?;
        }
        if self.mode != Mode::Peer {
            // Keep retrying the router (a router: the routers it links to)
            // instead of failing at once, so the processes can start in any
            // order and come back after a router restarts.
            c.insert_json5("connect/timeout_ms", "-1").map_err(bad)?;
            c.insert_json5("connect/exit_on_failure", "false").map_err(bad)?;
        }
        // zenoh settings under measurement (docs/benchmarks.md): every
        // process of a world must carry the same, as child processes do.
        if let Ok(set) = std::env::var(ZENOH_SET_ENV) {
            for (path, value) in zenoh_settings(&set).map_err(|reason| NetError::BadZenohSet { reason })? {
                c.insert_json5(path, value).map_err(bad)?;
            }
        }
        Ok(c)
    }

    /// Opens the zenoh session.
    pub async fn open(&self) -> Result<zenoh::Session, NetError> {
        let config = self.zenoh_config()?;
        zenoh::open(config).await.map_err(|source| NetError::Open { endpoints: self.describe(), source })
    }

    /// The endpoints, for messages ("waiting for env-server at ...").
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if !self.connect.is_empty() {
            parts.push(format!("connect {}", self.connect.join(", ")));
        }
        if !self.listen.is_empty() {
            parts.push(format!("listen {}", self.listen.join(", ")));
        }
        if parts.is_empty() {
            "no endpoints".to_string()
        } else {
            parts.join("; ")
        }
    }
}

/// Resolves on Ctrl-C or SIGTERM: the shutdown future every binary passes
/// to its `run`.
pub async fn shutdown_signal() {
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending().await,
        }
    };
    tokio::select! {
        _ = tokio::signal::ctrl_c() => {}
        _ = term => {}
    }
}

/// A query every queryable on `key` gets, every answer delivered: zenoh's
/// default target (`BestMatching`) may send it to one queryable only (a
/// hostile one nearer than the env-server), and its default consolidation
/// keeps one reply per key (a forged Welcome could shadow the real one).
/// Each answer is then judged by its proof.
pub fn ask_all<'a>(
    session: &'a zenoh::Session,
    key: String,
) -> zenoh::session::SessionGetBuilder<'a, 'a, zenoh::handlers::DefaultHandler> {
    session.get(key).target(zenoh::query::QueryTarget::All).consolidation(zenoh::query::ConsolidationMode::None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_apply_when_flags_are_absent() {
        let cfg = NetArgs::default().resolve_client_side().expect("valid");
        assert_eq!(cfg.connect, vec![DEFAULT_ENDPOINT.to_string()]);
        assert!(cfg.listen.is_empty());
        assert_eq!(cfg.mode, Mode::Peer);
    }

    #[test]
    fn bad_endpoints_name_the_flag() {
        let args = NetArgs { connect: vec!["tcp/127.0.0.1".to_string()], ..Default::default() };
        let e = args.resolve_client_side().expect_err("no port");
        assert!(matches!(&e, NetError::BadEndpoint { flag: "connect", endpoint, .. } if endpoint == "tcp/127.0.0.1"));
        let args = NetArgs { listen: vec!["tcp/no-such-host.invalid:7000".to_string()], ..Default::default() };
        let e = args.resolve(&[], &[]).expect_err("unresolvable");
        assert!(matches!(e, NetError::BadEndpoint { flag: "listen", .. }), "{e}");
    }

    #[test]
    fn client_mode_needs_a_router() {
        let args = NetArgs { mode: Some(Mode::Client), ..Default::default() };
        assert!(matches!(args.resolve(&[], &[]), Err(NetError::ClientWithoutRouter)));
    }

    #[test]
    fn a_client_listens_on_nothing() {
        let ep = vec!["tcp/127.0.0.1:7447".to_string()];
        let args = NetArgs { mode: Some(Mode::Client), connect: ep.clone(), listen: ep.clone(), zenoh_config: None };
        assert!(matches!(args.resolve(&[], &[]), Err(NetError::ClientListens)));
        // The env-server's default listen (its manifest's endpoint) does not apply.
        let args = NetArgs { mode: Some(Mode::Client), connect: ep.clone(), ..Default::default() };
        assert!(args.resolve(&[], &ep).expect("valid").listen.is_empty());
    }

    #[test]
    fn a_config_file_keeps_its_endpoints_unless_a_flag_names_some() {
        let path = std::env::temp_dir().join(format!("net-config-{}.json5", std::process::id()));
        std::fs::write(&path, r#"{ mode: "router", listen: { endpoints: ["tcp/127.0.0.1:7999"] } }"#).expect("write");
        let args = NetArgs { zenoh_config: Some(path.clone()), ..Default::default() };
        let cfg = NetConfig { mode: Mode::Router, ..args.resolve(&[], &[]).expect("valid") };
        let z = cfg.zenoh_config().expect("config");
        assert!(z.get_json("listen/endpoints").expect("json").contains("7999"));
        assert_eq!(z.get_json("mode").expect("json"), "\"router\"");
        let args = NetArgs { listen: vec!["tcp/127.0.0.1:7998".to_string()], ..args };
        let z = args.resolve(&[], &[]).expect("valid").zenoh_config().expect("config");
        let _ = std::fs::remove_file(&path);
        let l = z.get_json("listen/endpoints").expect("json");
        assert!(l.contains("7998") && !l.contains("7999"), "{l}");
    }

    #[test]
    fn config_carries_the_endpoints() {
        let cfg = NetArgs::default().resolve_client_side().expect("valid");
        let z = cfg.zenoh_config().expect("config");
        let eps = z.get_json("connect/endpoints").expect("json");
        assert!(eps.contains("127.0.0.1:7460"), "{eps}");
        assert_eq!(z.get_json("scouting/multicast/enabled").expect("json"), "false");
    }

    #[test]
    fn zenoh_settings_under_measurement_read_as_pairs_and_refuse_the_rest() {
        let set = "transport/unicast/lowlatency=true; transport/unicast/qos/enabled = false;";
        assert_eq!(
            zenoh_settings(set).expect("pairs"),
            [("transport/unicast/lowlatency", "true"), ("transport/unicast/qos/enabled", "false")]
        );
        assert_eq!(zenoh_settings("").expect("none"), []);
        let e = zenoh_settings("transport/unicast/lowlatency").expect_err("no value");
        assert!(e.contains("path=value"), "{e}");
    }
}
