//! The four processes started by hand, one per "terminal", in any order,
//! run the same world as the launcher.

use integration_tests::*;
use std::time::Duration;

fn summary_json(s: &Scratch, rec: &std::path::Path) -> serde_json::Value {
    let (status, out, err) = run(
        s,
        "summary",
        "recorder",
        &["summary", rec.to_str().unwrap_or_default(), "--json"],
        Duration::from_secs(20),
    );
    assert!(status.success(), "incomplete recording {}: {err}", rec.display());
    serde_json::from_str(&out).expect("summary json")
}

#[test]
fn any_start_order_runs_the_same_world_as_the_launcher() {
    let s = Scratch::new("by-hand");
    let world = world("hand");
    let port = free_port();
    let manifest = demo_manifest(&s, &world, port, 20, "");
    let m = manifest.to_str().unwrap_or_default().to_string();
    let endpoint = format!("tcp/127.0.0.1:{port}");

    let reference = s.path("launch.mcap");
    let (status, _, err) = run(
        &s,
        "launch",
        "env-server",
        &["launch", &m, "--out", reference.to_str().unwrap_or_default()],
        Duration::from_secs(60),
    );
    assert!(status.success(), "{err}");
    let expected = summary_json(&s, &reference);

    let orders: [[&str; 4]; 3] = [
        ["server", "helper", "wanderer", "recorder"],
        ["recorder", "wanderer", "helper", "server"],
        ["helper", "recorder", "server", "wanderer"],
    ];
    for (n, order) in orders.iter().enumerate() {
        let rec = s.path(&format!("hand-{n}.mcap"));
        let rec_s = rec.to_str().unwrap_or_default().to_string();
        let mut procs = Vec::new();
        for who in order {
            let p = match *who {
                "server" => Proc::spawn(&s, &format!("server-{n}"), "env-server", &["serve", &m]),
                "recorder" => Proc::spawn(
                    &s,
                    &format!("recorder-{n}"),
                    "recorder",
                    &["record", "--world", &world, "--connect", &endpoint, "--file", &rec_s],
                ),
                slot => Proc::spawn(
                    &s,
                    &format!("{slot}-{n}"),
                    "agent",
                    &["--world", &world, "--slot", slot, "--connect", &endpoint],
                ),
            };
            procs.push(p);
            // Not a synchronisation: the gap makes the start order real
            // (each process is up before the next starts).
            std::thread::sleep(Duration::from_millis(300));
        }
        for p in &mut procs {
            p.succeed(Duration::from_secs(60));
        }
        assert_eq!(summary_json(&s, &rec), expected, "order {order:?} ran another world");
    }
}
