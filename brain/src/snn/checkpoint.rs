//! Saving and restoring what a spiking brain learned, so a helper trained in
//! one session can be tested in another (the deception test trains first,
//! then meets the deceiver): the learned weights of both modules, the
//! calibration, and the dopamine prediction P. The random stream is not
//! saved: a restored brain draws from its new session's seed.
//!
//! File format: `EMPBRAIN`, a little-endian u16 format version, the
//! postcard encoding of [`Checkpoint`], then (format 2 on) the first 16
//! bytes of the SHA3-256 of everything before it, so a damaged file is
//! refused rather than loaded as other weights. Format 3 added the learned
//! trust's weights; formats 1 (no checksum) and 2 (no trust) are still
//! read.

use super::empathy::EmpathyState;
use crate::RestoreError;
use params::brain_config::SnnConfig;
use serde::{Deserialize, Serialize};

const MAGIC: &[u8; 8] = b"EMPBRAIN";
/// Bump when [`Checkpoint`] or the framing changes.
pub const FORMAT: u16 = 3;

/// The bytes of the checksum that ends a format-2 file.
const SUM: usize = 16;

fn checksum(bytes: &[u8]) -> [u8; SUM] {
    use sha3::Digest as _;
    let full = sha3::Sha3_256::digest(bytes);
    let mut out = [0u8; SUM];
    out.copy_from_slice(&full[..SUM]);
    out
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub cfg: SnnConfig,
    pub empathy: Option<f32>,
    pub defence: bool,
    pub learned: Option<EmpathyState>,
    pub decision_w: Vec<f32>,
    pub calibrated: bool,
    /// The learned trust's weight per other, by slot (`empathic --trust`).
    pub trust: Option<Vec<(u8, f32)>>,
}

/// Formats 1 and 2: [`Checkpoint`] before the trust.
#[derive(Deserialize)]
struct Before3 {
    cfg: SnnConfig,
    empathy: Option<f32>,
    defence: bool,
    learned: Option<EmpathyState>,
    decision_w: Vec<f32>,
    calibrated: bool,
}

pub fn encode(c: &Checkpoint) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&FORMAT.to_le_bytes());
    let mut out = match postcard::to_extend(c, out) {
        Ok(v) => v,
        Err(e) => unreachable!("a checkpoint is plain data: {e}"),
    };
    let sum = checksum(&out);
    out.extend_from_slice(&sum);
    out
}

pub fn decode(bytes: &[u8]) -> Result<Checkpoint, RestoreError> {
    let rest = bytes.strip_prefix(MAGIC.as_slice()).ok_or(RestoreError::NotACheckpoint)?;
    let (v, body) = rest.split_at_checked(2).ok_or(RestoreError::Truncated)?;
    let version = u16::from_le_bytes([v[0], v[1]]);
    let body = match version {
        1 => body,
        2 | FORMAT => {
            let (signed, sum) =
                bytes.split_at_checked(bytes.len().saturating_sub(SUM)).ok_or(RestoreError::Truncated)?;
            if body.len() < SUM {
                return Err(RestoreError::Truncated);
            }
            if checksum(signed) != sum {
                return Err(RestoreError::Damaged);
            }
            &body[..body.len() - SUM]
        }
        _ => return Err(RestoreError::Format { found: version, reads: FORMAT }),
    };
    let (c, tail) = if version == FORMAT {
        postcard::take_from_bytes::<Checkpoint>(body).map_err(RestoreError::Malformed)?
    } else {
        let (b, tail) = postcard::take_from_bytes::<Before3>(body).map_err(RestoreError::Malformed)?;
        let c = Checkpoint {
            cfg: b.cfg,
            empathy: b.empathy,
            defence: b.defence,
            learned: b.learned,
            decision_w: b.decision_w,
            calibrated: b.calibrated,
            trust: None,
        };
        (c, tail)
    };
    if !tail.is_empty() {
        return Err(RestoreError::Trailing(tail.len()));
    }
    Ok(c)
}
