//! ARCHITECTURE.md names only what exists: every path it quotes (in
//! backticks) is a file or directory of the repository, read as written or
//! under one of its directories. Paths outside the repository (`../…`, the
//! project's shared docs) are not its to check: a fresh clone has none.

use integration_tests::repo;

/// The quoted words of `text` that look like paths: they hold a `/` or
/// end in a file extension we use, and no spaces or placeholders.
fn quoted_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, chunk) in text.split('`').enumerate() {
        if i % 2 == 0 {
            continue;
        }
        let looks_like_path = (chunk.contains('/')
            || [".rs", ".md", ".toml", ".sh", ".py", ".txt", ".json5"].iter().any(|e| chunk.ends_with(e)))
            && !chunk.contains(' ')
            && !chunk.contains('<')
            && !chunk.contains('*')
            && !chunk.contains("::")
            && !chunk.starts_with("empathy")
            && !chunk.starts_with("tcp/")
            && !chunk.contains('=')
            && !chunk.starts_with("../");
        if looks_like_path {
            out.push(chunk.trim_end_matches('/').to_string());
        }
    }
    out
}

#[test]
fn every_path_architecture_md_names_exists() {
    let root = repo();
    let text = std::fs::read_to_string(root.join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let paths = quoted_paths(&text);
    assert!(paths.len() > 40, "the scan found the paths: {paths:?}");
    let mut missing = Vec::new();
    for p in &paths {
        // As written from the root; else below some directory of the
        // repository (the code map names files by their crate's paragraph:
        // `server.rs` of `runtime`).
        let found = root.join(p).exists() || walk_has(&root, p);
        if !found {
            missing.push(p.clone());
        }
    }
    assert!(missing.is_empty(), "ARCHITECTURE.md names paths that do not exist: {missing:?}");
}

/// Whether `p` (a relative path) exists under some directory below `dir`
/// (build output, git and sweep outputs aside).
fn walk_has(dir: &std::path::Path, p: &str) -> bool {
    std::fs::read_dir(dir).into_iter().flatten().flatten().any(|e| {
        let d = e.path();
        let skip = matches!(e.file_name().to_str(), Some("target" | ".git" | "runs" | "recordings"));
        d.is_dir() && !skip && (d.join(p).exists() || walk_has(&d, p))
    })
}
