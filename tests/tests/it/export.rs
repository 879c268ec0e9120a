//! `recorder export` read by an outside tool: a sweep directory of rescue
//! sessions, a resonance session and a resonance recording cut short,
//! exported as Parquet and as CSV, read back with pandas (and pyarrow), and
//! checked against `recorder summary` of each file.

use integration_tests::*;
use std::time::Duration;

fn summary_json(s: &Scratch, rec: &std::path::Path) -> serde_json::Value {
    // A cut file exits 5 (incomplete) after printing what it could read.
    let (_, out, err) = run(
        s,
        "summary",
        "recorder",
        &["summary", rec.to_str().unwrap_or_default(), "--json"],
        Duration::from_secs(30),
    );
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("summary json of {}: {e}: {err}", rec.display()))
}

#[test]
fn exported_tables_read_in_pandas_agree_with_the_summary() {
    let s = Scratch::new("export");
    let demo = repo().join("scenarios/rescue-demo.toml");
    let sweep = sweep(&s, &demo, &["--seeds", "1,2", "--check", "0"], Duration::from_secs(120));
    let text = std::fs::read_to_string(repo().join("scenarios/resonance.toml"))
        .expect("the resonance scenario")
        .replace("episodes = 300", "episodes = 30");
    let manifest = s.path("resonance.toml");
    std::fs::write(&manifest, text).expect("manifest");
    let resonance = s.path("resonance.mcap");
    let (status, _, err) = run(
        &s,
        "simulate",
        "env-server",
        &["simulate", manifest.to_str().unwrap_or_default(), "--out", resonance.to_str().unwrap_or_default()],
        Duration::from_secs(60),
    );
    assert!(status.success(), "{err}");
    // A recorder killed mid-session leaves a file without its end: here,
    // the same session cut at 60 % of its bytes.
    let bytes = std::fs::read(&resonance).expect("recording");
    let cut = s.path("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 5]).expect("cut");

    for format in ["parquet", "csv"] {
        let out = s.path(&format!("tables-{format}"));
        let (status, _, err) = run(
            &s,
            "export",
            "recorder",
            &[
                "export",
                "--sweep",
                sweep.to_str().unwrap_or_default(),
                resonance.to_str().unwrap_or_default(),
                cut.to_str().unwrap_or_default(),
                "--format",
                format,
                "--out",
                out.to_str().unwrap_or_default(),
            ],
            Duration::from_secs(60),
        );
        assert!(status.success(), "{err}");
        let written = events(&err).into_iter().filter(|e| e.is("export_written")).count();
        assert_eq!(written, 3, "steps, episodes, sessions: {err}");
        let (status, py_out, py_err) =
            run_python("read_export.py", &[out.to_str().unwrap_or_default(), format], Duration::from_secs(120));
        assert!(status.success(), "{py_err}");
        let read: serde_json::Value = serde_json::from_str(&py_out).expect("json");
        let files = read["files"].as_object().expect("files");
        let mut recordings = recording::sweep_dir::recordings(&sweep).expect("the sweep's recordings");
        recordings.extend([resonance.clone(), cut.clone()]);
        assert_eq!(files.len(), recordings.len(), "every input: {py_out}");
        for rec in &recordings {
            let name = rec.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            let f = &files[name];
            let summary = summary_json(&s, rec);
            let episodes = summary.as_array().expect("episodes");
            assert_eq!(f["episodes"].as_u64(), Some(episodes.len() as u64), "{name} ({format})");
            assert!(!episodes.is_empty(), "{name}: episodes to compare");
            assert_eq!(f["steps_consistent"], true, "{name}: steps rows per episode = its steps + 1");
            let column = |key: &str| -> Vec<serde_json::Value> { episodes.iter().map(|e| e[key].clone()).collect() };
            for key in ["episode", "steps", "rescues", "hits", "false_alarms"] {
                if let Some(got) = f["measures"].get(key) {
                    assert_eq!(got.as_array().cloned().unwrap_or_default(), column(key), "{name}: `{key}` ({format})");
                }
            }
            match f["scenario"].as_str() {
                Some("rescue") => assert_eq!(f["rewards_match"], true, "{name}: rewards = cost + goals"),
                Some("resonance") => assert!(f["measures"].get("hits").is_some(), "{name}: resonance measures"),
                other => panic!("{name}: scenario {other:?}"),
            }
            assert_eq!(f["complete"], *rec != cut, "{name}: complete unless cut");
            let telemetry = f["telemetry_columns"].as_array().map_or(0, Vec::len);
            assert!(telemetry >= 18, "{name}: every telemetry value a column ({telemetry})");
        }
    }
}

#[test]
fn a_json_copy_decodes_with_the_reference_reader_against_its_declared_schemas() {
    let s = Scratch::new("export-json");
    let mut inputs = Vec::new();
    for (scenario, episodes) in [("rescue-demo.toml", "episodes = 20"), ("resonance.toml", "episodes = 300")] {
        let text = std::fs::read_to_string(repo().join("scenarios").join(scenario))
            .expect("scenario")
            .replace(episodes, "episodes = 8");
        let manifest = s.path(scenario);
        std::fs::write(&manifest, text).expect("manifest");
        let rec = s.path(&scenario.replace(".toml", ".mcap"));
        let (status, _, err) = run(
            &s,
            "simulate",
            "env-server",
            &["simulate", manifest.to_str().unwrap_or_default(), "--out", rec.to_str().unwrap_or_default()],
            Duration::from_secs(60),
        );
        assert!(status.success(), "{err}");
        inputs.push(rec);
    }
    let out = s.path("json");
    let mut args = vec!["export", "--format", "mcap-json", "--out", out.to_str().unwrap_or_default()];
    args.extend(inputs.iter().map(|p| p.to_str().unwrap_or_default()));
    let (status, _, err) = run(&s, "export", "recorder", &args, Duration::from_secs(60));
    assert!(status.success(), "{err}");
    for input in &inputs {
        let copy =
            out.join(input.file_name().and_then(|n| n.to_str()).unwrap_or_default().replace(".mcap", ".json.mcap"));
        let (status, py_out, py_err) =
            run_python("read_json_mcap.py", &[copy.to_str().unwrap_or_default()], Duration::from_secs(120));
        assert!(status.success(), "{py_err}");
        let read: serde_json::Value = serde_json::from_str(&py_out).expect("json");
        assert_eq!(read["encodings"], serde_json::json!(["jsonschema/json"]), "{}", copy.display());
        assert_eq!(read["failed"], 0, "every message fits its schema: {}", read["failures"]);
        assert_eq!(read["vacuous"], serde_json::json!([]), "no schema takes anything");
        // The same messages on the same topics as the original.
        let original = recording::reader::Recording::read(input).expect("recording");
        let mut counts = std::collections::BTreeMap::new();
        for m in &original.messages {
            *counts.entry(m.topic.to_string()).or_insert(0u64) += 1;
        }
        let topics: std::collections::BTreeMap<String, u64> =
            serde_json::from_value(read["topics"].clone()).expect("topics");
        assert_eq!(topics, counts, "{}", copy.display());
        let world = original.world().expect("world");
        let sample = |key: String| read["samples"][key].clone();
        // Every spiking brain's telemetry by name (the resonance observer's
        // at least).
        let brains: Vec<&serde_json::Value> = read["samples"]
            .as_object()
            .expect("samples")
            .iter()
            .filter(|(topic, _)| topic.contains("/brain/"))
            .map(|(_, v)| v)
            .collect();
        assert!(!brains.is_empty() || !input.ends_with("resonance.mcap"), "the observer's telemetry");
        for brain in brains {
            assert!(brain["fe"].is_number() && brain["tick"].is_number(), "named telemetry: {brain}");
        }
        assert!(sample(format!("empathy/{world}/truth"))["agents"].is_array());
    }
}
