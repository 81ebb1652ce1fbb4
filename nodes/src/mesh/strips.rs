//! Strip extraction: each family's maximal chains of quads joined through their rungs.
//!
//! A strip of family U crosses V-coloured edges (its rungs) and is bounded by U-coloured
//! polylines; mirror for V. Every face lies in exactly one strip of each family. Singular
//! vertices do not end strips (a strip only ends at a boundary rung). This module only
//! extracts strips from a built [`SdqMesh`]; it does not order them for printing.

use super::model::{face_he, opposite_he, SdqMesh, Strip, NO_TWIN};
use super::Family;

/// The strips of `family` and, per face, `[strip index, position in strip]`.
pub(crate) fn extract(mesh: &SdqMesh, family: Family) -> (Vec<Strip>, Vec<[u32; 2]>) {
    let rung_family = family.other();
    let n_f = mesh.faces.len();
    let twins = &mesh.twins;
    // The half-edge of face f we enter by: the strip runs along the face's lower-numbered edge
    // of the strip's own colour (position p), so it enters across rung p + 3 and leaves across
    // rung p + 1.
    let entry = |f: u32| -> u32 {
        let p = if mesh.edge_family[mesh.he_edge[(4 * f) as usize] as usize] == rung_family { 1 } else { 0 };
        4 * f + (p + 3) % 4
    };
    let mut face_strip = vec![[u32::MAX; 2]; n_f];
    let mut strips = Vec::new();
    for f0 in 0..n_f as u32 {
        if face_strip[f0 as usize][0] != u32::MAX {
            continue;
        }
        let back = entry(f0);
        // Walk backwards through `back` to the strip's end, or around to f0.
        let mut h = back;
        let mut closed = false;
        let mut steps = 0usize;
        loop {
            let t = twins[h as usize];
            if t == NO_TWIN {
                break;
            }
            if face_he(t) == f0 || steps > n_f {
                closed = true;
                break;
            }
            h = opposite_he(t);
            steps += 1;
        }
        // Now walk forwards. `h_in` is the rung half-edge of the current face we entered by.
        let (mut h_in, mut faces, mut rungs) = if closed {
            (back, Vec::new(), vec![mesh.he_edge[back as usize]])
        } else {
            (h, Vec::new(), vec![mesh.he_edge[h as usize]])
        };
        let s = strips.len() as u32;
        loop {
            let f = face_he(h_in);
            if face_strip[f as usize][0] != u32::MAX {
                // only reachable on a closed strip back at its start
                break;
            }
            face_strip[f as usize] = [s, faces.len() as u32];
            faces.push(f);
            let out = opposite_he(h_in);
            let t = twins[out as usize];
            if t == NO_TWIN {
                rungs.push(mesh.he_edge[out as usize]);
                break;
            }
            if face_he(t) == f0 && closed {
                break;
            }
            rungs.push(mesh.he_edge[out as usize]);
            h_in = t;
        }
        strips.push(Strip { faces, rungs, closed });
    }
    (strips, face_strip)
}
