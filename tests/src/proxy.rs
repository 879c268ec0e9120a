//! A TCP proxy between two zenoh routers, for link faults on loopback: it
//! can cut the link (forward nothing, keep the sockets open: a partition
//! or a link that stopped moving; no FIN, no RST) and heal it, and it
//! keeps what crossed (a wiretap, for what a link shows), and it can slow
//! the link to a given rate. One thread
//! per direction per connection; everything stops when the proxy drops.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

#[derive(Debug, Default)]
struct Control {
    cut: AtomicBool,
    stop: AtomicBool,
    /// Bytes per second each way, 0 for as fast as it goes.
    rate: std::sync::atomic::AtomicU64,
    /// Everything forwarded, both ways, up to [`TAP_CAP`] bytes.
    tap: std::sync::Mutex<Vec<u8>>,
}

/// The receive buffer of the proxy's sockets (the kernel doubles it).
const RCVBUF: usize = 16 << 10;

/// How much of a link the proxy keeps for [`Proxy::tapped`].
pub const TAP_CAP: usize = 8 << 20;

/// A running proxy; `listen` is where the linking router connects.
#[derive(Debug)]
pub struct Proxy {
    pub listen: SocketAddr,
    control: Arc<Control>,
}

impl Proxy {
    /// Listens on `listen` (e.g. `127.0.0.5:0`) and forwards to `target`.
    pub fn start(listen: &str, target: SocketAddr) -> Proxy {
        let l = TcpListener::bind(listen).expect("proxy listen");
        l.set_nonblocking(true).expect("nonblocking");
        let addr = l.local_addr().expect("addr");
        let control = Arc::new(Control::default());
        let c = control.clone();
        std::thread::spawn(move || {
            while !c.stop.load(Ordering::Relaxed) {
                match l.accept() {
                    Ok((inbound, _)) => {
                        let Ok(outbound) = TcpStream::connect(target) else { continue };
                        // As zenoh's own sockets: Nagle's delay on every small
                        // message would pace the world by itself.
                        let _ = inbound.set_nodelay(true);
                        let _ = outbound.set_nodelay(true);
                        // A throttled link (throttle before its router connects).
                        let slow = c.rate.load(Ordering::Relaxed) > 0;
                        for sock in [&inbound, &outbound].into_iter().filter(|_| slow) {
                            let _ = nix::sys::socket::setsockopt(sock, nix::sys::socket::sockopt::RcvBuf, &RCVBUF);
                        }
                        for (from, to) in [(&inbound, &outbound), (&outbound, &inbound)] {
                            let (from, to, c) =
                                (from.try_clone().expect("clone"), to.try_clone().expect("clone"), c.clone());
                            std::thread::spawn(move || pump(from, to, &c));
                        }
                    }
                    Err(_) => std::thread::sleep(Duration::from_millis(10)),
                }
            }
        });
        Proxy { listen: addr, control }
    }

    /// The endpoint a router `--connect`s to.
    pub fn endpoint(&self) -> String {
        format!("tcp/{}", self.listen)
    }

    /// Forward nothing until [`Proxy::heal`] (the sockets stay open).
    pub fn cut(&self) {
        self.control.cut.store(true, Ordering::Relaxed);
    }

    pub fn heal(&self) {
        self.control.cut.store(false, Ordering::Relaxed);
    }

    /// Forward at most `bytes_per_s` each way (0: no limit): a link that
    /// still moves, slowly. Connections accepted while throttled keep a
    /// small receive buffer, so the sender feels the pace within a second
    /// or two instead of filling the kernel's autotuned megabytes first.
    pub fn throttle(&self, bytes_per_s: u64) {
        self.control.rate.store(bytes_per_s, Ordering::Relaxed);
    }

    /// The bytes forwarded so far, both ways interleaved (the first
    /// [`TAP_CAP`]).
    pub fn tapped(&self) -> Vec<u8> {
        self.control.tap.lock().map(|t| t.clone()).unwrap_or_default()
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        self.control.stop.store(true, Ordering::Relaxed);
    }
}

fn pump(mut from: TcpStream, mut to: TcpStream, c: &Control) {
    let _ = from.set_read_timeout(Some(Duration::from_millis(50)));
    let mut buf = [0u8; 4096];
    while !c.stop.load(Ordering::Relaxed) {
        if c.cut.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(5));
            continue;
        }
        let rate = c.rate.load(Ordering::Relaxed);
        // Small reads when slow, so the pace is even.
        let chunk = if rate == 0 { buf.len() } else { (rate as usize / 100).clamp(64, buf.len()) };
        match from.read(&mut buf[..chunk]) {
            Ok(0) => break,
            Ok(n) => {
                if let Ok(mut t) = c.tap.lock() {
                    let room = TAP_CAP.saturating_sub(t.len()).min(n);
                    t.extend_from_slice(&buf[..room]);
                }
                if to.write_all(&buf[..n]).is_err() {
                    break;
                }
                if rate > 0 {
                    std::thread::sleep(Duration::from_secs_f64(n as f64 / rate as f64));
                }
            }
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
            Err(_) => break,
        }
    }
    let _ = to.shutdown(std::net::Shutdown::Both);
}
