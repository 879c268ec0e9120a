//! The deployment commands: `router`, `tunnel` (accept, dial, certs) and
//! `acl`, for worlds across machines (deploy/README.md).

use super::load;
use clap::{Args, Subcommand};
use protocol::exit::Code;
use protocol::net::{shutdown_signal, NetArgs};
use runtime::error::{Error, Result};
use std::path::PathBuf;

#[derive(Debug, Subcommand)]
pub(super) enum TunnelCmd {
    /// Listen for TLS, require a client certificate from the authority,
    /// and forward each authenticated connection to a TCP address on this
    /// host (the router's listen endpoint). Runs until Ctrl-C/SIGTERM
    Accept {
        /// Where to listen for TLS, `HOST:PORT` (the address other hosts
        /// dial)
        #[arg(long, value_name = "HOST:PORT")]
        listen: String,
        /// Where to forward, `HOST:PORT` (e.g. the router on 127.0.0.1)
        #[arg(long, value_name = "HOST:PORT")]
        forward: String,
        #[command(flatten)]
        tls: TlsArgs,
    },
    /// Listen for TCP on this host (what a router or client here
    /// `--connect`s to, as `tcp/HOST:PORT`) and carry each connection over
    /// TLS to an accept end, checked against the authority and its name.
    /// Runs until Ctrl-C/SIGTERM
    Dial {
        /// Where to listen for TCP, `HOST:PORT`, on loopback (any other
        /// address is refused: whoever reaches a dial end is carried as
        /// this host)
        #[arg(long, value_name = "HOST:PORT")]
        listen: String,
        /// The accept end, `HOST:PORT`
        #[arg(long, value_name = "HOST:PORT")]
        to: String,
        /// The name the accept end's certificate must be issued to
        /// [default: the host part of --to]
        #[arg(long, value_name = "NAME")]
        server_name: Option<String>,
        #[command(flatten)]
        tls: TlsArgs,
    },
    /// Issue certificates, for both ends' uses, to hosts (DNS names or IP
    /// addresses) as DIR/NAME.pem and DIR/NAME.key, signed by the authority
    /// DIR/ca.pem and DIR/ca.key, made first if DIR has none (keep ca.key
    /// to issue more later, and away from the hosts). Overwrites nothing
    Certs {
        /// The directory of the authority and the certificates
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Days the certificates are valid
        #[arg(long, default_value_t = 365)]
        days: u32,
        /// The hosts' names (at least one)
        #[arg(required = true, value_name = "NAME")]
        names: Vec<String>,
    },
}

/// One tunnel end's certificate files (PEM; make them with `tunnel certs`).
#[derive(Debug, Args)]
pub(super) struct TlsArgs {
    /// This end's certificate
    #[arg(long, value_name = "FILE")]
    cert: PathBuf,
    /// This end's private key
    #[arg(long, value_name = "FILE")]
    key: PathBuf,
    /// The authority the other end's certificate must chain to
    #[arg(long, value_name = "FILE")]
    ca: PathBuf,
}

impl From<TlsArgs> for deploy::tls::TlsFiles {
    fn from(a: TlsArgs) -> Self {
        deploy::tls::TlsFiles { cert: a.cert, key: a.key, ca: a.ca }
    }
}

#[derive(Debug, Args)]
pub(super) struct RouterArgs {
    /// Endpoint to listen on, `tcp/HOST:PORT` (repeatable; at least one)
    #[arg(long, value_name = "ENDPOINT", required = true)]
    listen: Vec<String>,
    /// Another router to link to, `tcp/HOST:PORT` (repeatable); retried
    /// until it answers, and after it goes away
    #[arg(long, value_name = "ENDPOINT")]
    connect: Vec<String>,
    /// A zenoh JSON5 configuration file, used as is except for the flags
    /// above (for access control; see deploy/)
    #[arg(long, value_name = "FILE")]
    zenoh_config: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub(super) struct AclArgs {
    /// The scenario manifest (TOML)
    manifest: PathBuf,
    /// The directory to write them to
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// A deployment tool's failure as the env-server's own, so it keeps its
/// message and its exit code.
fn lift(e: deploy::error::Error) -> Error {
    use deploy::error::Error as D;
    match e {
        D::Usage { message, file, field } => Error::Usage { message, file, field },
        D::Net(e) => Error::Net(e),
        D::Zenoh { what, source } => Error::Zenoh { what, source },
        D::Io { what, path, source } => Error::Io { what, path, source },
    }
}

pub(super) async fn router(a: RouterArgs) -> Result<Code> {
    let args = NetArgs { mode: None, connect: a.connect, listen: a.listen, zenoh_config: a.zenoh_config };
    let net = protocol::net::NetConfig { mode: protocol::net::Mode::Router, ..args.resolve(&[], &[])? };
    deploy::router::run(net, shutdown_signal()).await.map_err(lift)?;
    // Stopping is how a router's work ends.
    Ok(Code::Done)
}

pub(super) fn acl(a: AclArgs) -> Result<Code> {
    let m = load(&a.manifest)?;
    for f in deploy::acl::write(&a.out, &deploy::acl::agents(&m).map_err(lift)?).map_err(lift)? {
        protocol::outln!("wrote {}", f.display());
    }
    Ok(Code::Done)
}

pub(super) async fn tunnel(t: TunnelCmd) -> Result<Code> {
    use deploy::tunnel::{Side, TunnelConfig};
    let cfg = match t {
        TunnelCmd::Certs { out, days, names } => {
            let issued = deploy::tls::issue(&out, &names, days).map_err(lift)?;
            if issued.new_ca {
                protocol::outln!("a new authority: {}", out.join(deploy::tls::CA_CERT).display());
            }
            for f in &issued.files {
                protocol::outln!("wrote {}", f.display());
            }
            return Ok(Code::Done);
        }
        TunnelCmd::Accept { listen, forward, tls } => {
            TunnelConfig { listen, side: Side::Accept { forward }, tls: tls.into() }
        }
        TunnelCmd::Dial { listen, to, server_name, tls } => {
            let server_name = match server_name {
                Some(n) => deploy::tunnel::server_name(&n).map_err(lift)?,
                None => deploy::tunnel::default_server_name(&to).map_err(lift)?,
            };
            TunnelConfig { listen, side: Side::Dial { to, server_name }, tls: tls.into() }
        }
    };
    deploy::tunnel::run(cfg, shutdown_signal()).await.map_err(lift)?;
    Ok(Code::Done)
}
