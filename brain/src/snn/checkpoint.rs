//! Saving and restoring what a spiking brain learned, so a helper trained in
//! one session can be tested in another (the deception test trains first,
//! then meets the deceiver): the learned weights of both modules, the
//! calibration, and the dopamine prediction P. The random stream is not
//! saved: a restored brain draws from its new session's seed.
//!
//! File format: `EMPBRAIN`, a little-endian u16 format version, then the
//! postcard encoding of [`Checkpoint`].

use super::empathy::EmpathyState;
use crate::RestoreError;
use params::brain_config::SnnConfig;
use serde::{Deserialize, Serialize};

const MAGIC: &[u8; 8] = b"EMPBRAIN";
/// Bump when [`Checkpoint`] changes.
pub const FORMAT: u16 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub cfg: SnnConfig,
    pub empathy: Option<f32>,
    pub defence: bool,
    pub learned: Option<EmpathyState>,
    pub decision_w: Vec<f32>,
    pub calibrated: bool,
}

pub fn encode(c: &Checkpoint) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&FORMAT.to_le_bytes());
    match postcard::to_extend(c, out) {
        Ok(v) => v,
        Err(e) => unreachable!("a checkpoint is plain data: {e}"),
    }
}

pub fn decode(bytes: &[u8]) -> Result<Checkpoint, RestoreError> {
    let rest = bytes.strip_prefix(MAGIC.as_slice()).ok_or(RestoreError::NotACheckpoint)?;
    let (v, body) = rest.split_at_checked(2).ok_or(RestoreError::Truncated)?;
    let version = u16::from_le_bytes([v[0], v[1]]);
    if version != FORMAT {
        return Err(RestoreError::Format { found: version, reads: FORMAT });
    }
    let (c, tail): (Checkpoint, _) = postcard::take_from_bytes(body).map_err(RestoreError::Malformed)?;
    if !tail.is_empty() {
        return Err(RestoreError::Trailing(tail.len()));
    }
    Ok(c)
}
