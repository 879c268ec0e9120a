//! `env-server acl`: the access-control files of a world across routers,
//! from its manifest: a router config whose ACL gives each identity only
//! its part (one act rule per agent), the credentials dictionary, and each
//! client's config. The shipped deploy/acl-router.json5 and
//! deploy/acl-client.json5 are this module's output for the demo manifest
//! with placeholders (a test keeps them so), so the ACL tests run what the
//! generator writes.

use crate::error::{Error, Result};
use protocol::AgentId;
use std::path::{Path, PathBuf};

/// The identities besides the agents (agents are named as their slots).
pub const SERVER: &str = "env-server";
pub const RECORDER: &str = "recorder";

/// How both configs reach the others: retry a router for ever (processes
/// start in any order and outlive a router's restart), never scout.
const REACH: &str = "  connect: {
    endpoints: [],
    timeout_ms: -1,
    exit_on_failure: false,
    retry: { period_init_ms: 100, period_max_ms: 500, period_increase_factor: 2 },
  },
  scouting: { multicast: { enabled: false }, gossip: { enabled: false }, delay: 0 },
";

/// The router's config: usrpwd links from `dictionary`, a default-deny ACL
/// allowing the env-server the world, each agent its own action and
/// presence keys, recorders their presence.
pub fn router_config(agents: &[AgentId], dictionary: &str) -> String {
    let names: Vec<&str> = agents.iter().map(AgentId::as_str).collect();
    let mut rules = String::new();
    for a in &names {
        rules.push_str(&format!(
            "      {{ id: \"act-{a}\", flows: [\"ingress\"], permission: \"allow\",\n        messages: [\"put\", \"liveliness_token\"], key_exprs: [\"empathy/*/act/{a}\", \"empathy/*/alive/agent/{a}\"] }},\n"
        ));
    }
    let subjects: String = [SERVER].iter().chain(&names).chain(&[RECORDER]).fold(String::new(), |mut s, n| {
        s.push_str(&format!("      {{ id: \"{n}\", usernames: [\"{n}\"] }},\n"));
        s
    });
    let everyone: Vec<String> = [SERVER].iter().chain(&names).chain(&[RECORDER]).map(|n| format!("\"{n}\"")).collect();
    let per_agent: String = names.iter().fold(String::new(), |mut s, a| {
        s.push_str(&format!("      {{ id: \"{a}\", rules: [\"act-{a}\"], subjects: [\"{a}\"] }},\n"));
        s
    });
    format!(
        r#"// A router with authenticated links and zenoh's access control, for a
// world whose agents are {agents} (agent ids are the slot names), written
// by `env-server acl`. Every client authenticates with a user name and
// password from the dictionary (zenoh's usrpwd: a challenge-response HMAC,
// the password is never sent); its user name is its identity for the ACL:
//
//   env-server        the env-server (the only publisher of the world)
//   each agent        one per agent: each may act only for itself
//   recorder          recorders (and `recorder watch`)
//
// Start it with
//   env-server router --zenoh-config router.json5 --listen tcp/HOST:7447
// with the dictionary (one `user:password` per line, readable by the router
// only) at {dictionary}.
// tests/tests/it/acl.rs runs the demo world's (deploy/acl-router.json5).
{{
  mode: "router",
  listen: {{ endpoints: ["tcp/0.0.0.0:7447"] }},
{reach}  transport: {{
    auth: {{ usrpwd: {{ dictionary_file: "{dictionary}" }} }},
    // Close a link that takes nothing for 1 s rather than hold up everything
    // forwarded through this router for zenoh's default 5 s
    // (protocol::net::ROUTER_BLOCK_CLOSE_US says why).
    link: {{ tx: {{ queue: {{ congestion_control: {{ block: {{ wait_before_close: {close_us} }} }} }} }} }},
  }},
  access_control: {{
    enabled: true,
    // What no rule allows is denied; allow rules are the whole policy
    // (zenoh evaluates deny before allow, so denials could not carve
    // exceptions out of a default allow).
    default_permission: "deny",
    rules: [
      // Out to any identified client: whatever the routing sends it.
      {{ id: "to-clients", flows: ["egress"], permission: "allow",
        messages: ["put", "delete", "declare_subscriber", "query", "declare_queryable", "reply",
                   "liveliness_token", "declare_liveliness_subscriber", "liveliness_query"],
        key_exprs: ["empathy/**", "empathy-view/**"] }},
      // In from anyone identified: listen, ask, watch presence.
      {{ id: "listen-and-ask", flows: ["ingress"], permission: "allow",
        messages: ["declare_subscriber", "query", "declare_liveliness_subscriber", "liveliness_query"],
        key_exprs: ["empathy/**", "empathy-view/**"] }},
      // The env-server: publishes the world, answers joins and session
      // queries, is the server's presence.
      {{ id: "world-authority", flows: ["ingress"], permission: "allow",
        messages: ["put", "delete", "declare_queryable", "reply"],
        key_exprs: ["empathy/**", "empathy-view/**"] }},
      {{ id: "server-presence", flows: ["ingress"], permission: "allow",
        messages: ["liveliness_token"], key_exprs: ["empathy/*/alive/server"] }},
      // Each agent: its own actions and its own presence, nothing else.
{rules}      // Recorders: their presence.
      {{ id: "recorder-presence", flows: ["ingress"], permission: "allow",
        messages: ["liveliness_token"], key_exprs: ["empathy/*/alive/recorder/*"] }},
    ],
    subjects: [
{subjects}    ],
    policies: [
      {{ id: "everyone", rules: ["to-clients", "listen-and-ask"],
        subjects: [{everyone}] }},
      {{ id: "server", rules: ["world-authority", "server-presence"], subjects: ["{SERVER}"] }},
{per_agent}      {{ id: "recorder", rules: ["recorder-presence"], subjects: ["{RECORDER}"] }},
    ],
  }},
}}
"#,
        agents = names.join(", "),
        reach = REACH,
        close_us = protocol::net::ROUTER_BLOCK_CLOSE_US,
        everyone = everyone.join(", "),
    )
}

/// A client's config: `name` logs in with `password`.
pub fn client_config(name: &str, password: &str) -> String {
    format!(
        r#"// A client of ours (env-server, agent, recorder) through the access-
// controlled router (its router.json5), written by `env-server acl`:
//   agent --slot helper --mode client --connect tcp/ROUTER:7447 --zenoh-config helper.json5
// Its user name is this process's identity (env-server, the agent id,
// recorder) and its password is in the router's dictionary. Keep the
// file readable by its process's user only.
{{
  mode: "client",
{reach}  transport: {{ auth: {{ usrpwd: {{ user: "{name}", password: "{password}" }} }} }},
}}
"#,
        reach = REACH,
    )
}

/// The agents of a manifest's slots, refusing a slot named as one of the
/// other identities.
pub fn agents(m: &worlds::Manifest) -> Result<Vec<AgentId>> {
    m.slots
        .iter()
        .map(|s| {
            if [SERVER, RECORDER].contains(&s.name.as_str()) {
                return Err(Error::manifest(
                    m.path.display().to_string(),
                    "slots",
                    format!("slot `{}` has the name of an identity of its own in the ACL; rename it", s.name),
                ));
            }
            AgentId::new(s.name.as_str()).map_err(|e| Error::usage(format!("slot `{}`: {e}", s.name)))
        })
        .collect()
}

/// A password of 24 letters from the operating system's random source.
fn password() -> String {
    use rand::Rng;
    let mut rng = rand::rngs::OsRng;
    (0..24).map(|_| char::from(b'a' + rng.gen_range(0..26u8))).collect()
}

/// Writes `router.json5`, `credentials.txt` (a fresh password per
/// identity) and one `NAME.json5` per identity into `dir`, all readable by
/// their owner only; overwrites nothing. Returns what it wrote.
pub fn write(dir: &Path, agents: &[AgentId]) -> Result<Vec<PathBuf>> {
    let names: Vec<&str> = [SERVER].into_iter().chain(agents.iter().map(AgentId::as_str)).chain([RECORDER]).collect();
    let mut files = vec![dir.join("router.json5"), dir.join("credentials.txt")];
    files.extend(names.iter().map(|n| dir.join(format!("{n}.json5"))));
    if let Some(p) = files.iter().find(|p| p.exists()) {
        return Err(Error::usage(format!("{}: exists already; choose another directory", p.display())));
    }
    std::fs::create_dir_all(dir).map_err(Error::io("create", dir))?;
    let dir = std::fs::canonicalize(dir).map_err(Error::io("resolve", dir))?;
    let dictionary = dir.join("credentials.txt");
    let mut credentials = String::new();
    for n in &names {
        let pw = password();
        credentials.push_str(&format!("{n}:{pw}\n"));
        crate::new_file::create(&dir.join(format!("{n}.json5")), &client_config(n, &pw), true)?;
    }
    crate::new_file::create(&dictionary, &credentials, true)?;
    crate::new_file::create(
        &dir.join("router.json5"),
        &router_config(agents, &dictionary.display().to_string()),
        true,
    )?;
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deploy(file: &str) -> String {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy").join(file);
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    #[test]
    fn the_shipped_acl_configs_are_what_the_generator_writes_for_the_demo() {
        let demo = [AgentId::new("helper").expect("id"), AgentId::new("wanderer").expect("id")];
        if std::env::var_os("REGENERATE_DEPLOY").is_some() {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy");
            std::fs::write(dir.join("acl-router.json5"), router_config(&demo, "DICTIONARY")).expect("write");
            std::fs::write(dir.join("acl-client.json5"), client_config("NAME", "PASSWORD")).expect("write");
        }
        assert_eq!(
            deploy("acl-router.json5"),
            router_config(&demo, "DICTIONARY"),
            "regenerate deploy/acl-router.json5"
        );
        assert_eq!(deploy("acl-client.json5"), client_config("NAME", "PASSWORD"), "regenerate deploy/acl-client.json5");
    }

    #[test]
    fn every_agent_gets_its_own_rule_and_the_files_are_private_and_never_overwritten() {
        let d = std::env::temp_dir().join(format!("acl-write-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let agents: Vec<AgentId> = (0..3).map(|i| AgentId::new(format!("p{i}")).expect("id")).collect();
        let files = write(&d, &agents).expect("write");
        assert_eq!(files.len(), 2 + 5);
        let router = std::fs::read_to_string(d.join("router.json5")).expect("router");
        for a in ["p0", "p1", "p2"] {
            assert!(router.contains(&format!("\"empathy/*/act/{a}\"")), "{a}");
        }
        let creds = std::fs::read_to_string(d.join("credentials.txt")).expect("credentials");
        assert_eq!(creds.lines().count(), 5);
        let p1 = creds.lines().find(|l| l.starts_with("p1:")).expect("p1");
        let client = std::fs::read_to_string(d.join("p1.json5")).expect("client");
        assert!(client.contains(&format!("password: \"{}\"", &p1[3..])));
        use std::os::unix::fs::PermissionsExt;
        for f in &files {
            let mode = std::fs::metadata(f).expect("file").permissions().mode();
            assert_eq!(mode & 0o077, 0, "{}", f.display());
        }
        assert!(write(&d, &agents).is_err(), "nothing is overwritten");
        let _ = std::fs::remove_dir_all(&d);
    }
}
