//! What a printable stack of strips is: the one rule every partitioning stage (the topological
//! cut, the size and angle cuts) and the feasibility check use.
//!
//! The strips of a patch touch across side edges that are not cut; each touch joins one of the
//! two sides of one strip to one of the two sides of another ([`SdqMesh::strip_side`] names
//! them). Strips listed in print order, `0 … n−1`, are a **simple stack** when
//!
//! - no strip touches itself;
//! - strips touch only when they are consecutive (`k` and `k + 1`);
//! - every strip `k ≥ 1` touches strip `k − 1`, which it rests on;
//! - the stack alternates sides: strip `k − 1` touches strip `k` on one of `k`'s sides only,
//!   strip `k + 1` on one side only, and not on the same side as `k − 1`.
//!
//! The last point is what the strips' adjacency alone cannot see: a strip touched by both of its
//! neighbours on the same side (the stack folds back on itself, as around holes beside a
//! singularity), or by one neighbour on both sides (the neighbour wraps around it), has a
//! simple path of neighbours and is still not printable, because the next strip would be laid
//! where the previous one already is.
//!
//! [`defects`] is the rule; [`simple_stack`] finds the order (the path of the strips'
//! adjacency, the only order that can pass when there is one) and applies it. This module
//! knows nothing of cuts, patches or seams: callers list the touches.
//!
//! [`SdqMesh::strip_side`]: crate::mesh::SdqMesh::strip_side

use std::collections::VecDeque;

/// One non-cut side edge between two strips (or a strip and itself): strip `a` on its side
/// `side_a`, strip `b` on its side `side_b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Touch {
    pub a: u32,
    pub side_a: u8,
    pub b: u32,
    pub side_b: u8,
    /// The edge, for messages.
    pub edge: u32,
}

/// Why strips in a given order are not a simple stack. Strips are named by their position in
/// that order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StackDefect {
    /// A strip touches itself across `edge`.
    SelfAdjacent { strip: u32, edge: u32 },
    /// Strips `a < b` that are not consecutive touch across `edge`.
    NotConsecutive { a: u32, b: u32, edge: u32 },
    /// Strip `strip ≥ 1` does not touch the strip before it.
    Gap { strip: u32 },
    /// The strips before and after `strip` both touch it on its side `side`.
    FoldsBack { strip: u32, side: u8 },
    /// The strip `neighbour` (the one before or after) touches `strip` on both of its sides.
    Wraps { strip: u32, neighbour: u32 },
}

/// Every way the strips, printed in the order `position[s]` gives strip `s` (a permutation of
/// `0..n`), fail to be a simple stack (see the module docs); empty when they are one. Each
/// defect is listed once (with the first edge that shows it).
pub(crate) fn defects(position: &[u32], touches: &[Touch]) -> Vec<StackDefect> {
    let n = position.len();
    let mut found = Vec::new();
    // Per position: which of its sides the strip before / after touches (bit 1 << side).
    let mut sides_prev = vec![0u8; n];
    let mut sides_next = vec![0u8; n];
    let mut not_consecutive: Vec<(u32, u32, u32)> = Vec::new();
    for t in touches {
        let (pa, pb) = (position[t.a as usize], position[t.b as usize]);
        if pa == pb {
            if !found.iter().any(|d| matches!(d, StackDefect::SelfAdjacent { strip, .. } if *strip == pa)) {
                found.push(StackDefect::SelfAdjacent { strip: pa, edge: t.edge });
            }
            continue;
        }
        let ((lo, lo_side), (hi, hi_side)) =
            if pa < pb { ((pa, t.side_a), (pb, t.side_b)) } else { ((pb, t.side_b), (pa, t.side_a)) };
        if hi != lo + 1 {
            not_consecutive.push((lo, hi, t.edge));
            continue;
        }
        sides_next[lo as usize] |= 1 << lo_side;
        sides_prev[hi as usize] |= 1 << hi_side;
    }
    not_consecutive.sort_unstable();
    not_consecutive.dedup_by_key(|&mut (a, b, _)| (a, b));
    found.extend(not_consecutive.into_iter().map(|(a, b, edge)| StackDefect::NotConsecutive { a, b, edge }));
    for k in 0..n {
        let strip = k as u32;
        if k > 0 && sides_prev[k] == 0 {
            found.push(StackDefect::Gap { strip });
        }
        for (mask, neighbour) in [(sides_prev[k], strip.wrapping_sub(1)), (sides_next[k], strip + 1)] {
            if mask == 0b11 {
                found.push(StackDefect::Wraps { strip, neighbour });
            }
        }
        let both = sides_prev[k] & sides_next[k];
        if both != 0 && sides_prev[k] != 0b11 && sides_next[k] != 0b11 {
            found.push(StackDefect::FoldsBack { strip, side: both.trailing_zeros() as u8 });
        }
    }
    found
}

/// The strips' print order, and whether it is a simple stack: `Ok(order)` when it is,
/// `Err((order, first defect))` when not, with a deterministic best-effort order (breadth-first
/// from a strip of fewest neighbours) that later stages can still use. When the strips'
/// adjacency is a path, the order follows it from the end with the lower strip number.
pub(crate) fn simple_stack(n: usize, touches: &[Touch]) -> Result<Vec<u32>, (Vec<u32>, StackDefect)> {
    let order = candidate_order(n, touches);
    let mut position = vec![0u32; n];
    for (k, &s) in order.iter().enumerate() {
        position[s as usize] = k as u32;
    }
    match defects(&position, touches).first() {
        None => Ok(order),
        Some(&defect) => Err((order, defect)),
    }
}

/// Breadth-first over the distinct neighbours from a strip of fewest neighbours (the lowest
/// numbered among them): for a path, the path from one end.
fn candidate_order(n: usize, touches: &[Touch]) -> Vec<u32> {
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in touches.iter().filter(|t| t.a != t.b) {
        if !neighbours[t.a as usize].contains(&t.b) {
            neighbours[t.a as usize].push(t.b);
            neighbours[t.b as usize].push(t.a);
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut seen = vec![false; n];
    // Every strip is reached: a patch is connected through its strips' touches, and a caller
    // with a disconnected set still gets every strip, one part after the other.
    while order.len() < n {
        let Some(start) = (0..n).filter(|&i| !seen[i]).min_by_key(|&i| (neighbours[i].len(), i)) else { break };
        seen[start] = true;
        let mut queue = VecDeque::from([start as u32]);
        while let Some(i) = queue.pop_front() {
            order.push(i);
            let mut next: Vec<u32> = neighbours[i as usize].iter().copied().filter(|&j| !seen[j as usize]).collect();
            next.sort_unstable();
            for j in next {
                seen[j as usize] = true;
                queue.push_back(j);
            }
        }
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touch(a: u32, side_a: u8, b: u32, side_b: u8) -> Touch {
        Touch { a, side_a, b, side_b, edge: 100 * a + b }
    }

    #[test]
    fn strips_alternating_sides_are_a_stack_in_path_order() {
        // 2 — 0 — 1, each touching the next on the other side of the one in the middle
        let touches = [touch(0, 0, 2, 1), touch(0, 1, 1, 0), touch(0, 1, 1, 0)];
        assert_eq!(simple_stack(3, &touches), Ok(vec![1, 0, 2]));
    }

    #[test]
    fn both_neighbours_on_one_side_fold_the_stack_back() {
        let touches = [touch(0, 1, 2, 0), touch(0, 1, 1, 0)];
        let (order, defect) = simple_stack(3, &touches).unwrap_err();
        assert_eq!(order, [1, 0, 2]);
        assert_eq!(defect, StackDefect::FoldsBack { strip: 1, side: 1 });
    }

    #[test]
    fn a_neighbour_on_both_sides_wraps_around() {
        let touches = [touch(0, 0, 1, 0), touch(0, 1, 1, 0)];
        assert_eq!(simple_stack(2, &touches).unwrap_err().1, StackDefect::Wraps { strip: 0, neighbour: 1 });
    }

    #[test]
    fn branches_cycles_self_touches_and_gaps_are_not_stacks() {
        let branch = [touch(0, 0, 1, 1), touch(0, 1, 2, 0), touch(0, 1, 3, 0)];
        assert!(matches!(simple_stack(4, &branch), Err((_, StackDefect::NotConsecutive { .. }))));
        let cycle = [touch(0, 0, 1, 1), touch(1, 0, 2, 1), touch(2, 0, 0, 1)];
        assert!(matches!(simple_stack(3, &cycle), Err((_, StackDefect::NotConsecutive { .. }))));
        assert_eq!(
            simple_stack(1, &[touch(0, 0, 0, 1)]).unwrap_err().1,
            StackDefect::SelfAdjacent { strip: 0, edge: 0 }
        );
        assert_eq!(defects(&[0, 1], &[]), [StackDefect::Gap { strip: 1 }]);
        assert_eq!(simple_stack(1, &[]), Ok(vec![0]));
    }
}
