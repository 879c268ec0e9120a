//! Recordings written by every protocol this build reads (3 to 8, each by
//! the last commit of its version), read by today's `recorder`, which
//! upgrades them on read: every command reads them, and prints what the old
//! build printed of them (`tests/fixtures/protocol-N/README.md` says how
//! each was made and what was kept of the old build's output). The files
//! are never rewritten.

use integration_tests::*;
use std::path::Path;
use std::time::Duration;

/// Protocol 8's recordings (the binaries of commit 68db229, before the table
/// of worlds).
const FIXTURES: &str = "tests/fixtures/protocol-8";
/// Each protocol's recordings: its directory and files (resonance came with
/// protocol 8).
const VERSIONS: [(u8, &str, &[&str]); 6] = [
    (3, "tests/fixtures/protocol-3", &["rescue", "rescue-zenoh", "snowdrift", "baselines"]),
    (4, "tests/fixtures/protocol-4", &["rescue", "rescue-zenoh", "snowdrift", "baselines"]),
    (5, "tests/fixtures/protocol-5", &["rescue", "rescue-zenoh", "snowdrift", "baselines"]),
    (6, "tests/fixtures/protocol-6", &["rescue", "rescue-zenoh", "snowdrift", "baselines"]),
    (7, "tests/fixtures/protocol-7", &["rescue", "rescue-zenoh", "snowdrift", "baselines"]),
    (8, FIXTURES, &["rescue", "rescue-zenoh", "snowdrift", "resonance", "baselines"]),
];
const T: Duration = Duration::from_secs(60);

/// The fixtures, copied into the scratch directory at the same relative
/// path (the old build's outputs name the files by it).
fn fixtures(s: &Scratch, fixtures: &str) -> std::path::PathBuf {
    let to = s.path(fixtures);
    std::fs::create_dir_all(to.join("reports")).expect("dir");
    for sub in ["", "reports"] {
        for e in std::fs::read_dir(repo().join(fixtures).join(sub)).expect("fixtures").flatten() {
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
fn every_recorder_command_reads_protocol_3_as_the_old_build_did() {
    reads_as_the_old_build_did(VERSIONS[0]);
}

#[test]
fn every_recorder_command_reads_protocol_4_as_the_old_build_did() {
    reads_as_the_old_build_did(VERSIONS[1]);
}

#[test]
fn every_recorder_command_reads_protocol_5_as_the_old_build_did() {
    reads_as_the_old_build_did(VERSIONS[2]);
}

#[test]
fn every_recorder_command_reads_protocol_6_as_the_old_build_did() {
    reads_as_the_old_build_did(VERSIONS[3]);
}

#[test]
fn every_recorder_command_reads_protocol_7_as_the_old_build_did() {
    reads_as_the_old_build_did(VERSIONS[4]);
}

#[test]
fn every_recorder_command_reads_protocol_8_as_the_old_build_did() {
    reads_as_the_old_build_did(VERSIONS[5]);
}

fn reads_as_the_old_build_did((version, fixture_dir, files): (u8, &str, &[&str])) {
    let s = Scratch::new(&format!("old-recordings-{version}"));
    let dir = fixtures(&s, fixture_dir);
    let before: Vec<Vec<u8>> =
        files.iter().map(|f| std::fs::read(dir.join(format!("{f}.mcap"))).expect("fixture")).collect();
    for &f in files {
        let file = format!("{fixture_dir}/{f}.mcap");
        let rec = recording::reader::Recording::read(&repo().join(&file)).expect("readable");
        assert_eq!(rec.upgraded_from, Some(version), "{file}: upgraded from its own version");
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
        // `recorder export` came with protocol 8: older builds printed no
        // table to compare with.
        if version < 8 {
            assert!(out.join("steps.csv").exists() && out.join("episodes.csv").exists(), "{f}: exported");
        } else {
            compare_exports(&s, &dir, f, &out);
        }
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
    for (report, inputs) in [
        ("rescue", &["rescue", "rescue-zenoh"][..]),
        ("deception", &["rescue"][..]),
        ("snowdrift", &["snowdrift"][..]),
        ("baselines", &["baselines"][..]),
        ("resonance", &["resonance"][..]),
    ] {
        if !inputs.iter().all(|f| files.contains(f)) {
            continue;
        }
        let out = s.path(&format!("pages-{report}"));
        let command = format!("recorder report {report}");
        let mut args = vec!["report", report, "--out", out.to_str().unwrap_or(""), "--command", &command];
        let paths: Vec<String> = inputs.iter().map(|f| format!("{fixture_dir}/{f}.mcap")).collect();
        args.extend(paths.iter().map(String::as_str));
        recorder(&s, &format!("report-{report}"), &args);
        let page = std::fs::read_to_string(out.join(format!("{report}.md"))).expect("a page");
        let old = std::fs::read_to_string(dir.join(format!("reports/{report}.md"))).expect("the old page");
        // Every table row and figure link the old build drew (its prose and
        // headings were reworded since: the opening, the rescue preference's
        // wording, the baselines' section titles; and a spread of zero is no
        // longer printed, `0.00` where protocol 5 printed `0.00 ± 0.00`).
        let body = |p: &str| {
            let kept = p.lines().filter(|l| l.starts_with('|') || l.starts_with("!["));
            kept.map(|l| l.replace(" ± 0.00 |", " |").replace(" ± 0.00 (", " (")).collect::<Vec<_>>().join("\n")
        };
        assert!(body(&old).lines().count() > 3, "the old page has tables");
        // Every old row, in order; today's page may add tables of its own
        // (rescue's onset and Fig. 11's counts came later).
        let today = body(&page);
        let mut rows = today.lines();
        for row in body(&old).lines() {
            assert!(
                rows.any(|r| r == row),
                "recorder report {report}: the old row\n{row}\nis not in today's page, in order:\n{today}"
            );
        }
    }
    let after: Vec<Vec<u8>> =
        files.iter().map(|f| std::fs::read(dir.join(format!("{f}.mcap"))).expect("fixture")).collect();
    assert!(before == after, "a recording was rewritten");
}

/// Today's export of fixture `f` (in `out`) against the old build's.
fn compare_exports(s: &Scratch, dir: &Path, f: &str, out: &Path) {
    let old = s.path(&format!("{f}-old-export"));
    std::fs::create_dir_all(&old).expect("dir");
    for table in ["steps", "episodes"] {
        std::fs::copy(dir.join(format!("{f}.{table}.csv")), old.join(format!("{table}.csv"))).expect("copy");
    }
    // Protocol 8 gave resonance's bender, who has no arm, the cell (0, 0).
    let compare = std::process::Command::new("python3")
        .arg(repo().join("scripts/compare-exports.py"))
        .arg(&old)
        .arg(out)
        .args(["--allow", "x,y"])
        .output()
        .expect("python3");
    let said = String::from_utf8_lossy(&compare.stdout);
    assert!(compare.status.success(), "{f}: the exports differ: {said}{}", String::from_utf8_lossy(&compare.stderr));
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

/// A recording of `protocol`, as a writer of that protocol declares it:
/// every channel's metadata and the session's say so.
fn declared(path: &Path, protocol: u8) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).expect("create"));
    let mut w = mcap::Writer::new(file).expect("writer");
    let schema = w.add_schema("protocol::SessionEvent", "postcard", b"").expect("schema");
    let meta: std::collections::BTreeMap<String, String> = [("protocol".to_string(), protocol.to_string())].into();
    let channel = w.add_channel(schema, "empathy/w/session", "postcard", &meta).expect("channel");
    let header = mcap::records::MessageHeader { channel_id: channel, sequence: 0, log_time: 1, publish_time: 1 };
    w.write_to_known_channel(&header, &[protocol, 0, 1]).expect("message");
    let session = [("protocol", protocol.to_string()), ("world", "w".to_string())];
    w.write_metadata(&mcap::records::Metadata {
        name: "session".into(),
        metadata: session.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
    })
    .expect("metadata");
    w.finish().expect("finish");
}

#[test]
fn a_recording_of_a_protocol_this_build_does_not_read_is_refused_by_number() {
    let s = Scratch::new("old-unreadable");
    let newest = protocol::PROTOCOL_VERSION;
    for (protocol, says) in [
        (newest + 1, format!("written by protocol v{}, this build reads up to v{newest}", newest + 1)),
        (2, format!("written by protocol v2, older than any this build reads (v3 to v{newest})")),
    ] {
        let file = s.path(&format!("p{protocol}.mcap"));
        declared(&file, protocol);
        for command in ["summary", "dump"] {
            let (status, _, err) =
                run(&s, &format!("{command}-{protocol}"), "recorder", &[command, file.to_str().unwrap_or("")], T);
            assert_eq!(status.code(), Some(1), "recorder {command} of protocol {protocol}: {err}");
            assert!(err.contains(&says) && err.contains(&format!("p{protocol}.mcap")), "{err}");
        }
    }
}

/// The same session recorded by protocols 3 to 8 (each fixture's sweep ran
/// the same manifest and seed): `recorder diff` across versions compares
/// what the upgrade gives, and finds only what really differs — the
/// manifests' text (each sweep's own port and paths), before protocol 7
/// the signed notices it introduced, and before protocol 6 the specs'
/// brain parameters added since (the roster's and the session's).
#[test]
fn recorder_diff_across_versions_finds_only_what_changed() {
    let s = Scratch::new("old-across");
    for (old, may_differ) in [
        (3, &["session", "notice", "roster"][..]),
        (4, &["session", "notice", "roster"][..]),
        (5, &["session", "notice", "roster"][..]),
        (6, &["session", "notice"][..]),
        (7, &["session"][..]),
    ] {
        // Before protocol 5 the spiking brain had no felt threshold and the
        // deep Q-learners learned differently: the same players played
        // otherwise, and the diff says so on every channel they touch.
        let files: &[&str] = if old < 5 { &["rescue"] } else { &["rescue", "snowdrift", "baselines"] };
        for &f in files {
            let a = repo().join(format!("tests/fixtures/protocol-{old}/{f}.mcap"));
            let b = repo().join(format!("{FIXTURES}/{f}.mcap"));
            let (a, b) = (a.to_str().unwrap_or(""), b.to_str().unwrap_or(""));
            let (status, out, err) = run(&s, &format!("diff-{old}-{f}"), "recorder", &["diff", a, b], T);
            assert_eq!(status.code(), Some(7), "they differ in their manifests: {out}{err}");
            let channels: Vec<&str> = out.lines().skip(1).filter(|l| !l.starts_with(' ')).collect();
            assert!(channels.iter().any(|l| l.contains("/session: ")), "{out}");
            for l in channels {
                let stream = l.split(':').next().unwrap_or("");
                let allowed = may_differ.iter().any(|k| stream.contains(&format!("/{k}")))
                    || l.starts_with("metadata session: field `manifest");
                assert!(allowed, "protocol {old} against 8, {f}: {l}\n{out}");
            }
        }
    }
}
