//! The PNG renderer: real pictures of the right size, back faces dark, edges over their surface
//! but hidden behind others, cameras that frame the scene, typed errors, and the palette.

use glam::DVec3;
use shellflow_nodes::generate::{enneper, height_field, torus, HeightShape};
use shellflow_nodes::render::{palette, render, render_sheet, save_png, Camera, Projection, RenderError, Scene, View};
use tiny_skia::Pixmap;

fn decode(png: &[u8]) -> Pixmap {
    Pixmap::decode_png(png).expect("a valid PNG")
}

fn rgb(p: &Pixmap, x: u32, y: u32) -> [u8; 3] {
    let c = p.pixel(x, y).unwrap().demultiply();
    [c.red(), c.green(), c.blue()]
}

fn mean_luminance_of_drawn(p: &Pixmap, background: [u8; 3]) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for y in 0..p.height() {
        for x in 0..p.width() {
            let c = rgb(p, x, y);
            if c != background {
                sum += 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
                n += 1;
            }
        }
    }
    sum / n.max(1) as f64
}

fn bg(scene: &Scene) -> [u8; 3] {
    [scene.background[0], scene.background[1], scene.background[2]]
}

/// Enneper faces in a checkerboard of the sector grid (face (k, i, j) has parity i + j).
fn enneper_checkerboard(resolution: u32) -> Scene {
    let raw = enneper(2, 300.0, resolution).unwrap();
    let r = resolution as usize;
    let mut scene = Scene::new();
    scene.add_raw_mesh(&raw, |f| {
        let (i, j) = ((f % (r * r)) / r, f % r);
        if (i + j) % 2 == 0 {
            palette::patch_color(0)
        } else {
            palette::patch_color(4)
        }
    });
    scene
}

#[test]
fn an_enneper_checkerboard_renders_to_a_png_of_the_right_size_that_is_not_blank() {
    let scene = enneper_checkerboard(12);
    let camera = Camera::iso(scene.bbox().unwrap());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("enneper.png");
    save_png(&scene, &camera, 640, 480, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let img = decode(&bytes);
    assert_eq!((img.width(), img.height()), (640, 480));
    let background = bg(&scene);
    let mut drawn = 0;
    let mut colours = std::collections::HashSet::new();
    for y in 0..480 {
        for x in 0..640 {
            let c = rgb(&img, x, y);
            if c != background {
                drawn += 1;
                colours.insert(c);
            }
        }
    }
    assert!(drawn > 640 * 480 / 5, "only {drawn} pixels drawn");
    assert!(colours.len() > 20, "shading gives many tones: {}", colours.len());
    // Both checkerboard hues are present (orange-ish: red > blue; blue-ish: blue > red).
    let orange = colours.iter().filter(|c| c[0] as i32 > c[2] as i32 + 40).count();
    let blue = colours.iter().filter(|c| c[2] as i32 > c[0] as i32 + 40).count();
    assert!(orange > 0 && blue > 0);
    // No temporary file is left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn a_surface_seen_from_behind_is_drawn_dark() {
    let raw = height_field(HeightShape::Dome, 10, 10, 200.0, 30.0).unwrap();
    let mut scene = Scene::new();
    scene.add_raw_mesh(&raw, |_| palette::SURFACE);
    let bbox = scene.bbox().unwrap();
    let above = decode(&render(&scene, &Camera::fit(bbox, DVec3::NEG_Z), 200, 200).unwrap());
    let below = decode(&render(&scene, &Camera::fit(bbox, DVec3::Z), 200, 200).unwrap());
    let (a, b) = (mean_luminance_of_drawn(&above, bg(&scene)), mean_luminance_of_drawn(&below, bg(&scene)));
    assert!(a > 2.0 * b, "front {a}, back {b}");
    // Unless asked to shade both sides alike.
    scene.dim_back_faces = false;
    let below = decode(&render(&scene, &Camera::fit(bbox, DVec3::Z), 200, 200).unwrap());
    let c = mean_luminance_of_drawn(&below, bg(&scene));
    assert!(c > 0.8 * a, "front {a}, two-sided back {c}");
}

#[test]
fn edges_on_a_surface_are_drawn_over_it_and_lines_behind_it_are_hidden() {
    let raw = height_field(HeightShape::Flat, 4, 4, 100.0, 0.0).unwrap();
    let mut scene = Scene::new();
    scene.add_raw_mesh(&raw, |_| [255, 255, 255, 255]);
    scene.add_edges(&raw.positions, &raw.faces, [0, 0, 0, 255], 3.0);
    // A red line 20 mm below the plate, seen from above: hidden.
    scene.add_line(DVec3::new(-40.0, 12.5, -20.0), DVec3::new(40.0, 12.5, -20.0), [255, 0, 0, 255], 6.0);
    // A green line 20 mm above it: visible.
    scene.add_line(DVec3::new(-40.0, -12.5, 20.0), DVec3::new(40.0, -12.5, 20.0), [0, 255, 0, 255], 6.0);
    let camera = Camera::top(scene.bbox().unwrap());
    let img = decode(&render(&scene, &camera, 300, 300).unwrap());
    let pixels: Vec<[u8; 3]> = (0..300 * 300).map(|i| rgb(&img, i % 300, i / 300)).collect();
    let dark = pixels.iter().filter(|c| c.iter().all(|&v| v < 60)).count();
    let red = pixels.iter().filter(|c| c[0] > 200 && c[1] < 60 && c[2] < 60).count();
    let green = pixels.iter().filter(|c| c[1] > 200 && c[0] < 60 && c[2] < 60).count();
    assert!(dark > 1000, "grid edges visible: {dark}");
    assert_eq!(red, 0, "the line under the plate is hidden");
    assert!(green > 500, "the line above the plate is visible: {green}");
}

#[test]
fn points_are_drawn_as_discs() {
    let mut scene = Scene::new();
    scene.add_point(DVec3::ZERO, [200, 0, 0, 255], 10.0);
    scene.add_point(DVec3::new(10.0, 10.0, 0.0), [0, 0, 200, 255], 10.0);
    let camera = Camera::top((DVec3::splat(-20.0), DVec3::splat(30.0)));
    let img = decode(&render(&scene, &camera, 100, 100).unwrap());
    let red = (0..100 * 100).map(|i| rgb(&img, i % 100, i / 100)).filter(|c| c[0] > 150 && c[2] < 50).count();
    // Roughly π·10² pixels.
    assert!((200..=400).contains(&red), "{red}");
}

#[test]
fn fitted_cameras_keep_the_whole_scene_inside_the_image() {
    let raw = torus(100.0, 30.0, 24, 12).unwrap();
    let mut scene = Scene::new();
    scene.add_raw_mesh(&raw, |f| palette::patch_color(f % 3));
    let bbox = scene.bbox().unwrap();
    for view in View::ALL {
        for (w, h) in [(300, 300), (600, 200), (200, 600)] {
            let img = decode(&render(&scene, &Camera::view(bbox, view), w, h).unwrap());
            let background = bg(&scene);
            for x in 0..w {
                assert_eq!(rgb(&img, x, 0), background, "{view:?} {w}x{h}");
                assert_eq!(rgb(&img, x, h - 1), background, "{view:?} {w}x{h}");
            }
            for y in 0..h {
                assert_eq!(rgb(&img, 0, y), background, "{view:?} {w}x{h}");
                assert_eq!(rgb(&img, w - 1, y), background, "{view:?} {w}x{h}");
            }
            let drawn = (0..w * h).filter(|i| rgb(&img, i % w, i / w) != background).count();
            assert!(drawn as u32 > w * h / 20, "{view:?} {w}x{h}: {drawn}");
        }
    }
}

#[test]
fn a_perspective_camera_renders_and_a_camera_inside_the_scene_does_not_fail() {
    let scene = enneper_checkerboard(8);
    let bbox = scene.bbox().unwrap();
    let camera = Camera::fit_perspective(bbox, View::Iso.direction(), 40.0);
    let img = decode(&render(&scene, &camera, 320, 240).unwrap());
    let drawn = (0..320 * 240).filter(|i| rgb(&img, i % 320, i / 320) != bg(&scene)).count();
    assert!(drawn > 320 * 240 / 10);
    let inside = Camera {
        eye: 0.5 * (bbox.0 + bbox.1),
        target: bbox.1,
        up: DVec3::Z,
        projection: Projection::Perspective { fov_deg: 90.0 },
    };
    render(&scene, &inside, 64, 64).unwrap();
}

#[test]
fn rendering_is_deterministic() {
    let scene = enneper_checkerboard(6);
    let camera = Camera::iso(scene.bbox().unwrap());
    assert_eq!(render(&scene, &camera, 200, 150).unwrap(), render(&scene, &camera, 200, 150).unwrap());
}

#[test]
fn an_empty_scene_is_just_the_background() {
    let scene = Scene::new();
    let camera = Camera::iso((DVec3::ZERO, DVec3::ONE));
    let img = decode(&render(&scene, &camera, 16, 8).unwrap());
    assert!((0..16 * 8).all(|i| rgb(&img, i % 16, i / 16) == bg(&scene)));
}

#[test]
fn bad_sizes_cameras_and_coordinates_are_typed_errors() {
    let scene = enneper_checkerboard(3);
    let camera = Camera::iso(scene.bbox().unwrap());
    assert!(matches!(render(&scene, &camera, 0, 10), Err(RenderError::InvalidSize { .. })));
    assert!(matches!(render(&scene, &camera, 10, 100_000), Err(RenderError::InvalidSize { .. })));
    let same = Camera { eye: DVec3::ONE, target: DVec3::ONE, ..camera };
    assert!(matches!(render(&scene, &same, 10, 10), Err(RenderError::BadCamera(_))));
    let parallel = Camera { eye: DVec3::ZERO, target: DVec3::Z, up: DVec3::Z, ..camera };
    assert!(matches!(render(&scene, &parallel, 10, 10), Err(RenderError::BadCamera(_))));
    let flat = Camera { projection: Projection::Orthographic { half_width: 0.0, half_height: 1.0 }, ..camera };
    assert!(matches!(render(&scene, &flat, 10, 10), Err(RenderError::BadCamera(_))));
    let wide = Camera { projection: Projection::Perspective { fov_deg: 180.0 }, ..camera };
    assert!(matches!(render(&scene, &wide, 10, 10), Err(RenderError::BadCamera(_))));
    let mut nan = scene.clone();
    nan.add_line(DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 0.0), [0, 0, 0, 255], 1.0);
    assert!(matches!(render(&nan, &camera, 10, 10), Err(RenderError::NonFinite { kind: "line", index: 0 })));
    assert!(matches!(
        render_sheet(&scene, &View::ALL, 2, 10_000, 10),
        Err(RenderError::InvalidSize { width: 20_000, .. })
    ));
    let missing = tempfile::tempdir().unwrap().path().join("no/such/dir/x.png");
    assert!(matches!(save_png(&scene, &camera, 10, 10, missing), Err(RenderError::Io { .. })));
}

#[test]
fn patch_colours_are_distinct_and_neighbours_always_differ() {
    let first: std::collections::HashSet<_> = (0..palette::PATCH_COLORS).map(palette::patch_color).collect();
    assert_eq!(first.len(), palette::PATCH_COLORS);
    let many: std::collections::HashSet<_> = (0..200).map(palette::patch_color).collect();
    assert!(many.len() > 150, "{}", many.len());
    for i in 0..500 {
        assert_ne!(palette::patch_color(i), palette::patch_color(i + 1));
        assert_eq!(palette::patch_color(i)[3], 255);
    }
    use shellflow_nodes::mesh::Family;
    assert_ne!(palette::family_color(Family::U), palette::family_color(Family::V));
    assert_ne!(palette::singularity_color(2), palette::singularity_color(6));
}
