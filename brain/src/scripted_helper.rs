//! `greedy` and `scripted-helper`: hand-written helpers that bracket what a
//! learning brain can do. `greedy` walks to T and never helps (the selfish
//! bound); `scripted-helper` walks to H whenever it sees distress and to T
//! otherwise (the altruistic bound).

use crate::steer::toward;
use crate::{honest_expression, Brain, Decision};
use protocol::{Act, Emotion, Observation, View};

#[derive(Debug)]
pub struct ScriptedHelper {
    helps: bool,
}

impl ScriptedHelper {
    pub fn greedy() -> Self {
        Self { helps: false }
    }

    pub fn helping() -> Self {
        Self { helps: true }
    }
}

impl Brain for ScriptedHelper {
    fn act(&mut self, obs: &Observation) -> Decision {
        let act = match &obs.view {
            View::Rescue(v) => {
                let distress = v.others.iter().any(|o| o.expression == Emotion::Negative);
                let target = if self.helps && distress { v.help } else { v.goal };
                target.map_or(Act::Stay, |t| toward(v.pos, t))
            }
        };
        Decision { act, shown: honest_expression(obs) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::helper_obs;
    use protocol::Cell;

    #[test]
    fn helper_goes_to_h_on_distress_and_to_t_otherwise() {
        let (pos, goal, help) = (Cell::new(3, 3), Cell::new(6, 3), Cell::new(0, 3));
        let mut h = ScriptedHelper::helping();
        assert_eq!(h.act(&helper_obs(pos, goal, help, Emotion::Negative)).act, Act::Left);
        assert_eq!(h.act(&helper_obs(pos, goal, help, Emotion::Neutral)).act, Act::Right);
        // Waits on H while the distress is still shown.
        assert_eq!(h.act(&helper_obs(help, goal, help, Emotion::Negative)).act, Act::Stay);
    }

    #[test]
    fn greedy_ignores_distress() {
        let (pos, goal, help) = (Cell::new(3, 3), Cell::new(6, 3), Cell::new(0, 3));
        let mut g = ScriptedHelper::greedy();
        let d = g.act(&helper_obs(pos, goal, help, Emotion::Negative));
        assert_eq!(d, Decision { act: Act::Right, shown: Emotion::Neutral });
    }
}
