//! The tables people read, made from the table of worlds: where each kind
//! plays (`agent kinds`, the README's kinds table) and each world's roles
//! and who may fill them (`agent worlds`, the README's worlds table).

use crate::WORLDS;
use protocol::{Class, KindDef};

/// Where `kind` plays: each world and its roles that take it.
pub fn plays(kind: &KindDef) -> String {
    let mut out = Vec::new();
    for w in WORLDS {
        let roles: Vec<&str> = w
            .roles()
            .iter()
            .filter(|r| match kind.class {
                Class::Scripted => r.scripted.contains(&kind.name),
                class if class.plays_every_role() => true,
                class => r.classes.iter().any(|(c, _)| *c == class),
            })
            .map(|r| r.name)
            .collect();
        if !roles.is_empty() {
            out.push(format!("{} {}", w.name(), roles.join(", ")));
        }
    }
    if out.is_empty() {
        "–".to_string()
    } else {
        out.join("; ")
    }
}

/// The kinds as a markdown table (`agent kinds`; the README carries it).
pub fn kinds_markdown() -> String {
    protocol::kinds::kinds_markdown(plays)
}

/// The worlds as a markdown table: each role, how many slots play it, and
/// who may fill it — each generic class and how it plays there, then the
/// world's scripted kinds (`agent worlds`; the README carries it).
pub fn worlds_markdown() -> String {
    let mut s = String::from("| world | role | slots | who plays it, and how |\n|---|---|---|---|\n");
    for w in WORLDS {
        for (i, r) in w.roles().iter().enumerate() {
            let name = if i == 0 { format!("`{}`: {}", w.name(), w.about()) } else { String::new() };
            let count = match r.count {
                crate::def::Count::One => "1".to_string(),
                crate::def::Count::Between { min, max } => format!("{min}–{max}"),
            };
            let mut who: Vec<String> = r
                .classes
                .iter()
                .map(|(c, how)| {
                    let kinds: Vec<String> =
                        protocol::KINDS.iter().filter(|k| k.class == *c).map(|k| format!("`{}`", k.name)).collect();
                    format!("{}: {how}", kinds.join(", "))
                })
                .collect();
            if !r.scripted.is_empty() {
                let kinds: Vec<String> = r.scripted.iter().map(|k| format!("`{k}`")).collect();
                who.push(format!("scripted: {}", kinds.join(", ")));
            }
            s.push_str(&format!("| {name} | `{}`: {} | {count} | {} |\n", r.name, r.about, who.join("; ")));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readme_carries_the_kinds_and_worlds_tables() {
        params::docs_carry_table(
            "../README.md",
            "kinds",
            &kinds_markdown(),
            "-p worlds readme_carries_the_kinds_and_worlds_tables",
        );
        params::docs_carry_table(
            "../README.md",
            "worlds",
            &worlds_markdown(),
            "-p worlds readme_carries_the_kinds_and_worlds_tables",
        );
    }

    #[test]
    fn every_kind_plays_somewhere_and_every_scripted_name_is_a_kind() {
        for k in protocol::KINDS {
            assert_ne!(plays(k), "–", "{} plays nowhere", k.name);
        }
        for w in WORLDS {
            for r in w.roles() {
                for name in r.scripted {
                    let k = protocol::kinds::kind(name).unwrap_or_else(|| panic!("{}: no kind {name}", w.name()));
                    assert_eq!(k.class, Class::Scripted, "{name} is listed as scripted by {}", w.name());
                    let spec = protocol::AgentSpec::example(name).expect("an example");
                    assert!(w.scripted(&spec, r.name, 1).is_some(), "{} writes no {name} for {}", w.name(), r.name);
                }
                assert!(!r.classes.is_empty() || !r.scripted.is_empty(), "nobody can play {}", r.name);
            }
        }
    }
}
