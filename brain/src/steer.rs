//! Walking straight to a cell: the shortest-path move on an empty grid.

use protocol::{Act, Cell};

/// The move that brings `from` one step closer to `to`: along the axis
/// with the larger gap first (x on a tie); `Stay` when already there.
pub fn toward(from: Cell, to: Cell) -> Act {
    let dx = i16::from(to.x) - i16::from(from.x);
    let dy = i16::from(to.y) - i16::from(from.y);
    if dx == 0 && dy == 0 {
        Act::Stay
    } else if dx.abs() >= dy.abs() {
        if dx > 0 {
            Act::Right
        } else {
            Act::Left
        }
    } else if dy > 0 {
        Act::Down
    } else {
        Act::Up
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::Size;

    #[test]
    fn reaches_any_target_in_manhattan_steps() {
        let size = Size::new(7, 7);
        for from in size.iter() {
            for to in size.iter() {
                let mut at = from;
                for _ in 0..from.manhattan(to) {
                    at = at.step(toward(at, to), size);
                }
                assert_eq!(at, to);
                assert_eq!(toward(at, to), Act::Stay);
            }
        }
    }
}
