//! Catenoid, torus, cylinder and height fields: topology, strips, orientation, size, and
//! parameter checks; and every generator's output validating as an SDQ mesh.

use glam::DVec3;
use shellflow_nodes::generate::{
    catenoid, cylinder, ellipsoid_umbilic, enneper, height_field, inspect, torus, GenerateError, HeightShape,
};
use shellflow_nodes::mesh::{BuildOptions, Family, RawMesh, SdqMesh};

fn face_normal(raw: &RawMesh, f: usize) -> DVec3 {
    let q = &raw.faces[f];
    let p = |k: usize| raw.positions[q[k] as usize];
    (p(2) - p(0)).cross(p(3) - p(1)).normalize()
}

fn face_centre(raw: &RawMesh, f: usize) -> DVec3 {
    raw.faces[f].iter().map(|&v| raw.positions[v as usize]).sum::<DVec3>() / 4.0
}

fn extent(raw: &RawMesh) -> DVec3 {
    let lo = raw.positions.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
    let hi = raw.positions.iter().fold(DVec3::NEG_INFINITY, |a, p| a.max(*p));
    hi - lo
}

fn build(raw: RawMesh) -> SdqMesh {
    SdqMesh::build(raw, &BuildOptions::default()).unwrap()
}

fn assert_parameter_error(r: Result<RawMesh, GenerateError>, generator: &str) {
    match r {
        Err(GenerateError::InvalidParameter { generator: g, .. }) => assert_eq!(g, generator),
        other => panic!("expected a parameter error from {generator}, got {other:?}"),
    }
}

#[test]
fn the_catenoid_is_a_tube_with_two_boundary_loops_and_no_singularity() {
    let raw = catenoid(40.0, 120.0, 24, 10).unwrap();
    let t = inspect(&raw);
    assert!(t.all_quads && t.consistently_oriented);
    assert_eq!((t.vertices, t.faces), (24 * 11, 24 * 10));
    assert_eq!(t.boundary_loops, 2);
    assert_eq!(t.euler, 0);
    assert_eq!(t.genus, Some(0));
    assert!(t.singular.is_empty());
}

#[test]
fn the_catenoid_has_closed_u_strips_around_it_and_open_v_strips_along_it() {
    let mesh = build(catenoid(40.0, 120.0, 24, 10).unwrap());
    let u = mesh.strips(Family::U);
    assert_eq!(u.len(), 10);
    assert!(u.iter().all(|s| s.closed && s.faces.len() == 24));
    let v = mesh.strips(Family::V);
    assert_eq!(v.len(), 24);
    assert!(v.iter().all(|s| !s.closed && s.faces.len() == 10));
}

#[test]
fn the_catenoid_faces_outwards_and_follows_the_catenary() {
    let raw = catenoid(40.0, 120.0, 24, 10).unwrap();
    for f in 0..raw.faces.len() {
        let c = face_centre(&raw, f);
        let radial = DVec3::new(c.x, c.y, 0.0);
        assert!(face_normal(&raw, f).dot(radial) > 0.0, "face {f}");
    }
    for p in &raw.positions {
        let rho = p.truncate().length();
        assert!((rho - 40.0 * (p.z / 40.0).cosh()).abs() < 1e-9);
    }
    let e = extent(&raw);
    assert!((e.z - 120.0).abs() < 1e-9);
}

#[test]
fn the_torus_is_closed_with_genus_one() {
    let raw = torus(100.0, 30.0, 32, 12).unwrap();
    let t = inspect(&raw);
    assert!(t.all_quads && t.consistently_oriented);
    assert_eq!((t.vertices, t.faces, t.edges), (32 * 12, 32 * 12, 2 * 32 * 12));
    assert_eq!(t.boundary_loops, 0);
    assert_eq!(t.euler, 0);
    assert_eq!(t.genus, Some(1));
    assert!(t.singular.is_empty());
    let mesh = build(raw);
    assert_eq!(mesh.genus, 1);
    assert!(mesh.boundary_loops.is_empty());
    assert!(mesh.strips(Family::U).iter().all(|s| s.closed));
    assert!(mesh.strips(Family::V).iter().all(|s| s.closed));
}

#[test]
fn the_torus_faces_away_from_its_core_circle() {
    let raw = torus(100.0, 30.0, 32, 12).unwrap();
    for f in 0..raw.faces.len() {
        let c = face_centre(&raw, f);
        let core = 100.0 * DVec3::new(c.x, c.y, 0.0).normalize();
        assert!(face_normal(&raw, f).dot(c - core) > 0.0, "face {f}");
    }
    let e = extent(&raw);
    assert!((e.x - 260.0).abs() < 1e-9 && (e.z - 60.0).abs() < 1e-6, "{e}");
}

#[test]
fn a_half_cylinder_is_a_sheet_standing_on_the_ground_facing_outwards() {
    let raw = cylinder(80.0, 200.0, 180.0, 16, 10).unwrap();
    let t = inspect(&raw);
    assert!(t.all_quads && t.consistently_oriented && t.singular.is_empty());
    assert_eq!((t.vertices, t.faces), (17 * 11, 16 * 10));
    assert_eq!(t.boundary_loops, 1);
    assert_eq!(t.euler, 1);
    for f in 0..raw.faces.len() {
        let c = face_centre(&raw, f);
        assert!(face_normal(&raw, f).dot(DVec3::new(0.0, c.y, c.z)) > 0.0);
    }
    let lo = raw.positions.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    assert!(lo.abs() < 1e-9);
    let e = extent(&raw);
    assert!((e.x - 200.0).abs() < 1e-9 && (e.y - 160.0).abs() < 1e-9 && (e.z - 80.0).abs() < 1e-9);
}

#[test]
fn a_full_cylinder_is_a_tube_with_closed_strips_around_it() {
    let raw = cylinder(50.0, 200.0, 360.0, 24, 8).unwrap();
    let t = inspect(&raw);
    assert_eq!(t.boundary_loops, 2);
    assert_eq!(t.genus, Some(0));
    assert_eq!(t.vertices, 24 * 9);
    let mesh = build(raw);
    assert!(mesh.strips(Family::U).iter().all(|s| s.closed));
    assert_eq!(mesh.strips(Family::U).len(), 8);
}

#[test]
fn height_fields_are_regular_grids_facing_up_with_the_named_shapes() {
    for shape in HeightShape::ALL {
        let raw = height_field(shape, 12, 8, 200.0, 50.0).unwrap();
        let t = inspect(&raw);
        assert!(t.all_quads && t.consistently_oriented && t.singular.is_empty());
        assert_eq!((t.vertices, t.faces), (13 * 9, 12 * 8));
        assert_eq!((t.boundary_loops, t.euler, t.genus), (1, 1, Some(0)));
        for f in 0..raw.faces.len() {
            assert!(face_normal(&raw, f).z > 0.0, "{shape:?} face {f}");
        }
        let e = extent(&raw);
        assert!((e.x - 200.0).abs() < 1e-9 && (e.y - 200.0).abs() < 1e-9);
        let expected_height = if shape == HeightShape::Flat { 0.0 } else { 50.0 };
        assert!((e.z - expected_height).abs() < 1e-9, "{shape:?}: {}", e.z);
    }
    let dome = height_field(HeightShape::Dome, 4, 4, 100.0, 30.0).unwrap();
    assert!((dome.positions[12].z - 30.0).abs() < 1e-12, "centre vertex (2, 2) is the top");
}

#[test]
fn height_shapes_parse_from_their_names() {
    for shape in HeightShape::ALL {
        assert_eq!(shape.name().parse::<HeightShape>().unwrap(), shape);
        assert_eq!(shape.name().to_uppercase().parse::<HeightShape>().unwrap(), shape);
    }
    assert!("bumpy".parse::<HeightShape>().is_err());
}

#[test]
fn every_generator_output_validates_as_an_sdq_mesh_with_the_intended_singularities() {
    let cases: Vec<(&str, RawMesh, Vec<u32>, usize, u32)> = vec![
        ("enneper 1", enneper(1, 300.0, 6).unwrap(), vec![], 1, 0),
        ("enneper 2", enneper(2, 300.0, 6).unwrap(), vec![6], 1, 0),
        ("enneper 3", enneper(3, 300.0, 6).unwrap(), vec![8], 1, 0),
        ("ellipsoid", ellipsoid_umbilic([3.0, 2.0, 1.0], 0.6, 6, 200.0).unwrap(), vec![2], 1, 0),
        ("catenoid", catenoid(40.0, 120.0, 16, 6).unwrap(), vec![], 2, 0),
        ("torus", torus(100.0, 30.0, 16, 8).unwrap(), vec![], 0, 1),
        ("half cylinder", cylinder(80.0, 200.0, 180.0, 8, 6).unwrap(), vec![], 1, 0),
        ("tube", cylinder(80.0, 200.0, 360.0, 8, 6).unwrap(), vec![], 2, 0),
        ("wave", height_field(HeightShape::Wave, 8, 8, 200.0, 40.0).unwrap(), vec![], 1, 0),
    ];
    for (name, raw, valences, loops, genus) in cases {
        let faces = raw.faces.len();
        let mesh = build(raw);
        assert_eq!(mesh.num_faces(), faces, "{name}");
        let got: Vec<u32> = mesh.singularities.iter().map(|s| s.valence).collect();
        assert_eq!(got, valences, "{name}");
        assert_eq!(mesh.boundary_loops.len(), loops, "{name}");
        assert_eq!(mesh.genus, genus, "{name}");
        // Every face is in exactly one strip of each family.
        for family in Family::BOTH {
            let total: usize = mesh.strips(family).iter().map(|s| s.faces.len()).sum();
            assert_eq!(total, faces, "{name} {family:?}");
        }
    }
}

#[test]
fn the_enneper_singularity_is_vertex_zero_in_the_model_too() {
    for (order, valence) in [(2, 6), (3, 8)] {
        let mesh = build(enneper(order, 300.0, 5).unwrap());
        assert_eq!(mesh.singularities.len(), 1);
        assert_eq!(mesh.singularities[0].vertex, 0);
        assert_eq!(mesh.singularities[0].valence, valence);
        assert_eq!(mesh.valence(0), valence);
        assert!(!mesh.is_boundary_vertex(0));
    }
}

#[test]
fn generators_are_deterministic() {
    assert_eq!(catenoid(40.0, 120.0, 24, 10), catenoid(40.0, 120.0, 24, 10));
    assert_eq!(torus(100.0, 30.0, 32, 12), torus(100.0, 30.0, 32, 12));
    assert_eq!(cylinder(8.0, 20.0, 90.0, 5, 3), cylinder(8.0, 20.0, 90.0, 5, 3));
    assert_eq!(height_field(HeightShape::Wave, 9, 4, 10.0, 2.0), height_field(HeightShape::Wave, 9, 4, 10.0, 2.0));
}

#[test]
fn bad_parameters_are_refused_with_typed_errors() {
    assert_parameter_error(catenoid(0.0, 120.0, 24, 10), "catenoid");
    assert_parameter_error(catenoid(40.0, -1.0, 24, 10), "catenoid");
    assert_parameter_error(catenoid(1.0, 100.0, 24, 10), "catenoid");
    assert_parameter_error(catenoid(40.0, 120.0, 2, 10), "catenoid");
    assert_parameter_error(catenoid(40.0, 120.0, 24, 0), "catenoid");
    assert_parameter_error(torus(30.0, 30.0, 32, 12), "torus");
    assert_parameter_error(torus(30.0, 40.0, 32, 12), "torus");
    assert_parameter_error(torus(f64::NAN, 10.0, 32, 12), "torus");
    assert_parameter_error(torus(30.0, 10.0, 2, 12), "torus");
    assert_parameter_error(torus(30.0, 10.0, 32, 2), "torus");
    assert_parameter_error(cylinder(10.0, 20.0, 0.0, 4, 4), "cylinder");
    assert_parameter_error(cylinder(10.0, 20.0, 361.0, 4, 4), "cylinder");
    assert_parameter_error(cylinder(10.0, 20.0, 360.0, 2, 4), "cylinder");
    assert_parameter_error(cylinder(10.0, 20.0, 90.0, 0, 4), "cylinder");
    assert_parameter_error(cylinder(-10.0, 20.0, 90.0, 4, 4), "cylinder");
    assert_parameter_error(height_field(HeightShape::Dome, 0, 4, 10.0, 1.0), "height_field");
    assert_parameter_error(height_field(HeightShape::Dome, 4, 4, 0.0, 1.0), "height_field");
    assert_parameter_error(height_field(HeightShape::Dome, 4, 4, 10.0, -1.0), "height_field");
    assert_parameter_error(height_field(HeightShape::Dome, 4, 4, 10.0, f64::NAN), "height_field");
    // Too many faces is its own error.
    assert!(matches!(height_field(HeightShape::Flat, 16384, 16384, 10.0, 0.0), Err(GenerateError::TooLarge { .. })));
    // A single segment around a 90° sweep is fine.
    assert!(cylinder(10.0, 20.0, 90.0, 1, 1).is_ok());
}
