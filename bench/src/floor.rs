//! The machine's floor for a round trip between two processes: a raw TCP
//! ping-pong over loopback (no-delay, blocking sockets, 28 bytes, the size
//! of the zenoh ping), measured by the benchmark itself in the same run as
//! what it is the floor of — this machine's speed drifts by a factor of
//! two within a day, so a floor copied from elsewhere says nothing.
//!
//! This process listens on an ephemeral loopback port; a child (`env-server
//! bench-tcp-pong ADDR`) connects and echoes every message back.

use runtime::error::{Error, Result};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Bytes per ping, as the zenoh ping's payload.
pub const PING_BYTES: usize = 28;

/// The echo side: connect to `addr` and send back every message until the
/// other side closes.
pub fn pong(addr: &str) -> Result<()> {
    let mut s = TcpStream::connect(addr).map_err(Error::io("connect to the ping at", addr))?;
    s.set_nodelay(true).map_err(Error::io("set no-delay on", addr))?;
    let mut buf = [0u8; PING_BYTES];
    while s.read_exact(&mut buf).is_ok() {
        if s.write_all(&buf).is_err() {
            break;
        }
    }
    Ok(())
}

/// `pings` timed round trips (after a tenth more as warm-up) with a child
/// `env-server bench-tcp-pong` from `bin_dir`; blocking, so run it off the
/// async runtime's threads.
pub fn tcp_round_trips(bin_dir: &Path, pings: usize) -> Result<Vec<Duration>> {
    let listener = TcpListener::bind("127.0.0.1:0").map_err(Error::io("listen on", "127.0.0.1:0"))?;
    let addr = listener.local_addr().map_err(Error::io("read the address of", "127.0.0.1:0"))?.to_string();
    let exe = bin_dir.join("env-server");
    let mut child = Command::new(&exe)
        .args(["bench-tcp-pong", &addr])
        .stdin(Stdio::null())
        .spawn()
        .map_err(Error::io("start the TCP pong process", &exe))?;
    let result = (|| {
        // The child connects within milliseconds; a broken one must not hang us.
        listener.set_nonblocking(true).map_err(Error::io("poll", &addr))?;
        let started = Instant::now();
        let mut s = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock && started.elapsed() < Duration::from_secs(10) => {
                    std::thread::sleep(Duration::from_millis(5))
                }
                Err(e) => return Err(Error::Worker("the TCP pong process", format!("did not connect: {e}"))),
            }
        };
        s.set_nonblocking(false).map_err(Error::io("block on", &addr))?;
        s.set_nodelay(true).map_err(Error::io("set no-delay on", &addr))?;
        s.set_read_timeout(Some(Duration::from_secs(5))).map_err(Error::io("time out reads on", &addr))?;
        let ping = [1u8; PING_BYTES];
        let mut back = [0u8; PING_BYTES];
        let mut rtts = Vec::with_capacity(pings);
        for i in 0..pings + pings / 10 {
            let t = Instant::now();
            s.write_all(&ping).map_err(Error::io("ping", &addr))?;
            s.read_exact(&mut back).map_err(Error::io("read the pong from", &addr))?;
            if i >= pings / 10 {
                rtts.push(t.elapsed());
            }
        }
        Ok(rtts)
    })();
    // Closing our side ends the child's loop; a child that never got
    // that far is stopped.
    if result.is_err() {
        let _ = child.kill();
    }
    let _ = child.wait();
    result
}
