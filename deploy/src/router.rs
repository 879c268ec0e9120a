//! `env-server router`: zenoh's own router, embedded — the zenoh crate every
//! binary here already carries, opened in router mode — for worlds spread
//! over several machines: one router per host or site, linked to each
//! other, every process of ours a client of its nearest one (see
//! `deploy/README.md`). Building the stand-alone `zenohd` takes about 9
//! minutes on a fresh machine; this one costs nothing more than the build.
//!
//! A router forwards between its clients and to the routers it links to,
//! so through routers everyone hears everyone; the env-server's tagged
//! publications and the agents' signed actions are what keep that safe.

use crate::error::{Error, Result};
use protocol::net::NetConfig;
use std::future::Future;

/// Runs a router until `shutdown` resolves.
pub async fn run(net: NetConfig, shutdown: impl Future<Output = ()>) -> Result<()> {
    let session = net.open().await?;
    let zid = session.zid();
    protocol::outln!("zenoh router {zid}: {}", net.describe());
    shutdown.await;
    session.close().await.map_err(Error::zenoh("close the router"))?;
    Ok(())
}
