//! Every parameter a brain takes, apart from the wire: the spiking brain's
//! ([`brain_config`], each with its tag and reason) and the RL baselines'
//! ([`rl_config`]), how a parameter is set by its dotted path
//! ([`toml_path`]: sweeps, `--set`), and the checks they share.
//!
//! The protocol's table of kinds embeds these types in an `AgentSpec`
//! (as TOML text on the wire), so a recording names every value its brains
//! ran with; the brains read them. No wire type is defined here.

pub mod brain_config;
pub mod rl_config;
pub mod toml_path;

use std::fmt;

/// A closed or half-open range a number parameter must lie in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
    /// Whether `hi` itself is allowed.
    pub hi_included: bool,
}

impl Range {
    /// `[0, 1]`: levels and probabilities.
    pub const UNIT: Range = Range { lo: 0.0, hi: 1.0, hi_included: true };
    /// `[0, 1)`: decays.
    pub const DECAY: Range = Range { lo: 0.0, hi: 1.0, hi_included: false };
    /// `[0, 100]`: aversion weights.
    pub const WEIGHT: Range = Range { lo: 0.0, hi: 100.0, hi_included: true };
    /// `[0, 1000]`: a count of ticks.
    pub const TICKS: Range = Range { lo: 0.0, hi: 1000.0, hi_included: true };
    /// `[0.1, 60]`: a person's seconds to choose.
    pub const THINK: Range = Range { lo: 0.1, hi: 60.0, hi_included: true };

    pub fn contains(&self, v: f64) -> bool {
        v >= self.lo && (v < self.hi || (self.hi_included && v == self.hi))
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.hi_included {
            write!(f, "{}..={}", self.lo, self.hi)
        } else {
            write!(f, "[{}, {})", self.lo, self.hi)
        }
    }
}

/// A parameter of an agent spec out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{param}` {reason}")]
pub struct SpecError {
    pub param: &'static str,
    pub reason: String,
}

/// A parameter that could not be set: no such name or type, or out of
/// range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetError {
    #[error(transparent)]
    Path(#[from] toml_path::PathError),
    #[error(transparent)]
    Range(#[from] SpecError),
}

/// Test support (for the tests of every crate that generates a table a
/// doc carries): asserts that `docs/<file>` holds `table` between the
/// markers `<!-- <marker>:begin -->` and `<!-- <marker>:end -->`;
/// `UPDATE_DOCS=1` rewrites it instead.
#[doc(hidden)]
pub fn docs_carry_table(file: &str, marker: &str, table: &str, test: &str) {
    let path = format!("{}/../docs/{file}", env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(&path).expect("the doc");
    let (begin, end) = (format!("<!-- {marker}:begin -->\n"), format!("<!-- {marker}:end -->"));
    let (a, b) = (doc.find(&begin).expect("begin marker") + begin.len(), doc.find(&end).expect("end marker"));
    if std::env::var_os("UPDATE_DOCS").is_some() {
        std::fs::write(&path, format!("{}{table}{}", &doc[..a], &doc[b..])).expect("write");
        return;
    }
    assert_eq!(&doc[a..b], table, "docs/{file} is stale: UPDATE_DOCS=1 cargo test {test}");
}
