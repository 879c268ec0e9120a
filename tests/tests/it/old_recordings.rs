//! Recordings written by protocol 8 (the binaries of commit 68db229, before
//! the table of worlds), read by today's `recorder`, which upgrades them on
//! read: every command reads them, and prints what the old build printed
//! of them (`tests/fixtures/protocol-8/README.md` says how each was made
//! and what was kept of the old build's output). The files are never
//! rewritten.

use integration_tests::*;
use std::path::Path;
use std::time::Duration;

const FIXTURES: &str = "tests/fixtures/protocol-8";
const FILES: [&str; 5] = ["rescue", "rescue-zenoh", "snowdrift", "resonance", "baselines"];
const T: Duration = Duration::from_secs(60);

/// The fixtures, copied into the scratch directory at the same relative
/// path (the old build's outputs name the files by it).
fn fixtures(s: &Scratch) -> std::path::PathBuf {
    let to = s.path(FIXTURES);
    std::fs::create_dir_all(to.join("reports")).expect("dir");
    for sub in ["", "reports"] {
        for e in std::fs::read_dir(repo().join(FIXTURES).join(sub)).expect("fixtures").flatten() {
            if e.path().is_file() {
                std::fs::copy(e.path(), to.join(sub).join(e.file_name())).expect("copy");
            }
        }
    }
    to
}

fn recorder(s: &Scratch, name: &str, args: &[&str]) -> String {
    let (status, out, err) = run(s, name, "recorder", args, T);
    assert!(status.success(), "recorder {args:?}: {err}");
    out
}

#[test]
fn every_recorder_command_reads_protocol_8_as_the_old_build_did() {
    let s = Scratch::new("old-recordings");
    let dir = fixtures(&s);
    let before: Vec<Vec<u8>> =
        FILES.iter().map(|f| std::fs::read(dir.join(format!("{f}.mcap"))).expect("fixture")).collect();
    for f in FILES {
        let file = format!("{FIXTURES}/{f}.mcap");
        // summary: the same table, the same checks, complete.
        let summary = recorder(&s, &format!("{f}-summary"), &["summary", &file, "--rows", "50"]);
        let expected = std::fs::read_to_string(dir.join(format!("{f}.summary.txt"))).expect("old summary");
        assert_eq!(summary, expected, "{f}: recorder summary");
        assert!(summary.contains("complete: every message"), "{f}: {summary}");
        // export: the same rows on every column both builds write.
        let out = s.path(&format!("{f}-export"));
        recorder(
            &s,
            &format!("{f}-export"),
            &["export", &file, "--format", "csv", "--out", out.to_str().unwrap_or("")],
        );
        let old = s.path(&format!("{f}-old-export"));
        std::fs::create_dir_all(&old).expect("dir");
        for table in ["steps", "episodes"] {
            std::fs::copy(dir.join(format!("{f}.{table}.csv")), old.join(format!("{table}.csv"))).expect("copy");
        }
        // Protocol 8 gave resonance's bender, who has no arm, the cell (0, 0).
        let compare = std::process::Command::new("python3")
            .arg(repo().join("scripts/compare-exports.py"))
            .args([&old, &out])
            .args(["--allow", "x,y"])
            .output()
            .expect("python3");
        let said = String::from_utf8_lossy(&compare.stdout);
        assert!(
            compare.status.success(),
            "{f}: the exports differ: {said}{}",
            String::from_utf8_lossy(&compare.stderr)
        );
        // dump: every message decodes.
        let dump = recorder(&s, &format!("{f}-dump"), &["dump", &file]);
        assert!(dump.lines().count() > 50 && !dump.contains("undecodable"), "{f}: a message did not read");
        // diff: an old file is the same session as itself.
        recorder(&s, &format!("{f}-diff"), &["diff", &file, &file]);
        // the JSON copy for viewers.
        let json = s.path(&format!("{f}-json"));
        recorder(
            &s,
            &format!("{f}-mcap-json"),
            &["export", &file, "--format", "mcap-json", "--out", json.to_str().unwrap_or("")],
        );
        assert!(json.join(format!("{f}.json.mcap")).exists());
    }
    // reports: the pages the old build drew from the same files, their
    // tables and figures.
    for (report, files) in [
        ("rescue", &["rescue", "rescue-zenoh"][..]),
        ("deception", &["rescue"][..]),
        ("snowdrift", &["snowdrift"][..]),
        ("baselines", &["baselines"][..]),
        ("resonance", &["resonance"][..]),
    ] {
        let out = s.path(&format!("pages-{report}"));
        let command = format!("recorder report {report}");
        let mut args = vec!["report", report, "--out", out.to_str().unwrap_or(""), "--command", &command];
        let paths: Vec<String> = files.iter().map(|f| format!("{FIXTURES}/{f}.mcap")).collect();
        args.extend(paths.iter().map(String::as_str));
        recorder(&s, &format!("report-{report}"), &args);
        let page = std::fs::read_to_string(out.join(format!("{report}.md"))).expect("a page");
        let old = std::fs::read_to_string(dir.join(format!("reports/{report}.md"))).expect("the old page");
        // From the first section on: every table and figure link the old
        // build drew (the reports' shared opening was reworded since).
        let body = |p: &str| p.find("\n## ").map(|i| p[i..].to_string()).unwrap_or_default();
        assert!(!body(&old).is_empty(), "the old page has sections");
        assert_eq!(body(&page), body(&old), "recorder report {report}");
    }
    let after: Vec<Vec<u8>> =
        FILES.iter().map(|f| std::fs::read(dir.join(format!("{f}.mcap"))).expect("fixture")).collect();
    assert!(before == after, "a recording was rewritten");
}

#[test]
fn an_old_recording_folds_into_the_live_view() {
    let rec = recording::reader::Recording::read(&repo().join(FIXTURES).join("snowdrift.mcap")).expect("readable");
    assert_eq!(rec.upgraded_from, Some(8), "upgraded on read");
    let mut state = analysis::watch::state::WatchState::new(rec.world());
    for (i, m) in rec.messages.iter().enumerate() {
        state.feed(&m.topic, &m.data, i as u64);
    }
    let picture = state.picture().expect("the world draws itself");
    assert_eq!(picture.size, Some(protocol::Size::new(8, 8)));
    assert_eq!(picture.at.len(), 3, "three players placed");
    assert!(state.ended && state.slots.iter().all(|v| v.act.is_some()));
}

#[test]
fn a_protocol_8_file_is_upgraded_but_a_damaged_one_is_still_refused_by_name() {
    let path = repo().join(FIXTURES).join("resonance.mcap");
    let rec = recording::reader::Recording::read(&path).expect("readable");
    let s = recorder::summary::summarize(&rec).expect("summarised");
    assert!(s.is_complete(), "{:?} {:?}", s.gaps, s.mismatches);
    assert_eq!(s.measures::<worlds::resonance::measures::ResonanceMetrics>().len(), 3);
    // Garbage in place of the file: not a recording, named.
    let scratch = Scratch::new("old-damaged");
    let bad = scratch.path("bad.mcap");
    std::fs::write(&bad, b"not a recording").expect("write");
    let (status, _, err) = run(&scratch, "summary", "recorder", &["summary", bad.to_str().unwrap_or("")], T);
    assert!(!status.success() && err.contains("bad.mcap"), "{err}");
    assert!(Path::new(&path).exists());
}
