//! The exit codes of every binary, in one place. Each binary's library maps
//! its outcome to one of these; `main` only returns it. The README's table
//! is this one (a test keeps the two equal).

/// How a process ended, as its exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Code {
    /// It did what it was asked.
    Done = 0,
    /// A runtime failure: I/O, the transport, a file that does not read.
    Failure = 1,
    /// A bad manifest or flag, refused before anything started.
    Usage = 2,
    /// The env-server was lost, or never came (agent, recorder).
    ServerLost = 3,
    /// The env-server refused the join (agent).
    Refused = 4,
    /// The recording is incomplete or disagrees with the env-server
    /// (`recorder summary`).
    Incomplete = 5,
    /// The agent lost its slot: replaced with the operator's authority, or
    /// vacated as unresponsive (agent).
    Replaced = 6,
    /// The recordings differ (`recorder diff`), or a sweep's twins do.
    Different = 7,
    /// Ctrl-C or SIGTERM.
    Interrupted = 130,
}

impl Code {
    pub const ALL: [Code; 9] = [
        Code::Done,
        Code::Failure,
        Code::Usage,
        Code::ServerLost,
        Code::Refused,
        Code::Incomplete,
        Code::Replaced,
        Code::Different,
        Code::Interrupted,
    ];

    pub fn number(self) -> u8 {
        self as u8
    }

    /// What the code means, for `--help` and the README.
    pub fn meaning(self) -> &'static str {
        match self {
            Code::Done => "done",
            Code::Failure => "runtime failure (I/O, transport, an unreadable file)",
            Code::Usage => {
                "bad manifest or flag, refused before anything starts (naming the file, the field and the reason)"
            }
            Code::ServerLost => "the env-server was lost or never came (agent, recorder)",
            Code::Refused => "the join was refused (agent)",
            Code::Incomplete => "the recording is incomplete or disagrees with the env-server (`recorder summary`)",
            Code::Replaced => {
                "the agent lost its slot: replaced with the operator's authority, or vacated as unresponsive (agent)"
            }
            Code::Different => "the recordings differ (`recorder diff`; a sweep whose zenoh twins differ)",
            Code::Interrupted => "interrupted (Ctrl-C, SIGTERM)",
        }
    }

    /// The code a process exits with, from its number (`None`: not ours).
    pub fn from_number(n: i32) -> Option<Code> {
        Code::ALL.into_iter().find(|c| i32::from(c.number()) == n)
    }
}

/// The table of codes, as the README carries it.
pub fn table_markdown() -> String {
    let mut s = String::from("| code | meaning |\n|---|---|\n");
    for c in Code::ALL {
        s.push_str(&format!("| {} | {} |\n", c.number(), c.meaning()));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readme_carries_the_table() {
        params::docs_carry_table(
            "../README.md",
            "exit-codes",
            &table_markdown(),
            "protocol::exit::tests::readme_carries_the_table",
        );
    }

    #[test]
    fn numbers_are_distinct_and_found() {
        for c in Code::ALL {
            assert_eq!(Code::from_number(i32::from(c.number())), Some(c));
        }
        assert_eq!(Code::from_number(9), None);
    }
}
