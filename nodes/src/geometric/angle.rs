//! The angle cut for one patch in one round.
//!
//! A patch's angle variation lives on its side edges: the step between the print directions of
//! two faces of one chain is an angle at the side edge they share ([`Work::alpha`]), and every
//! side edge between two consecutive strips carries one chain's step. So a chain's A is the sum
//! of the steps at the stack boundaries it crosses, and a stack cut at a boundary removes that
//! boundary's steps from every chain.
//!
//! - [`Strategy::Paper`]: k = ⌈A_max / γ⌉ stack cuts at equal quad counts along the chain of
//!   A_max (k cuts, k + 1 parts: the paper's rule read literally), each moved to the nearest
//!   boundary the other side has not cut.
//! - [`Strategy::Greedy`]: one sweep over the boundaries in stack order, keeping per chain the
//!   angle accumulated since the last cut; where some chain would pass γ at boundary i, cut at
//!   the last free boundary up to i (i itself when free: a step larger than γ is always cut
//!   exactly there, which removes it). On a stack this is the fewest pieces possible (each
//!   piece is as long as it can be), and it can be fewer than ⌈A_max / γ⌉. The cuts are then
//!   balanced: the same number of cuts, placed by the sweep at the smallest threshold that
//!   needs no more, so the angle is shared evenly between the pieces.
//!
//! A step larger than γ at a boundary the other side has cut can never be removed; the patch
//! is reported blocked with no refinement offered.

use super::pca::within;
use super::size::equidistant_boundaries;
use super::work::{View, Work};
use super::{parts_needed, Block, BlockKind, Outcome, Strategy};
use crate::mesh::Family;

/// Per stack boundary, each of its edges' (chain, step angle).
fn boundary_steps(w: &Work, view: &View) -> Vec<Vec<(u32, f64)>> {
    let mesh = &*w.mesh;
    view.boundaries
        .iter()
        .map(|edges| {
            edges
                .iter()
                .map(|&e| {
                    let (h, _) = mesh.edge_half_edges(e);
                    (view.chain_of[view.local(mesh.face(h))], w.alpha[e as usize])
                })
                .collect()
        })
        .collect()
}

/// The greedy sweep with threshold `t` (see the module docs): the boundaries to cut, and
/// whether every piece it leaves is within `t` (false when some run of boundaries the other side
/// has cut accumulates more than `t`; the next round then reports that piece).
fn sweep(steps: &[Vec<(u32, f64)>], blocked: &[bool], t: f64, n_chains: usize) -> (Vec<usize>, bool) {
    let nb = steps.len();
    let mut acc = vec![0.0f64; n_chains];
    let mut touched: Vec<u32> = Vec::new();
    let add = |acc: &mut Vec<f64>, touched: &mut Vec<u32>, i: usize| {
        for &(c, x) in &steps[i] {
            if acc[c as usize] == 0.0 {
                touched.push(c);
            }
            acc[c as usize] += x;
        }
    };
    let reset = |acc: &mut Vec<f64>, touched: &mut Vec<u32>| {
        for c in touched.drain(..) {
            acc[c as usize] = 0.0;
        }
    };
    let mut cuts = Vec::new();
    let mut clean = true;
    let (mut a, mut i) = (0usize, 0usize);
    while i < nb {
        let exceeds = steps[i].iter().any(|&(c, x)| !within(acc[c as usize] + x, t));
        if !exceeds {
            add(&mut acc, &mut touched, i);
            i += 1;
            continue;
        }
        match (a..=i).rev().find(|&j| !blocked[j]) {
            Some(j) => {
                cuts.push(j);
                reset(&mut acc, &mut touched);
                a = j + 1;
                for k in a..i {
                    add(&mut acc, &mut touched, k);
                }
                if j == i {
                    i += 1;
                }
            }
            None => {
                clean = false;
                match (i + 1..nb).find(|&j| !blocked[j]) {
                    Some(j) => {
                        cuts.push(j);
                        reset(&mut acc, &mut touched);
                        a = j + 1;
                        i = j + 1;
                    }
                    None => break,
                }
            }
        }
    }
    (cuts, clean)
}

/// The greedy cuts for γ, balanced: as few as the sweep at γ needs, placed by the sweep at the
/// smallest threshold that needs no more (bisection), so the pieces share the angle evenly
/// instead of the last one getting the rest.
fn balanced_sweep(steps: &[Vec<(u32, f64)>], blocked: &[bool], gamma: f64, n_chains: usize) -> Vec<usize> {
    let (cuts, clean) = sweep(steps, blocked, gamma, n_chains);
    if !clean || cuts.is_empty() {
        return cuts;
    }
    let largest_step =
        steps.iter().zip(blocked).filter(|(_, &b)| b).flat_map(|(s, _)| s.iter().map(|x| x.1)).fold(0.0f64, f64::max);
    let (mut lo, mut hi) = (largest_step.min(gamma), gamma);
    let mut best = cuts;
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        let (c, ok) = sweep(steps, blocked, mid, n_chains);
        if ok && c.len() <= best.len() {
            best = c;
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-6 * gamma {
            break;
        }
    }
    best
}

/// One round of the angle cut on one patch.
pub(crate) fn angle_patch(w: &mut Work, side: Family, faces: &[u32], gamma: f64, strategy: Strategy) -> Outcome {
    let view = w.view(side, faces);
    let angles: Vec<f64> = view.chains.iter().map(|c| w.chain_angle(c)).collect();
    let (c_max, a_max) =
        angles.iter().copied().enumerate().fold((0, 0.0f64), |best, (i, a)| if a > best.1 { (i, a) } else { best });
    if within(a_max, gamma) {
        return Outcome::Fits;
    }
    let block = |why: String, refine_helps: bool| {
        Outcome::Blocked(Block {
            side,
            first_face: faces[0],
            faces: faces.len(),
            what: BlockKind::Angle { a_max_deg: a_max, gamma_deg: gamma },
            why,
            refine_helps,
        })
    };
    if view.stack.is_none() {
        return block("its strips do not stack in a simple path".into(), false);
    }
    let steps = boundary_steps(w, &view);
    if let Some((i, step)) = (0..steps.len())
        .filter(|&i| view.blocked[i])
        .find_map(|i| steps[i].iter().map(|s| s.1).find(|&x| !within(x, gamma)).map(|x| (i, x)))
    {
        return block(
            format!(
                "a single step of {step:.1}° between its strips {i} and {} lies on a line the other side has cut",
                i + 1
            ),
            false,
        );
    }
    let cuts = match strategy {
        Strategy::Paper => equidistant_boundaries(w, &view, c_max, parts_needed(a_max, gamma)),
        Strategy::Greedy => balanced_sweep(&steps, &view.blocked, gamma, view.chains.len()),
    };
    let lines: Vec<Vec<u32>> = cuts.iter().map(|&b| view.boundaries[b].clone()).collect();
    if lines.is_empty() {
        return block("every boundary between its strips is cut on the other side".into(), true);
    }
    if w.try_cut_all_or_each(side, faces, &lines) {
        Outcome::Cut
    } else {
        block("no cut between its strips keeps its parts simple stacks".into(), true)
    }
}
