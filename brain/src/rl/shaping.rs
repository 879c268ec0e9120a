//! The reward transformations of the RL baselines: pure functions of the
//! rewards the observation carries (the agent's own and, when the manifest
//! shares them, the others').

/// Prosocial (Peysakhovich & Lerer 2018): the group's mean reward.
pub fn prosocial(own: f32, others: &[f32]) -> f32 {
    (own + others.iter().sum::<f32>()) / (1 + others.len()) as f32
}

/// Inequity aversion (Hughes et al. 2018) over smoothed rewards `e`:
/// `r − α/(N−1)·Σ_j max(e_j − e_i, 0) − β/(N−1)·Σ_j max(e_i − e_j, 0)`.
pub fn inequity_averse(r: f32, e_own: f32, e_others: &[f32], alpha: f32, beta: f32) -> f32 {
    if e_others.is_empty() {
        return r;
    }
    let n1 = e_others.len() as f32;
    let behind: f32 = e_others.iter().map(|e| (e - e_own).max(0.0)).sum();
    let ahead: f32 = e_others.iter().map(|e| (e_own - e).max(0.0)).sum();
    r - alpha / n1 * behind - beta / n1 * ahead
}

/// The temporally smoothed rewards of every player, `e ← γλ·e + r`
/// (Hughes et al. 2018), reset at each episode's start [ours: their traces
/// run within an episode too].
#[derive(Debug, Clone, Default)]
pub struct Smoothed {
    decay: f32,
    own: f32,
    /// (slot, trace), in the order the slots were first seen.
    others: Vec<(u8, f32)>,
}

impl Smoothed {
    pub fn new(decay: f32) -> Smoothed {
        Smoothed { decay, own: 0.0, others: Vec::new() }
    }

    pub fn reset(&mut self) {
        self.own = 0.0;
        self.others.clear();
    }

    /// Folds in one step's rewards; a slot whose reward is missing this step
    /// decays as if it got 0.
    pub fn update(&mut self, own: f32, others: impl Iterator<Item = (u8, f32)>) {
        self.own = self.decay * self.own + own;
        for (_, e) in &mut self.others {
            *e *= self.decay;
        }
        for (slot, r) in others {
            match self.others.iter_mut().find(|(s, _)| *s == slot) {
                Some((_, e)) => *e += r,
                None => self.others.push((slot, r)),
            }
        }
    }

    pub fn own(&self) -> f32 {
        self.own
    }

    pub fn others(&self) -> impl Iterator<Item = f32> + '_ {
        self.others.iter().map(|(_, e)| *e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prosocial_is_the_group_mean() {
        // the remover of a drift alone: +6 − 4 = 2, the two others +6
        assert_eq!(prosocial(2.0, &[6.0, 6.0]), 14.0 / 3.0);
        assert_eq!(prosocial(-1.0, &[]), -1.0);
    }

    #[test]
    fn inequity_aversion_on_hand_computed_examples() {
        // behind one player by 4, ahead of one by 2: 2 − 5/2·4 − 0.05/2·2
        let r = inequity_averse(2.0, 2.0, &[6.0, 0.0], 5.0, 0.05);
        assert!((r - (2.0 - 10.0 - 0.05)).abs() < 1e-6, "{r}");
        // equal: unchanged
        assert_eq!(inequity_averse(6.0, 6.0, &[6.0, 6.0], 5.0, 0.05), 6.0);
        // only ahead: the small β penalty
        let r = inequity_averse(6.0, 6.0, &[2.0], 5.0, 0.05);
        assert!((r - (6.0 - 0.05 * 4.0)).abs() < 1e-6, "{r}");
    }

    #[test]
    fn smoothing_decays_and_accumulates() {
        let mut s = Smoothed::new(0.5);
        s.update(2.0, [(1, 6.0)].into_iter());
        s.update(0.0, [(1, 0.0), (2, 4.0)].into_iter());
        assert_eq!(s.own(), 1.0);
        assert_eq!(s.others().collect::<Vec<_>>(), vec![3.0, 4.0]);
        s.reset();
        assert_eq!((s.own(), s.others().count()), (0.0, 0));
    }
}
