//! Specifications of the tilt cut: after `AngleCut` every patch can be oriented with each of its
//! wall print directions within the bound of the vertical, on every shared mesh and generator.

#[path = "common/mod.rs"]
mod common;

use std::sync::Arc;

use shellflow_nodes::generate;
use shellflow_nodes::geometric::{angle_cut, size_cut, AngleOptions, SizeOptions};
use shellflow_nodes::mesh::{BuildOptions, ImportOptions, RawMesh, SdqMesh};
use shellflow_nodes::partition::{topological_cut, TopoOptions};

fn fitted(mut raw: RawMesh, fit: f64) -> SdqMesh {
    raw.fit_mm(fit);
    SdqMesh::build(raw, &BuildOptions::default()).unwrap()
}

/// The matrix of the printable issues: every shared mesh, and the generators with the node
/// kinds' defaults.
fn matrix(fit: f64) -> Vec<(String, SdqMesh)> {
    let mut out = Vec::new();
    let mut files = Vec::new();
    if let Some(dir) = common::shared_data() {
        for e in std::fs::read_dir(dir.join("sdq")).unwrap() {
            files.push(e.unwrap().path());
        }
    }
    files.sort();
    for f in files {
        let m = common::load_with(&f, &ImportOptions { fit_mm: Some(fit), ..Default::default() }).unwrap();
        out.push((f.file_name().unwrap().to_string_lossy().into_owned(), m));
    }
    out.push(("Torus()".into(), fitted(generate::torus(150.0, 50.0, 48, 16).unwrap(), fit)));
    for r in [8, 12] {
        out.push((
            format!("EllipsoidUmbilic(resolution: {r})"),
            fitted(generate::ellipsoid_umbilic([3.0, 2.0, 1.0], 0.8, r, 300.0).unwrap(), fit),
        ));
    }
    out.push(("Catenoid()".into(), fitted(generate::catenoid(60.0, 200.0, 32, 16).unwrap(), fit)));
    for order in [2, 3] {
        out.push((format!("Enneper(order: {order})"), fitted(generate::enneper(order, 300.0, 8).unwrap(), fit)));
    }
    out
}

#[test]
#[ignore]
fn tilt_matrix() {
    for fit in [300.0, 1000.0] {
        for (name, mesh) in matrix(fit) {
            let mesh = Arc::new(mesh);
            let t = std::time::Instant::now();
            let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
            let (p, _) = size_cut(&p, &SizeOptions::default()).unwrap();
            match angle_cut(&p, &AngleOptions::default()) {
                Ok((q, r)) => eprintln!(
                    "{name:34} {fit:5} pieces {:3}+{:<3} angle {:?} tilt {:?} size {:?} refine {} max tilt {:5.1}/{:5.1} {:?}",
                    r.pieces[0],
                    r.pieces[1],
                    r.cuts,
                    r.tilt_cuts,
                    r.size_recuts,
                    r.refinements.len(),
                    r.max_tilt_deg[0],
                    r.max_tilt_deg[1],
                    t.elapsed()
                ),
                Err(e) => eprintln!("{name:34} {fit:5} ERROR {e}"),
            }
            let _ = q_unused();
        }
    }
}
fn q_unused() {}

#[test]
#[ignore]
fn costa_debug() {
    use shellflow_nodes::mesh::normals::vertex_normals;
    let dir = common::shared_data().unwrap();
    let mut mesh = common::load_with(
        &dir.join("sdq/costa_genus1.obj"),
        &ImportOptions { fit_mm: Some(300.0), ..Default::default() },
    )
    .unwrap();
    for _ in 0..2 {
        let raw = RawMesh { positions: mesh.positions.clone(), faces: mesh.faces.iter().map(|f| f.to_vec()).collect() };
        mesh = SdqMesh::build(generate::refine(&raw).unwrap(), &BuildOptions { u: mesh.u }).unwrap();
    }
    let n = vertex_normals(&mesh);
    let mut worst: Vec<(f64, u32, f64, f64)> = Vec::new();
    for f in 0..mesh.num_faces() as u32 {
        let q = mesh.faces[f as usize];
        for o in [0.0, 3.75, -3.75] {
            let p: Vec<_> = q.iter().map(|&v| n.offset_position(&mesh, v, o)).collect();
            // two opposite edges pairs
            let a = (p[1] - p[0]).normalize();
            let b = (p[2] - p[3]).normalize();
            let c = (p[3] - p[0]).normalize();
            let d = (p[2] - p[1]).normalize();
            let ang1 = a.angle_between(b).to_degrees();
            let ang2 = c.angle_between(d).to_degrees();
            let l = (p[1] - p[0]).length().min((p[3] - p[0]).length());
            worst.push((ang1.max(ang2), f, o, l));
        }
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    for w in &worst[..20] {
        eprintln!("{w:?}");
    }
    for f in [476u32, 2684] {
        let q = mesh.faces[f as usize];
        for &v in &q {
            eprintln!(
                "f{f} v{v} pos {:?} dir {:?} |d| {:.3} unit {:?}",
                mesh.positions[v as usize],
                n.offset[v as usize],
                n.offset[v as usize].length(),
                n.unit[v as usize]
            );
        }
        eprintln!("normal {:?}", mesh.face_normal(f));
    }
    let stretch: Vec<f64> = n.offset.iter().map(|d| d.length()).collect();
    eprintln!("max stretch {}", stretch.iter().cloned().fold(0.0, f64::max));
}

#[test]
#[ignore]
fn costa_debug2() {
    let dir = common::shared_data().unwrap();
    for fit in [300.0, 1000.0] {
        let mesh = Arc::new(
            common::load_with(
                &dir.join("sdq/costa_genus1.obj"),
                &ImportOptions { fit_mm: Some(fit), ..Default::default() },
            )
            .unwrap(),
        );
        let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
        let (p, _) = size_cut(&p, &SizeOptions::default()).unwrap();
        for offset in [0.0, 3.75] {
            let r = angle_cut(
                &p,
                &AngleOptions { refine_when_blocked: false, wall_offset_mm: offset, ..Default::default() },
            );
            match r {
                Ok((_, r)) => eprintln!("{fit} {offset} ok {:?} {:?}", r.pieces, r.tilt_cuts),
                Err(e) => eprintln!("{fit} {offset} {e}"),
            }
        }
    }
}

#[test]
#[ignore]
fn short_rungs() {
    for fit in [300.0] {
        for (name, mesh) in matrix(fit) {
            let mut lens: Vec<f64> = (0..mesh.num_edges() as u32)
                .map(|e| {
                    let (h, _) = mesh.edge_half_edges(e);
                    mesh.positions[mesh.origin(h) as usize].distance(mesh.positions[mesh.target(h) as usize])
                })
                .collect();
            lens.sort_by(|a, b| a.total_cmp(b));
            let n = lens.len();
            eprintln!(
                "{name:34} edges {n} min {:.4} p1 {:.3} p10 {:.2} median {:.2} <0.5mm: {} <1mm: {}",
                lens[0],
                lens[n / 100],
                lens[n / 10],
                lens[n / 2],
                lens.iter().filter(|&&l| l < 0.5).count(),
                lens.iter().filter(|&&l| l < 1.0).count()
            );
        }
    }
}

#[test]
#[ignore]
fn wall_area_ratios() {
    use shellflow_nodes::mesh::normals::vertex_normals;
    for fit in [300.0, 1000.0] {
        for (name, mesh) in matrix(fit) {
            let n = vertex_normals(&mesh);
            let mut worst = f64::INFINITY;
            let mut below = [0usize; 3];
            for f in 0..mesh.num_faces() as u32 {
                let q = mesh.faces[f as usize];
                let area = |o: f64| {
                    let p: Vec<_> = q.iter().map(|&v| n.offset_position(&mesh, v, o)).collect();
                    0.5 * (p[2] - p[0]).cross(p[3] - p[1])
                };
                let a0 = area(0.0);
                for o in [3.75, -3.75] {
                    let r = area(o).dot(a0) / a0.length_squared();
                    worst = worst.min(r);
                    for (k, t) in [0.5, 0.25, 0.1].iter().enumerate() {
                        if r < *t {
                            below[k] += 1;
                        }
                    }
                }
            }
            eprintln!("{name:34} {fit} worst area ratio {worst:.3} below .5/.25/.1: {below:?}");
        }
    }
}

#[test]
#[ignore]
fn taper_debug() {
    use shellflow_nodes::fab::{self, OffsetOptions, PathOptions};
    let mesh = Arc::new(fitted(generate::enneper(2, 300.0, 8).unwrap(), 300.0));
    let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    let layout = fab::Layout::from_partition(&p);
    let set = fab::paths(&layout, &PathOptions::default()).unwrap();
    let piece = &set.pieces[0];
    for (k, s) in piece.strips.iter().enumerate().take(3) {
        eprintln!("strip {k} layers {:?}", s.layers);
    }
    for path in piece.wall_paths().take(40) {
        let n_none = path.points.iter().filter(|p| p.rung.is_none()).count();
        if n_none > 0 {
            eprintln!("strip {:?} layer {} pts {} none {}", path.strip, path.layer, path.points.len(), n_none);
            for q in path.points.iter().filter(|p| p.rung.is_none()) {
                // nearest point on layer-1 paths of same strip
                let rest = q.position - q.t * q.h;
                let best = piece
                    .wall_paths()
                    .filter(|x| x.strip == path.strip && x.layer + 1 == path.layer)
                    .flat_map(|x| x.points.windows(2))
                    .map(|w| {
                        let (a, b) = (w[0].position, w[1].position);
                        let ab = b - a;
                        let t = ((rest - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                        rest.distance(a + ab * t)
                    })
                    .fold(f64::INFINITY, f64::min);
                eprintln!("   h {:.3} rest err {:.3}", q.h, best);
            }
        }
    }
    let _ = OffsetOptions::default();
}

#[test]
#[ignore]
fn taper_debug2() {
    use shellflow_nodes::fab::{self, PathOptions};
    let mesh = Arc::new(
        SdqMesh::build(generate::ellipsoid_umbilic([3.0, 2.0, 1.0], 0.7, 8, 250.0).unwrap(), &BuildOptions::default())
            .unwrap(),
    );
    let p = topological_cut(&mesh, &TopoOptions::default()).unwrap();
    let (p, _) = size_cut(&p, &SizeOptions::default()).unwrap();
    let (p, _) = angle_cut(&p, &AngleOptions { gamma_deg: 90.0, ..Default::default() }).unwrap();
    let layout = fab::Layout::from_partition(&p);
    fn strip_ribs(pts: &[fab::PrintPoint]) -> Vec<glam::DVec3> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < pts.len() {
            let p = pts[i];
            if p.segment != fab::SegmentType::Rib && pts.get(i + 1).is_some_and(|q| q.segment == fab::SegmentType::Rib)
            {
                let mut k = i + 1;
                while k + 1 < pts.len() && pts[k + 1].segment == fab::SegmentType::Rib {
                    k += 1;
                }
                out.push(0.5 * (p.position + pts[k].position));
                i = k + 1;
                continue;
            }
            out.push(p.position);
            i += 1;
        }
        out
    }
    let set = fab::paths(&layout, &PathOptions::default()).unwrap();
    let set = fab::offset(&set, &Default::default()).unwrap();
    let set = fab::tolerance(&set, &Default::default()).unwrap();
    let set = fab::orient(&set, &Default::default()).unwrap();
    let set = fab::support(&set, &Default::default()).unwrap();
    let set = fab::ribs(&set, &Default::default()).unwrap();
    for (pi, piece) in set.pieces.iter().enumerate() {
        let c = piece.checks.layers.as_ref().unwrap();
        if c.max_rest_error_between_rungs_mm > 0.3 {
            eprintln!("piece {pi} max_h {:.3} rest {:.3}", c.max_h, c.max_rest_error_between_rungs_mm);
            for path in piece.wall_paths() {
                let k = path.strip.unwrap() as usize;
                for (i, q) in path.points.iter().enumerate() {
                    if q.h > 12.5 {
                        eprintln!(
                            "  strip {k} layer {} pt {i}/{} rung {:?} h {:.3} layers {:?}",
                            path.layer,
                            path.points.len(),
                            q.rung,
                            q.h,
                            piece.strips[k].layers
                        );
                    }
                    let leaves = path.points.get(i + 1).is_some_and(|x| x.segment == fab::SegmentType::Rib);
                    if q.rung.is_none() && q.segment != fab::SegmentType::Rib && !leaves && pi == 0 {
                        let rest = q.position - q.t * q.h;
                        let best = piece
                            .wall_paths()
                            .filter(|x| x.strip == path.strip && x.layer + 1 == path.layer)
                            .map(|x| strip_ribs(&x.points))
                            .flat_map(|v| v.windows(2).map(|w| (w[0], w[1])).collect::<Vec<_>>())
                            .map(|(a, b)| {
                                let ab = b - a;
                                let t = ((rest - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                                rest.distance(a + ab * t)
                            })
                            .fold(f64::INFINITY, f64::min);
                        if best > 0.3 {
                            eprintln!("  strip {k} layer {} pt {i}/{} h {:.3} rest {:.3} seg {:?} prev {:?} next {:?} layers {:?}", path.layer, path.points.len(), q.h, best, q.segment, path.points.get(i.wrapping_sub(1)).map(|x| (x.segment, x.rung)), path.points.get(i+1).map(|x| (x.segment, x.rung)), piece.strips[k].layers);
                        }
                    }
                }
            }
        }
    }
}
