//! `env-server tunnel`: mutual TLS 1.3 around zenoh's TCP links between
//! hosts. zenoh 1.10.2's own TLS link drops links under our traffic
//! (it reads and writes one rustls stream from two tasks at once,
//! eclipse-zenoh/zenoh#2557), so the routers keep their `tcp/` links and a
//! pair of tunnel ends carries each link across the network:
//!
//! ```text
//! router B --tcp--> dial end (B's host) ==TLS==> accept end (A's host) --tcp--> router A
//! ```
//!
//! - The **accept** end listens for TLS, requires a client certificate from
//!   the authority (`--ca`), and forwards each authenticated connection to
//!   a plain TCP address on its own host (the router).
//! - The **dial** end listens for plain TCP on its own host (loopback) and
//!   carries each connection over TLS to an accept end, which it checks
//!   against the authority and the name it expects.
//!
//! zenoh's own authentication (user and password) and access control run
//! inside the tunnel unchanged. Each connection is its own task; the ends
//! hold no more than [`MAX_LINKS`] at once, give a handshake [`HANDSHAKE`]
//! before dropping it, and take at most [`HANDSHAKES_PER_PEER`] handshakes
//! from one address at a time, so neither idle nor unauthenticated
//! connections accumulate, nor can one host crowd out the others. When either direction of a connection ends, the
//! connection ends: a link half gone is no use to zenoh, whose leases
//! notice a dead peer and close their side, which frees ours.

use crate::error::{Error, Result};
use crate::tls::TlsFiles;
use rustls::pki_types::ServerName;
use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::Semaphore;

/// Connections an end carries at once; more are refused at once.
pub const MAX_LINKS: usize = 256;
/// How long a TLS handshake, or a connection to the far address, may take.
pub const HANDSHAKE: Duration = Duration::from_secs(10);
/// Handshakes one address may have under way at once: a host that opens
/// connections and never speaks cannot take every slot from the others.
pub const HANDSHAKES_PER_PEER: usize = 8;

/// Handshakes under way, by peer address.
#[derive(Debug, Default)]
struct Pending(std::sync::Mutex<std::collections::HashMap<std::net::IpAddr, usize>>);

impl Pending {
    /// A place for one more handshake from `ip`, if it has fewer than
    /// [`HANDSHAKES_PER_PEER`] under way; freed when dropped.
    fn enter(self: &Arc<Self>, ip: std::net::IpAddr) -> Option<PendingGuard> {
        let mut m = self.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let n = m.entry(ip).or_insert(0);
        if *n >= HANDSHAKES_PER_PEER {
            return None;
        }
        *n += 1;
        Some(PendingGuard { pending: self.clone(), ip })
    }
}

struct PendingGuard {
    pending: Arc<Pending>,
    ip: std::net::IpAddr,
}

impl Drop for PendingGuard {
    fn drop(&mut self) {
        let mut m = self.pending.0.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(n) = m.get_mut(&self.ip) {
            *n -= 1;
            if *n == 0 {
                m.remove(&self.ip);
            }
        }
    }
}

/// Which end, and where it sends what it accepts.
#[derive(Debug, Clone)]
pub enum Side {
    /// Accept TLS, forward plain TCP to `forward` (`HOST:PORT`).
    Accept { forward: String },
    /// Accept plain TCP, carry it over TLS to `to` (`HOST:PORT`), whose
    /// certificate must be issued to `server_name`.
    Dial { to: String, server_name: ServerName<'static> },
}

#[derive(Debug, Clone)]
pub struct TunnelConfig {
    /// Where this end listens, `HOST:PORT`.
    pub listen: String,
    pub side: Side,
    pub tls: TlsFiles,
}

/// The server name a dial end checks when none is given: the host part of
/// `to` (a DNS name or an IP address, as the certificate was issued).
pub fn default_server_name(to: &str) -> Result<ServerName<'static>> {
    let host = match to.rsplit_once(':') {
        Some((h, _)) => h.trim_start_matches('[').trim_end_matches(']'),
        None => return Err(Error::usage(format!("`{to}`: expected HOST:PORT"))),
    };
    server_name(host)
}

pub fn server_name(name: &str) -> Result<ServerName<'static>> {
    ServerName::try_from(name.to_string()).map_err(|e| Error::usage(format!("`{name}` is not a server name: {e}")))
}

enum End {
    Accept { acceptor: tokio_rustls::TlsAcceptor, forward: String },
    Dial { connector: tokio_rustls::TlsConnector, to: String, server_name: ServerName<'static> },
}

/// Runs one tunnel end until `shutdown` resolves. The certificates are
/// read, and the address bound, before it says it is ready.
pub async fn run(cfg: TunnelConfig, shutdown: impl Future<Output = ()>) -> Result<()> {
    let end = Arc::new(match &cfg.side {
        Side::Accept { forward } => {
            End::Accept { acceptor: tokio_rustls::TlsAcceptor::from(cfg.tls.server()?), forward: forward.clone() }
        }
        Side::Dial { to, server_name } => End::Dial {
            connector: tokio_rustls::TlsConnector::from(cfg.tls.client()?),
            to: to.clone(),
            server_name: server_name.clone(),
        },
    });
    if let Side::Dial { .. } = cfg.side {
        // Whoever reaches a dial end is carried as this host: it must not
        // take connections from the network.
        let addrs = tokio::net::lookup_host(&cfg.listen)
            .await
            .map_err(|e| Error::usage(format!("cannot listen on {}: {e}", cfg.listen)))?;
        if let Some(open) = addrs.into_iter().find(|a| !a.ip().is_loopback()) {
            return Err(Error::usage(format!(
                "a dial end listens on loopback only (whoever reaches it is carried as this host), not {open}"
            )));
        }
    }
    let listener = TcpListener::bind(&cfg.listen).await.map_err(|e| Error::Usage {
        message: format!("cannot listen on {}: {e}", cfg.listen),
        file: None,
        field: None,
    })?;
    let here = listener.local_addr().map_err(|e| Error::usage(format!("{}: {e}", cfg.listen)))?;
    let what = match &cfg.side {
        Side::Accept { forward } => format!("TLS on {here} -> tcp {forward}"),
        Side::Dial { to, server_name } => format!("tcp on {here} -> TLS {to} (as {})", server_name.to_str()),
    };
    tracing::info!(event = "tunnel_ready", listen = %here, "tunnel: {what}");
    protocol::outln!("tunnel: {what}");
    let permits = Arc::new(Semaphore::new(MAX_LINKS));
    let pending = Arc::new(Pending::default());
    tokio::pin!(shutdown);
    loop {
        let (tcp, peer) = tokio::select! {
            () = &mut shutdown => return Ok(()),
            r = listener.accept() => match r {
                Ok(c) => c,
                Err(e) => {
                    // Out of descriptors, typically: wait rather than spin.
                    tracing::warn!(event = "tunnel_accept", "cannot accept: {e}");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    continue;
                }
            },
        };
        let Ok(permit) = permits.clone().try_acquire_owned() else {
            tracing::warn!(event = "tunnel_full", peer = %peer, "refused: {MAX_LINKS} connections open already");
            continue;
        };
        let Some(handshaking) = pending.enter(peer.ip()) else {
            tracing::warn!(
                event = "tunnel_busy",
                peer = %peer,
                "refused {peer}: {HANDSHAKES_PER_PEER} handshakes from {} under way already",
                peer.ip()
            );
            continue;
        };
        let end = end.clone();
        tokio::spawn(async move {
            carry(&end, tcp, peer, handshaking).await;
            drop(permit);
        });
    }
}

async fn connect(to: &str) -> std::io::Result<TcpStream> {
    let tcp = tokio::time::timeout(HANDSHAKE, TcpStream::connect(to))
        .await
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::TimedOut, "no answer"))??;
    tcp.set_nodelay(true)?;
    Ok(tcp)
}

/// Carries one accepted connection to its far side and back; `handshaking`
/// is released once the connection is set up (or refused).
async fn carry(end: &End, tcp: TcpStream, peer: SocketAddr, handshaking: PendingGuard) {
    // zenoh sets no-delay on its own sockets; a tunnel that batched would
    // add its delay to every tick.
    let _ = tcp.set_nodelay(true);
    match end {
        End::Accept { acceptor, forward } => {
            let Some(tls) = handshake(acceptor.accept(tcp), &peer.to_string()).await else { return };
            let out = match connect(forward).await {
                Ok(s) => s,
                Err(e) => return tracing::warn!(event = "tunnel_forward", "cannot reach {forward} for {peer}: {e}"),
            };
            drop(handshaking);
            tracing::debug!(event = "tunnel_link", peer = %peer, "{peer} authenticated, carried to {forward}");
            splice(tls, out).await;
        }
        End::Dial { connector, to, server_name } => {
            let far = match connect(to).await {
                Ok(s) => s,
                Err(e) => return tracing::warn!(event = "tunnel_forward", "cannot reach {to} for {peer}: {e}"),
            };
            let Some(tls) = handshake(connector.connect(server_name.clone(), far), to).await else { return };
            drop(handshaking);
            tracing::debug!(event = "tunnel_link", peer = %peer, "{peer} carried to {to}");
            splice(tcp, tls).await;
        }
    }
}

/// A TLS handshake with `peer` within [`HANDSHAKE`], or a logged refusal.
async fn handshake<S>(shake: impl Future<Output = std::io::Result<S>>, peer: &str) -> Option<S> {
    match tokio::time::timeout(HANDSHAKE, shake).await {
        Ok(Ok(tls)) => Some(tls),
        Ok(Err(e)) => {
            tracing::warn!(event = "tls_refused", peer, "refused {peer}: {e}");
            None
        }
        Err(_) => {
            tracing::warn!(event = "tls_refused", peer, "refused {peer}: no handshake within {HANDSHAKE:?}");
            None
        }
    }
}

/// Copies both ways until either way ends, then closes both (a TLS side
/// with its close-notify).
async fn splice(a: impl AsyncRead + AsyncWrite, b: impl AsyncRead + AsyncWrite) {
    let (mut ar, mut aw) = tokio::io::split(a);
    let (mut br, mut bw) = tokio::io::split(b);
    tokio::select! {
        _ = tokio::io::copy(&mut ar, &mut bw) => {}
        _ = tokio::io::copy(&mut br, &mut aw) => {}
    }
    let grace = Duration::from_secs(1);
    let _ = tokio::time::timeout(grace, bw.shutdown()).await;
    let _ = tokio::time::timeout(grace, aw.shutdown()).await;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_address_has_a_bounded_number_of_handshakes_under_way() {
        let p = Arc::new(Pending::default());
        let (a, b): (std::net::IpAddr, std::net::IpAddr) = ([127, 0, 0, 8].into(), [127, 0, 0, 9].into());
        let held: Vec<_> = (0..HANDSHAKES_PER_PEER).map(|_| p.enter(a).expect("room")).collect();
        assert!(p.enter(a).is_none(), "one too many from a");
        let other = p.enter(b).expect("another address is not crowded out");
        drop(held);
        assert!(p.enter(a).is_some(), "freed when done");
        drop(other);
        assert!(p.0.lock().expect("lock").is_empty(), "nothing kept for addresses gone");
    }

    #[test]
    fn the_default_server_name_is_the_host_dialled() {
        assert_eq!(default_server_name("router-a.lab:7450").expect("dns").to_str(), "router-a.lab");
        assert_eq!(default_server_name("127.0.0.6:7450").expect("ip").to_str(), "127.0.0.6");
        assert_eq!(default_server_name("[::1]:7450").expect("ip6").to_str(), "::1");
        assert!(default_server_name("no-port").is_err());
        assert!(server_name("bad name!").is_err());
    }
}
