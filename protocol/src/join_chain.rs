//! The nonces of one agent process's joins, as a hash chain, so the
//! env-server can tell a rejoin of the process that holds a slot from a
//! stranger's join under the same id, with no secret shared and nothing on
//! the wire but the join's nonce.
//!
//! A process draws a random seed and hashes it forward `LENGTH - 1` times;
//! it hands the links out backwards, so every nonce it sends is a preimage
//! of the ones it sent before: `step(later) == earlier`, or `step` applied a
//! few times. The env-server keeps the nonce of the join that seated a
//! holder. A later join under that id whose nonce hashes forward to it
//! within [`MAX_GAP`] steps comes from the same process (only it knows the
//! preimages), so it takes its slot back without the world key: this is
//! how an agent whose Welcome was lost, or whose reply timed out, gets its
//! own slot again. Anyone who reads a join sees one link, which hashes only
//! to the links already used. Each nonce is still fresh, so a Welcome's
//! proof (which covers it) cannot be replayed to another join.

use sha3::{Digest as _, Sha3_256};

/// A join nonce.
pub type Nonce = [u8; 16];

/// The links one chain holds: a process's joins past this many start a new
/// chain (its next rejoin then reads as another process's: `HolderAlive`
/// until the old token goes). Retries come at most five a second, so this is
/// over ten minutes of asking for a server.
pub const LENGTH: usize = 4096;

/// How many of a process's joins the env-server may have missed between the
/// one that seated it and the one that proves it the same (each costs one
/// hash to check).
pub const MAX_GAP: usize = 64;

/// One hash step: the next link of a chain is the previous one's preimage.
pub fn step(n: &Nonce) -> Nonce {
    let mut h = Sha3_256::new();
    h.update(b"empathy-join-chain\0");
    h.update(n);
    let full = h.finalize();
    let mut out = [0u8; 16];
    out.copy_from_slice(&full[..16]);
    out
}

/// Whether `later` was sent after `earlier` by the process that sent
/// `earlier`: hashing it forward 1..=[`MAX_GAP`] times gives `earlier`.
pub fn follows(earlier: &Nonce, later: &Nonce) -> bool {
    let mut n = *later;
    for _ in 0..MAX_GAP {
        n = step(&n);
        if &n == earlier {
            return true;
        }
    }
    false
}

/// The nonces a process hands out, each a preimage of the ones before.
/// (No `Debug`: the links are what proves the process.)
#[allow(missing_debug_implementations)]
pub struct JoinChain {
    /// `links[i + 1] == step(links[i])`; handed out from the end.
    links: Vec<Nonce>,
    fill: fn(&mut [u8]),
}

impl JoinChain {
    /// A chain seeded by `fill` (the OS's random source in an agent).
    pub fn new(fill: fn(&mut [u8])) -> JoinChain {
        let mut c = JoinChain { links: Vec::new(), fill };
        c.refill();
        c
    }

    fn refill(&mut self) {
        let mut seed = [0u8; 16];
        (self.fill)(&mut seed);
        self.links.clear();
        self.links.reserve(LENGTH);
        self.links.push(seed);
        for i in 1..LENGTH {
            let next = step(&self.links[i - 1]);
            self.links.push(next);
        }
    }

    /// The next join's nonce.
    pub fn next_nonce(&mut self) -> Nonce {
        match self.links.pop() {
            Some(n) => n,
            None => {
                self.refill();
                self.links.pop().unwrap_or_default()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counter(buf: &mut [u8]) {
        use std::sync::atomic::{AtomicU8, Ordering};
        static N: AtomicU8 = AtomicU8::new(1);
        buf.fill(N.fetch_add(1, Ordering::Relaxed));
    }

    #[test]
    fn each_nonce_proves_the_ones_before_and_none_after() {
        let mut c = JoinChain::new(counter);
        let a = c.next_nonce();
        let b = c.next_nonce();
        let gap: Vec<Nonce> = (0..MAX_GAP - 1).map(|_| c.next_nonce()).collect();
        let last = gap[gap.len() - 1];
        assert!(follows(&a, &b));
        // Up to MAX_GAP missed joins apart, and no further.
        assert!(follows(&a, &last), "{} steps", MAX_GAP);
        let beyond = c.next_nonce();
        assert!(follows(&b, &beyond));
        assert!(!follows(&a, &beyond));
        // Never backwards, never itself, never another chain's.
        assert!(!follows(&b, &a));
        assert!(!follows(&a, &a));
        let mut other = JoinChain::new(counter);
        assert!(!follows(&a, &other.next_nonce()));
        assert_ne!(a, b);
    }

    #[test]
    fn a_used_up_chain_starts_another() {
        let mut c = JoinChain::new(counter);
        let first = c.next_nonce();
        let mut last = first;
        for _ in 1..LENGTH {
            last = c.next_nonce();
        }
        let fresh = c.next_nonce();
        assert!(!follows(&last, &fresh));
        assert_ne!(fresh, first);
    }
}
