//! Mutual TLS between hosts: `env-server tunnel` ends carrying a zenoh
//! link between routers on different loopback addresses, certificates
//! issued in the test by `env-server tunnel certs`, and outside TLS clients
//! (Python's ssl module) that hold the wrong certificate or none.

use integration_tests::proxy::Proxy;
use integration_tests::*;
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

const LONG: Duration = Duration::from_secs(90);

/// A certificate authority in `s/dir` and a certificate for each name.
fn certs(s: &Scratch, dir: &str, names: &[&str]) -> PathBuf {
    let out = s.path(dir);
    let mut args = vec!["tunnel", "certs", "--out", out.to_str().unwrap_or_default()];
    args.extend(names);
    let (status, _, err) = run(s, &format!("certs-{dir}"), "env-server", &args, LONG);
    assert!(status.success(), "{err}");
    out
}

/// `--cert --key --ca` for `name`'s certificate in `dir`, trusting `ca`'s
/// authority.
fn tls(dir: &Path, name: &str, ca: &Path) -> Vec<String> {
    let f = |p: PathBuf| p.to_str().unwrap_or_default().to_string();
    vec![
        "--cert".into(),
        f(dir.join(format!("{name}.pem"))),
        "--key".into(),
        f(dir.join(format!("{name}.key"))),
        "--ca".into(),
        f(ca.join("ca.pem")),
    ]
}

fn tunnel(s: &Scratch, name: &str, args: &[&str], tls: Vec<String>) -> Proc {
    let mut all: Vec<&str> = vec!["tunnel"];
    all.extend(args);
    all.extend(tls.iter().map(String::as_str));
    let p = Proc::spawn(s, name, "env-server", &all);
    p.wait_for_event("tunnel_ready", LONG);
    p
}

fn refusals(p: &Proc) -> usize {
    p.events().iter().filter(|e| e.is("tls_refused")).count()
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
}

#[test]
fn a_world_whose_routers_link_through_a_tls_tunnel_records_what_the_star_records_and_the_wire_shows_nothing() {
    let s = Scratch::new("tunnel-world");
    let pki = certs(&s, "pki", &["router-a", "router-b"]);
    let world = world("tunneled");
    let manifest = demo_manifest(&s, &world, free_port(), 12, "");
    let [a, b, c] = [2, 3, 4].map(|host| format!("127.0.0.{host}:{}", free_port()));
    // Host A: router a behind an accept end on 127.0.0.6. Between the hosts,
    // a wiretap. Host B: router b links to a through its dial end. Host C:
    // router c links to a in plain TCP through another wiretap (the control).
    let accept_at = format!("127.0.0.6:{}", free_port());
    let accept =
        tunnel(&s, "accept", &["accept", "--listen", &accept_at, "--forward", &a], tls(&pki, "router-a", &pki));
    let wire = Proxy::start("127.0.0.5:0", accept_at.parse().expect("addr"));
    let dial_at = format!("127.0.0.3:{}", free_port());
    let wire_at = wire.listen.to_string();
    let dial_args = ["dial", "--listen", &dial_at, "--to", &wire_at, "--server-name", "router-a"];
    let dial = tunnel(&s, "dial", &dial_args, tls(&pki, "router-b", &pki));
    let plain = Proxy::start("127.0.0.5:0", a.parse().expect("addr"));
    let ep = |addr: &str| format!("tcp/{addr}");
    let routers = [
        Proc::spawn(&s, "router-a", "env-server", &["router", "--listen", &ep(&a)]),
        Proc::spawn(&s, "router-b", "env-server", &["router", "--listen", &ep(&b), "--connect", &ep(&dial_at)]),
        Proc::spawn(&s, "router-c", "env-server", &["router", "--listen", &ep(&c), "--connect", &plain.endpoint()]),
    ];
    let router_of = |name: &str| match name {
        "wanderer" => ep(&b),
        "recorder" => ep(&c),
        _ => ep(&a),
    };
    let reach = |name: &str| ["--mode".to_string(), "client".into(), "--connect".into(), router_of(name)].to_vec();
    let tunneled = s.path("tunneled.mcap");
    let mut w = Demo::start(&s, &manifest, &world, &tunneled, reach);
    w.succeed(LONG);
    let star = s.path("star.mcap");
    launch_star(&s, &manifest, &star);
    let (same, out) = recorder_diff(&s, &tunneled, &star);
    assert!(same, "the wanderer's link went through TLS and the world is the star's: {out}");

    // On the plain link the world's keys are there to read; on the TLS
    // link, with the wanderer's whole session across it, nothing is.
    let (seen, clear) = (wire.tapped(), plain.tapped());
    assert!(contains(&clear, b"empathy/"), "the control: a plain zenoh link shows its key expressions");
    assert!(seen.len() > 10_000, "the wanderer's traffic crossed the tunnel: {} bytes", seen.len());
    for needle in [b"empathy/".as_slice(), world.as_bytes(), b"wanderer"] {
        assert!(!contains(&seen, needle), "{:?} readable on the TLS link", String::from_utf8_lossy(needle));
    }
    assert_eq!(refusals(&accept) + refusals(&dial), 0, "{}\n{}", accept.stderr(), dial.stderr());
    drop(routers);
}

/// A TCP server on loopback that echoes, and keeps, whatever reaches it.
struct Echo {
    addr: SocketAddr,
    got: Arc<Mutex<Vec<Vec<u8>>>>,
}

impl Echo {
    fn start() -> Echo {
        let l = TcpListener::bind("127.0.0.1:0").expect("bind");
        let addr = l.local_addr().expect("addr");
        let got = Arc::new(Mutex::new(Vec::new()));
        let g = got.clone();
        std::thread::spawn(move || {
            for mut conn in l.incoming().flatten() {
                let g = g.clone();
                std::thread::spawn(move || {
                    let i = g.lock().map(|mut v| {
                        v.push(Vec::new());
                        v.len() - 1
                    });
                    let mut buf = [0u8; 4096];
                    while let Ok(n @ 1..) = conn.read(&mut buf) {
                        if let (Ok(i), Ok(mut v)) = (&i, g.lock()) {
                            v[*i].extend_from_slice(&buf[..n]);
                        }
                        if conn.write_all(&buf[..n]).is_err() {
                            break;
                        }
                    }
                });
            }
        });
        Echo { addr, got }
    }

    fn received(&self) -> Vec<Vec<u8>> {
        self.got.lock().map(|v| v.clone()).unwrap_or_default()
    }
}

/// An accept end on 127.0.0.6 with `pki`'s certificate for that address,
/// forwarding to an [`Echo`]; and its port.
fn echoing_accept_end(s: &Scratch, pki: &Path) -> (Echo, String, Proc) {
    let echo = Echo::start();
    let port = free_port().to_string();
    let listen = format!("127.0.0.6:{port}");
    let forward = echo.addr.to_string();
    let accept =
        tunnel(s, "accept", &["accept", "--listen", &listen, "--forward", &forward], tls(pki, "127.0.0.6", pki));
    (echo, port, accept)
}

fn client(args: &[&str]) -> serde_json::Value {
    let (status, out, err) = run_python("tls_client.py", args, LONG);
    assert!(status.success(), "{err}");
    serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{e}: {out}"))
}

#[test]
fn a_tunnel_end_refuses_whoever_holds_no_certificate_of_its_authority() {
    python();
    let s = Scratch::new("tunnel-refuse");
    let pki = certs(&s, "pki", &["127.0.0.6", "client"]);
    // Another authority, issuing the same names.
    let rogue = certs(&s, "rogue", &["127.0.0.6", "client"]);
    let (echo, port, accept) = echoing_accept_end(&s, &pki);
    let p = |d: &Path, f: &str| d.join(f).to_str().unwrap_or_default().to_string();
    let (ca, cert, key) = (p(&pki, "ca.pem"), p(&pki, "client.pem"), p(&pki, "client.key"));
    let (rcert, rkey) = (p(&rogue, "client.pem"), p(&rogue, "client.key"));
    let host = "127.0.0.6";

    let valid = client(&[host, &port, host, &ca, &cert, &key]);
    assert_eq!(valid["echoed"], true, "the control: its own authority's certificate is carried: {valid}");
    for (what, args) in [
        ("another authority's certificate", vec![host, &port, host, &ca, &rcert, &rkey]),
        ("no certificate", vec![host, &port, host, &ca]),
        ("plain TCP", vec![host, &port, "plain"]),
    ] {
        let r = client(&args);
        assert_eq!(r["echoed"], false, "{what}: carried: {r}");
    }
    // Only the one authenticated connection ever reached the far side.
    let reached = echo.received();
    assert_eq!(reached, vec![b"through the tunnel\n".to_vec()], "what reached the far side");
    assert!(refusals(&accept) >= 3, "each refusal logged, with its peer:\n{}", accept.stderr());

    // A dial end checks the end it reaches: one with a certificate of
    // another authority (that trusts ours, so only our check can refuse).
    let far = Echo::start();
    let rogue_at = format!("127.0.0.7:{}", free_port());
    let _rogue_end = tunnel(
        &s,
        "rogue-accept",
        &["accept", "--listen", &rogue_at, "--forward", &far.addr.to_string()],
        tls(&rogue, "127.0.0.6", &pki),
    );
    let dial_at = format!("127.0.0.1:{}", free_port());
    let dial = tunnel(
        &s,
        "dial",
        &["dial", "--listen", &dial_at, "--to", &rogue_at, "--server-name", "127.0.0.6"],
        tls(&pki, "client", &pki),
    );
    let mut conn = TcpStream::connect(&dial_at).expect("connect to the dial end");
    conn.set_read_timeout(Some(Duration::from_secs(10))).expect("timeout");
    let _ = conn.write_all(b"through the tunnel\n");
    let mut buf = [0u8; 64];
    assert!(matches!(conn.read(&mut buf), Ok(0) | Err(_)), "the dial end closes instead of carrying");
    assert!(far.received().iter().all(Vec::is_empty), "nothing reached the impostor's far side");
    dial.wait_for_event("tls_refused", LONG);
}

#[test]
fn one_host_that_opens_connections_and_never_speaks_cannot_crowd_out_another() {
    let py = python();
    let s = Scratch::new("tunnel-squat");
    let pki = certs(&s, "pki", &["127.0.0.6", "client"]);
    let (_echo, port, accept) = echoing_accept_end(&s, &pki);
    // From 127.0.0.9: one connection more than an address may hold in
    // handshake, all of them silent, held for 8 s (the handshake limit is 10).
    let out = s.path("squatter.out");
    let script = repo().join("tests/py/tunnel_squatter.py");
    let n = (deploy::tunnel::HANDSHAKES_PER_PEER + 1).to_string();
    let mut squatter = std::process::Command::new(py)
        .arg(script)
        .args(["127.0.0.6", &port, "127.0.0.9", &n, "8"])
        .stdout(std::fs::File::create(&out).expect("file"))
        .spawn()
        .expect("python");
    let until = std::time::Instant::now() + LONG;
    let held = loop {
        if let Some(line) = std::fs::read_to_string(&out).ok().filter(|t| t.ends_with('\n')) {
            break serde_json::from_str::<serde_json::Value>(line.trim()).expect("json");
        }
        assert!(std::time::Instant::now() < until, "the squatter never reported");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(held["closed"], 1, "the one too many is closed at once: {held}");
    assert_eq!(held["open"], deploy::tunnel::HANDSHAKES_PER_PEER, "{held}");
    // Meanwhile a client from another address is carried.
    let p = |f: &str| pki.join(f).to_str().unwrap_or_default().to_string();
    let r = client(&["127.0.0.6", &port, "127.0.0.6", &p("ca.pem"), &p("client.pem"), &p("client.key")]);
    assert_eq!(r["echoed"], true, "not crowded out: {r}");
    assert!(accept.events().iter().any(|e| e.is("tunnel_busy")), "{}", accept.stderr());
    let _ = squatter.kill();
    let _ = squatter.wait();
}

#[test]
fn tunnel_flags_and_files_that_cannot_work_are_refused_before_it_listens() {
    let s = Scratch::new("tunnel-usage");
    let pki = certs(&s, "pki", &["a"]);
    let listen = format!("127.0.0.1:{}", free_port());
    let mut bad_key = tls(&pki, "a", &pki);
    bad_key[3] = pki.join("ca.key").to_str().unwrap_or_default().to_string();
    let mut no_ca = tls(&pki, "a", &pki);
    no_ca[5] = s.path("missing.pem").to_str().unwrap_or_default().to_string();
    for (what, side, files) in
        [("a key that is not the certificate's", "accept", bad_key), ("a missing authority file", "dial", no_ca)]
    {
        let mut args = vec!["tunnel", side, "--listen", &listen];
        args.extend(if side == "accept" { ["--forward", "127.0.0.1:1"] } else { ["--to", "127.0.0.1:1"] });
        args.extend(files.iter().map(String::as_str));
        let (status, _, err) = run(&s, "bad", "env-server", &args, LONG);
        assert_eq!(code(status), Some(protocol::exit::Code::Usage), "{what}: {err}");
        assert!(event(&err, "usage").is_some(), "{what}: {err}");
    }
    // A dial end open to the network would carry anyone as this host.
    let mut args = vec!["tunnel", "dial", "--listen", "0.0.0.0:1", "--to", "127.0.0.1:1"];
    let files = tls(&pki, "a", &pki);
    args.extend(files.iter().map(String::as_str));
    let (status, _, err) = run(&s, "open-dial", "env-server", &args, LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Usage), "{err}");
    assert!(err.contains("loopback only"), "{err}");
    // Issuing over existing files.
    let (status, _, err) =
        run(&s, "again", "env-server", &["tunnel", "certs", "--out", pki.to_str().unwrap_or_default(), "a"], LONG);
    assert_eq!(code(status), Some(protocol::exit::Code::Usage), "{err}");
}
