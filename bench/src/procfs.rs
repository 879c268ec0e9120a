//! What a process has cost, from Linux's /proc: the CPU seconds the
//! benchmarks divide by their ticks (`None` or `false` elsewhere).

/// CPU seconds (user + system) process `pid` has used so far, from /proc
/// (Linux; `None` elsewhere or once it is gone), counted in USER_HZ = 100
/// ticks a second, which Linux fixes for /proc.
pub fn cpu_seconds(pid: &str) -> Option<f64> {
    let rest = stat_after_name(pid)?;
    let f: Vec<&str> = rest.split(' ').collect();
    let (utime, stime): (f64, f64) = (f.get(11)?.parse().ok()?, f.get(12)?.parse().ok()?);
    Some((utime + stime) / 100.0)
}

/// Whether process `pid` still runs (not gone, not a zombie waiting to be
/// reaped), from /proc (Linux; `false` elsewhere).
pub fn is_running(pid: Option<u32>) -> bool {
    let rest = pid.and_then(|p| stat_after_name(&p.to_string()));
    rest.is_some_and(|r| !(r.starts_with('Z') || r.starts_with('X')))
}

/// `/proc/PID/stat` after the command name (which may hold spaces, in
/// parentheses): the state, then the numbered fields.
fn stat_after_name(pid: &str) -> Option<String> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    stat.get(stat.rfind(')')? + 2..).map(str::to_string)
}

/// [`cpu_seconds`] of `pid` and its descendants.
pub fn tree_cpu_seconds(pid: u32) -> Option<f64> {
    let mut total = cpu_seconds(&pid.to_string())?;
    let tasks = std::fs::read_dir(format!("/proc/{pid}/task")).ok()?;
    for t in tasks.flatten() {
        let children = std::fs::read_to_string(t.path().join("children")).unwrap_or_default();
        for c in children.split_whitespace().filter_map(|c| c.parse().ok()) {
            total += tree_cpu_seconds(c).unwrap_or(0.0);
        }
    }
    Some(total)
}
