//! The assembly sheet: in which order to put the printed pieces together, and where to drill
//! the screws (the paper's Section 4.3, "Ribs and connections": one piece of each side per step,
//! alternating, so that each new piece is half attached to the existing structure).
//!
//! **Overlap.** A U piece and a V piece overlap where they print the same mesh faces (their
//! printed faces: the V side's tolerance gaps do not count); the overlap is the area of those
//! faces on the mid surface (mm²). Two pieces of one side never overlap.
//!
//! **Order.** The first two pieces are the U–V pair with the largest overlap (U first). Then,
//! alternately from the other side than the last piece placed, the next piece is the one of
//! that side, not yet placed, that overlaps most with the pieces already placed (ties: more
//! screws into the placed pieces, then the lower index). When one side has no piece left, the
//! rest of the other side follows by the same rule. Pieces `2k − 1` and `2k` form step `k`.
//! For every piece the sheet gives its overlap with what is placed, its overlap with all pieces
//! of the other side, and the share of the two (the paper's "half attached": ≈ 50 % for the
//! pieces in the middle of the order).
//!
//! **Screws.** A screw point ([`ScrewPoint`](crate::fab::ScrewPoint)) joins a U piece and a V
//! piece; it is drilled once both are placed, so it is listed with the later of the two.
//! Positions are on the mid surface in model coordinates (mm), axes the surface normal there.
//!
//! This module only orders and writes: it does not check that pieces can be put on from a
//! direction without collisions.

use std::fmt::Write as _;

use crate::fab::FabricatedPieces;
use crate::mesh::Family;

/// One placed piece.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AssemblyStep {
    /// 1-based position in the order.
    pub position: usize,
    /// 1-based step (two pieces per step).
    pub step: usize,
    /// Index into the stage's pieces.
    pub piece: usize,
    pub side: Family,
    /// Pieces already placed that this one overlaps: `(piece, overlap mm², screws)`.
    pub attaches_to: Vec<(usize, f64, u32)>,
    pub overlap_with_placed_mm2: f64,
    pub overlap_total_mm2: f64,
    /// Screw points (indices into the stage's screws) drilled once this piece is placed.
    pub screws: Vec<u32>,
}

impl AssemblyStep {
    /// Overlap with the placed pieces over the overlap with all pieces of the other side.
    pub fn attached_share(&self) -> f64 {
        if self.overlap_total_mm2 > 0.0 {
            self.overlap_with_placed_mm2 / self.overlap_total_mm2
        } else {
            0.0
        }
    }
}

/// The order and the pairwise overlaps it was chosen from.
#[derive(Clone, Debug, PartialEq)]
pub struct AssemblyOrder {
    pub steps: Vec<AssemblyStep>,
    /// `overlap_mm2[i][j]`: area printed by both piece i and piece j.
    pub overlap_mm2: Vec<Vec<f64>>,
    /// `screws[i][j]`: screw points joining pieces i and j.
    pub screws: Vec<Vec<u32>>,
}

fn intersect_area(a: &[u32], b: &[u32], area: &[f64]) -> f64 {
    let (mut i, mut j, mut s) = (0, 0, 0.0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                s += area[a[i] as usize];
                i += 1;
                j += 1;
            }
        }
    }
    s
}

/// The assembly order (module docs).
pub fn assembly_order(stage: &FabricatedPieces) -> AssemblyOrder {
    let mesh = &stage.mesh;
    let area: Vec<f64> = mesh
        .faces
        .iter()
        .map(|f| {
            let p = f.map(|v| mesh.positions[v as usize]);
            0.5 * (p[2] - p[0]).cross(p[3] - p[1]).length()
        })
        .collect();
    let n = stage.pieces.len();
    let printed: Vec<Vec<u32>> = stage.pieces.iter().map(|p| p.printed_faces()).collect();
    let mut overlap = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in i + 1..n {
            if stage.pieces[i].side != stage.pieces[j].side {
                let a = intersect_area(&printed[i], &printed[j], &area);
                overlap[i][j] = a;
                overlap[j][i] = a;
            }
        }
    }
    let mut screws = vec![vec![0u32; n]; n];
    for s in &stage.screws {
        let [a, b] = s.pieces.map(|x| x as usize);
        if a < n && b < n && a != b {
            screws[a][b] += 1;
            screws[b][a] += 1;
        }
    }
    let mut placed: Vec<usize> = Vec::with_capacity(n);
    let mut is_placed = vec![false; n];
    // The first pair.
    let mut best: Option<(f64, usize, usize)> = None;
    for u in (0..n).filter(|&i| stage.pieces[i].side == Family::U) {
        for v in (0..n).filter(|&i| stage.pieces[i].side == Family::V) {
            if best.is_none_or(|(a, _, _)| overlap[u][v] > a) {
                best = Some((overlap[u][v], u, v));
            }
        }
    }
    match best {
        Some((_, u, v)) => {
            placed.extend([u, v]);
            is_placed[u] = true;
            is_placed[v] = true;
        }
        None if n > 0 => {
            placed.push(0);
            is_placed[0] = true;
        }
        None => {}
    }
    while placed.len() < n {
        let last_side = stage.pieces[*placed.last().expect("something is placed")].side;
        let want = last_side.other();
        let mut candidates: Vec<usize> = (0..n).filter(|&i| !is_placed[i] && stage.pieces[i].side == want).collect();
        if candidates.is_empty() {
            candidates = (0..n).filter(|&i| !is_placed[i]).collect();
        }
        let score = |c: usize| -> (f64, u32) {
            placed.iter().fold((0.0, 0), |(a, s), &p| (a + overlap[c][p], s + screws[c][p]))
        };
        let mut pick = candidates[0];
        let mut pick_score = score(pick);
        for &c in &candidates[1..] {
            let s = score(c);
            if s.0 > pick_score.0 || (s.0 == pick_score.0 && s.1 > pick_score.1) {
                pick = c;
                pick_score = s;
            }
        }
        placed.push(pick);
        is_placed[pick] = true;
    }
    // Steps.
    let mut position_of = vec![usize::MAX; n];
    for (k, &p) in placed.iter().enumerate() {
        position_of[p] = k;
    }
    let mut steps: Vec<AssemblyStep> = placed
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let attaches_to: Vec<(usize, f64, u32)> = placed[..k]
                .iter()
                .filter(|&&q| overlap[p][q] > 0.0 || screws[p][q] > 0)
                .map(|&q| (q, overlap[p][q], screws[p][q]))
                .collect();
            AssemblyStep {
                position: k + 1,
                step: k / 2 + 1,
                piece: p,
                side: stage.pieces[p].side,
                overlap_with_placed_mm2: attaches_to.iter().fold(0.0, |s, a| s + a.1),
                overlap_total_mm2: overlap[p].iter().fold(0.0, |s, a| s + a),
                attaches_to,
                screws: Vec::new(),
            }
        })
        .collect();
    for (i, s) in stage.screws.iter().enumerate() {
        let [a, b] = s.pieces.map(|x| x as usize);
        if a < n && b < n {
            let k = position_of[a].max(position_of[b]);
            steps[k].screws.push(i as u32);
        }
    }
    AssemblyOrder { steps, overlap_mm2: overlap, screws }
}

/// Fewest screws an overlapping U–V pair should have.
pub const MIN_SCREWS_PER_PAIR: u32 = 2;

impl AssemblyOrder {
    /// Overlapping pairs of pieces (indices, U first) joined by fewer than
    /// [`MIN_SCREWS_PER_PAIR`] screws, with their overlap (mm²) and screw count.
    pub fn under_screwed(&self, stage: &FabricatedPieces) -> Vec<(usize, usize, f64, u32)> {
        let n = self.screws.len();
        let mut out = Vec::new();
        for a in 0..n {
            for b in 0..n {
                let (pa, pb) = (&stage.pieces[a], &stage.pieces[b]);
                if pa.side == Family::U
                    && pb.side == Family::V
                    && self.overlap_mm2[a][b] > 0.0
                    && self.screws[a][b] < MIN_SCREWS_PER_PAIR
                {
                    out.push((a, b, self.overlap_mm2[a][b], self.screws[a][b]));
                }
            }
        }
        out
    }
}

fn r3(v: glam::DVec3, decimals: usize) -> [f64; 3] {
    let f = 10f64.powi(decimals as i32);
    v.to_array().map(|x| (x * f).round() / f)
}

/// `assembly.json`: format `shellflow.assembly/1`.
pub fn assembly_json(stage: &FabricatedPieces, order: &AssemblyOrder, names: &[String]) -> Vec<u8> {
    let steps: Vec<serde_json::Value> = order
        .steps
        .iter()
        .map(|s| {
            serde_json::json!({
                "position": s.position,
                "step": s.step,
                "piece": names[s.piece],
                "index": s.piece,
                "side": s.side.name(),
                "patch": stage.pieces[s.piece].patch,
                "attaches_to": s.attaches_to.iter().map(|&(q, a, n)| serde_json::json!({
                    "piece": names[q], "overlap_mm2": (a * 10.0).round() / 10.0, "screws": n,
                })).collect::<Vec<_>>(),
                "overlap_with_placed_mm2": (s.overlap_with_placed_mm2 * 10.0).round() / 10.0,
                "overlap_total_mm2": (s.overlap_total_mm2 * 10.0).round() / 10.0,
                "attached_share": (s.attached_share() * 1000.0).round() / 1000.0,
                "screws": s.screws,
            })
        })
        .collect();
    let drilled_at: Vec<usize> = {
        let mut at = vec![0; stage.screws.len()];
        for s in &order.steps {
            for &i in &s.screws {
                at[i as usize] = s.position;
            }
        }
        at
    };
    let screws: Vec<serde_json::Value> = stage
        .screws
        .iter()
        .enumerate()
        .map(|(i, s)| {
            serde_json::json!({
                "id": i,
                "vertex": s.vertex,
                "position_mm": r3(s.position, 3),
                "axis": r3(s.axis, 6),
                "pieces": s.pieces.map(|p| names.get(p as usize).cloned().unwrap_or_default()),
                "drill_after_position": drilled_at[i],
            })
        })
        .collect();
    let doc = serde_json::json!({
        "format": "shellflow.assembly/1",
        "rule": "first the U-V pair that overlaps most; then alternately a piece of the other side, the one that overlaps most with the pieces placed",
        "units": "mm, model coordinates",
        "order": steps,
        "screws": screws,
        "min_screws_per_pair": MIN_SCREWS_PER_PAIR,
        "pairs_with_fewer_screws": order.under_screwed(stage).iter().map(|&(a, b, area, n)| serde_json::json!({
            "pieces": [names[a], names[b]], "overlap_mm2": (area * 10.0).round() / 10.0, "screws": n,
        })).collect::<Vec<_>>(),
    });
    let mut s = serde_json::to_string_pretty(&doc).expect("the assembly serializes");
    s.push('\n');
    s.into_bytes()
}

/// `assembly.md`: the order as a table, then the screw points.
pub fn assembly_markdown(stage: &FabricatedPieces, order: &AssemblyOrder, names: &[String]) -> Vec<u8> {
    let mut s = String::new();
    let counts = |side| stage.pieces.iter().filter(|p| p.side == side).count();
    let _ = writeln!(s, "# Assembly\n");
    let _ = writeln!(
        s,
        "{} pieces ({} U, {} V), {} screw points. Model coordinates, millimetres.\n",
        stage.pieces.len(),
        counts(Family::U),
        counts(Family::V),
        stage.screws.len()
    );
    let _ = writeln!(
        s,
        "Order (the paper's alternating assembly): first the U–V pair that overlaps most; then, alternately, \
         the piece of the other side that overlaps most with the pieces already placed, so each new piece is \
         about half attached to the structure. *Overlap* is the area of mesh faces printed by both pieces; \
         *attached* is its overlap with the placed pieces over its overlap with all pieces of the other side.\n"
    );
    let _ = writeln!(s, "| # | step | piece | side | attaches to (overlap cm², screws) | attached | screws to drill |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for st in &order.steps {
        let attaches = if st.attaches_to.is_empty() {
            "—".to_string()
        } else {
            st.attaches_to
                .iter()
                .map(|&(q, a, n)| format!("{} ({:.1} cm², {n})", names[q], a / 100.0))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let screws = if st.screws.is_empty() {
            "—".to_string()
        } else {
            st.screws.iter().map(|i| format!("S{i}")).collect::<Vec<_>>().join(" ")
        };
        let attached =
            if st.position == 1 { "first".to_string() } else { format!("{:.0} %", 100.0 * st.attached_share()) };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            st.position,
            st.step,
            names[st.piece],
            st.side.name(),
            attaches,
            attached,
            screws
        );
    }
    let _ = writeln!(s, "\n## Screw points\n");
    let _ = writeln!(
        s,
        "{} screws, where a U rib crosses a V rib (moved inward where the crossing is at a piece's edge, so \
         each screw's ring lies inside both walls); drill along the axis (the surface normal).\n",
        stage.screws.len()
    );
    let few = order.under_screwed(stage);
    if few.is_empty() {
        let _ = writeln!(s, "Every overlapping U–V pair has at least {MIN_SCREWS_PER_PAIR} screws.\n");
    } else {
        let _ = writeln!(
            s,
            "Overlapping pairs with fewer than {MIN_SCREWS_PER_PAIR} screws (glue or add screws by hand):\n"
        );
        for (a, b, area, n) in &few {
            let _ = writeln!(s, "- {} + {}: {:.1} cm² overlap, {n} screws", names[*a], names[*b], area / 100.0);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "| screw | vertex | x | y | z | axis | joins |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for (i, sp) in stage.screws.iter().enumerate() {
        let a = sp.axis;
        let _ = writeln!(
            s,
            "| S{i} | {} | {:.1} | {:.1} | {:.1} | ({:.3}, {:.3}, {:.3}) | {} + {} |",
            sp.vertex,
            sp.position.x,
            sp.position.y,
            sp.position.z,
            a.x,
            a.y,
            a.z,
            names.get(sp.pieces[0] as usize).map(String::as_str).unwrap_or("?"),
            names.get(sp.pieces[1] as usize).map(String::as_str).unwrap_or("?"),
        );
    }
    s.into_bytes()
}
