//! The echo side of the benchmarks' bare round trips (`env-server
//! bench-pong`): the one-to-one round trip of `bench` and `bench-scale`,
//! and each spoke of `bench-scale`'s bare star (`crate::star`); with the
//! keys both sides use and how the benchmark processes reach each other.

use protocol::net::NetArgs;
use runtime::error::{Error, Result};
use zenoh::qos::CongestionControl;

pub(crate) const PING: &str = "empathy-bench/ping";
pub(crate) const PONG: &str = "empathy-bench/pong";

/// The spoke key `index` answers on (`None`: the one-to-one round trip's).
pub(crate) fn spoke_key(base: &str, index: Option<usize>) -> String {
    index.map_or(base.to_string(), |i| format!("{base}/{i}"))
}

/// Peer mode, listening on `listen` (the pinger's, the hub's, the
/// env-server's side) or connecting to `connect` (the far side's).
pub(crate) fn net(listen: Option<&str>, connect: Option<&str>) -> Result<protocol::net::NetConfig> {
    let args = NetArgs {
        listen: listen.map(|s| vec![s.to_string()]).unwrap_or_default(),
        connect: connect.map(|s| vec![s.to_string()]).unwrap_or_default(),
        ..Default::default()
    };
    Ok(args.resolve(&[], &[])?)
}

/// A client of the zenoh router at `router`.
pub(crate) fn client_net(router: &str) -> Result<protocol::net::NetConfig> {
    let args =
        NetArgs { mode: Some(protocol::net::Mode::Client), connect: vec![router.to_string()], ..Default::default() };
    Ok(args.resolve(&[], &[])?)
}

/// The child side of the raw round trip: answer every ping inside zenoh's
/// subscriber callback, as zenoh's own `z_pong` does (and as our agents
/// do, `agent::answer`). Answering through the subscriber's channel
/// instead costs a thread wake more: 12-54 % more CPU per round trip in
/// three measured pairs (docs/benchmarks.md), which inflated the
/// ceiling's unit.
/// `index`: answer a bare star's spoke key (`crate::star`) instead of the
/// one-to-one round trip's.
pub async fn run(endpoint: &str, client: bool, index: Option<usize>) -> Result<()> {
    use zenoh::Wait;
    let net = if client { client_net(endpoint)? } else { net(None, Some(endpoint))? };
    let session = net.open().await?;
    let publisher = session
        .declare_publisher(spoke_key(PONG, index))
        .congestion_control(CongestionControl::Block)
        .express(std::env::var_os("BENCH_NO_EXPRESS").is_none())
        .await
        .map_err(Error::zenoh("the raw round trip"))?;
    // The end (the pinger's 0xff) or the first failed answer.
    let (done_tx, mut done) = tokio::sync::mpsc::channel::<std::result::Result<(), zenoh::Error>>(1);
    let _sub = session
        .declare_subscriber(spoke_key(PING, index))
        .callback(move |s| {
            let bytes = s.payload().to_bytes();
            if bytes.first() == Some(&0xff) {
                let _ = done_tx.try_send(Ok(()));
            } else if let Err(e) = publisher.put(bytes.into_owned()).wait() {
                let _ = done_tx.try_send(Err(e));
            }
        })
        .await
        .map_err(Error::zenoh("the raw round trip"))?;
    match done.recv().await {
        Some(Err(e)) => Err(Error::zenoh("the raw round trip")(e)),
        _ => Ok(()),
    }
}
