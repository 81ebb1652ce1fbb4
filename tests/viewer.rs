//! `shellflow view`, `shellflow watch --view` and `shellflow snapshot`, end to end: the server
//! started as a child process on a free loopback port, asked over plain HTTP (a tiny client on
//! `TcpStream`, so that traversal attempts, foreign `Host` and `Origin` headers and other methods
//! reach the server exactly as written), and a snapshot PNG decoded.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The default graph, smaller: every stage, a RobotExport writing `.glb` files under `out/`.
const GRAPH: &str = r#"Graph(
    version: 1,
    nodes: {
        "surface": Enneper(order: 2, size_mm: 300.0, resolution: 6),
        "topo":    TopologicalCut(mesh: "surface", d_q: 3),
        "size":    SizeCut(partition: "topo", box_mm: (500.0, 500.0, 500.0)),
        "angle":   AngleCut(partition: "size", gamma_deg: 90.0),
        "paths":   Paths(partition: "angle", layer_height_mm: 2.0),
        "offset":  Offset(paths: "paths", nozzle_mm: 2.5, thickness_mm: 10.0),
        "gaps":    Tolerance(shells: "offset", side: V),
        "orient":  Orient(shells: "gaps"),
        "support": Support(pieces: "orient"),
        "ribs":    Ribs(pieces: "support", every: 4),
        "robot":   RobotExport(pieces: "ribs", dir: "out/model/export", model: "enneper"),
    },
)
"#;

/// Kills the server when the test ends, pass or fail.
struct Server {
    child: Child,
    addr: String,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start(dir: &Path, args: &[&str]) -> Server {
    start_on(dir, args, "0")
}

/// [`start`] on the loopback port `port`.
fn start_on(dir: &Path, args: &[&str], port: &str) -> Server {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shellflow"))
        .current_dir(dir)
        .args(args)
        .args(["--port", port, "--no-cache"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start shellflow");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let addr = loop {
        let line = lines.next().expect("shellflow printed the viewer address").unwrap();
        if let Some(rest) = line.strip_prefix("viewer at http://") {
            break rest.trim_end_matches('/').to_string();
        }
    };
    // Keep reading stdout so the child never blocks on a full pipe.
    std::thread::spawn(move || for _ in lines {});
    Server { child, addr }
}

/// GET `path` exactly as given; (status, body).
fn get(addr: &str, path: &str) -> (u16, Vec<u8>) {
    let response = send(addr, &format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"));
    (response.status, response.body)
}

struct Response {
    status: u16,
    /// The status line and the headers, lower case.
    head: String,
    body: Vec<u8>,
}

impl Response {
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).to_string()
    }
}

/// Sends `request` (the whole request head, as written) and reads the response to the end.
fn send(addr: &str, request: &str) -> Response {
    let mut stream = TcpStream::connect(addr).expect("connect");
    stream.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    stream.write_all(request.as_bytes()).unwrap();
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("a response head");
    let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
    let status = head.split(' ').nth(1).and_then(|s| s.parse().ok()).expect("a status");
    let mut body = raw[split + 4..].to_vec();
    if head.contains("transfer-encoding: chunked") {
        body = dechunk(&body);
    }
    Response { status, head, body }
}

/// `METHOD TARGET` with `headers` (each `Name: value`) and nothing else added.
fn raw(addr: &str, method: &str, target: &str, headers: &[String]) -> Response {
    let mut request = format!("{method} {target} HTTP/1.1\r\n");
    for h in headers {
        request.push_str(h);
        request.push_str("\r\n");
    }
    request.push_str("Connection: close\r\n\r\n");
    send(addr, &request)
}

fn dechunk(mut data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(end) = data.windows(2).position(|w| w == b"\r\n") {
        let size = usize::from_str_radix(String::from_utf8_lossy(&data[..end]).trim(), 16).unwrap_or(0);
        if size == 0 {
            break;
        }
        out.extend_from_slice(&data[end + 2..end + 2 + size]);
        data = &data[end + 2 + size + 2..];
    }
    out
}

fn state(addr: &str) -> serde_json::Value {
    let (status, body) = get(addr, "/api/state");
    assert_eq!(status, 200);
    serde_json::from_slice(&body).expect("state is JSON")
}

fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("g.ron"), GRAPH).unwrap();
    // A file beside the graph (outside out/) that must not be served.
    std::fs::write(dir.path().join("secret.txt"), "not for the browser").unwrap();
    dir
}

#[test]
fn view_serves_the_page_the_state_and_output_files_only() {
    let dir = workspace();
    let server = start(dir.path(), &["view", "g.ron"]);
    let addr = &server.addr;

    let (status, page) = get(addr, "/");
    assert_eq!(status, 200);
    assert!(String::from_utf8_lossy(&page).contains("/app.js"));
    for asset in [
        "/app.js",
        "/vendor/three.module.min.js",
        "/vendor/controls/OrbitControls.js",
        "/vendor/lines/LineSegments2.js",
        "/vendor/lines/LineMaterial.js",
        "/vendor/lines/LineSegmentsGeometry.js",
    ] {
        assert_eq!(get(addr, asset).0, 200, "{asset}");
    }

    let state = state(addr);
    let nodes = state["nodes"].as_array().unwrap();
    assert_eq!(nodes.len(), 11);
    assert!(nodes.iter().all(|n| n["status"] == "ran"), "{state}");
    assert_eq!(state["stats"].as_array().unwrap().len(), 1, "{state}");
    let files = listed_files(&state);
    let glb: Vec<&String> = files.iter().filter(|f| f.ends_with(".glb")).collect();
    assert!(glb.contains(&&"model/export/assembly.glb".to_string()), "{glb:?}");
    assert_eq!(glb.len(), 7, "6 pieces and the assembly: {glb:?}");

    let (status, bytes) = get(addr, &format!("/files/{}", glb[0]));
    assert_eq!(status, 200);
    assert_eq!(&bytes[..4], b"glTF");

    for bad in [
        "/files/../Cargo.toml",
        "/files/../g.ron",
        "/files/../secret.txt",
        "/files/%2e%2e/secret.txt",
        "/files/model/../../secret.txt",
        "/files//etc/passwd",
        "/files/model/..%2f..%2fsecret.txt",
    ] {
        let (status, body) = get(addr, bad);
        assert!(status == 403 || status == 404, "{bad} answered {status}");
        assert!(!String::from_utf8_lossy(&body).contains("not for the browser"), "{bad}");
    }
    assert_eq!(get(addr, "/files/model/export/nothing.glb").0, 404);
}

/// The files the state lists for the first export (relative to `out/`).
fn listed_files(state: &serde_json::Value) -> Vec<String> {
    let export = &state["exports"][0];
    assert_eq!(export["node"], "robot", "{state}");
    export["files"]
        .as_array()
        .unwrap_or_else(|| panic!("{export}"))
        .iter()
        .map(|f| f.as_str().unwrap().into())
        .collect()
}

/// The files `out/model/export/manifest.json` lists, relative to `out/`.
fn manifest_files(dir: &Path) -> Vec<String> {
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/model/export/manifest.json")).unwrap()).unwrap();
    manifest["files"].as_array().unwrap().iter().map(|f| format!("model/export/{}", f.as_str().unwrap())).collect()
}

#[test]
fn the_files_listed_are_those_of_the_current_manifest_only() {
    let dir = workspace();
    // What an earlier run with more pieces left in the export folder: not in the manifest.
    for stale in ["out/model/export/U07/U07.glb", "out/model/export/U07/U07_part01.script", "out/model/export/old.md"] {
        let path = dir.path().join(stale);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, "an earlier run's").unwrap();
    }
    let server = start(dir.path(), &["view", "g.ron"]);
    let state = state(&server.addr);
    let files = listed_files(&state);
    let mut expected = vec!["model/export/manifest.json".to_string()];
    expected.extend(manifest_files(dir.path()));
    assert_eq!(files, expected);
    assert!(files.iter().any(|f| f == "model/export/U00/U00_part01.script"), "{files:?}");
    assert!(!files.iter().any(|f| f.contains("U07") || f.contains("old.md")), "{files:?}");
    assert_eq!(state["exports"][0]["missing"], serde_json::json!([]));
    assert_eq!(state["exports"][0]["problem"], serde_json::Value::Null);
}

#[test]
fn an_export_that_failed_in_this_run_lists_none_of_its_folders_files() {
    let dir = workspace();
    // A first run writes the export; then a speed whose flow the robot's analog output cannot
    // carry fails it.
    drop(start(dir.path(), &["view", "g.ron"]));
    assert!(dir.path().join("out/model/export/manifest.json").is_file());
    let fast = GRAPH.replace("layer_height_mm: 2.0", "layer_height_mm: 2.0, speed_mm_s: 500.0");
    std::fs::write(dir.path().join("g.ron"), fast).unwrap();
    let server = start(dir.path(), &["view", "g.ron"]);
    let state = state(&server.addr);
    let robot = state["nodes"].as_array().unwrap().iter().find(|n| n["id"] == "robot").unwrap().clone();
    assert_eq!(robot["status"], "failed", "{robot}");
    let export = &state["exports"][0];
    assert_eq!(export["files"], serde_json::json!([]), "{export}");
    let problem = export["problem"].as_str().unwrap();
    assert!(problem.contains("robot failed in this run"), "{problem}");
}

/// A scene as JSON; `query` is what follows `/api/scene?`.
fn scene_at(addr: &str, query: &str) -> serde_json::Value {
    let (status, body) = get(addr, &format!("/api/scene?{query}"));
    assert_eq!(status, 200, "{query}: {}", String::from_utf8_lossy(&body));
    serde_json::from_slice(&body).expect("a scene is JSON")
}

fn scene(addr: &str, node: &str) -> serde_json::Value {
    scene_at(addr, &format!("node={node}"))
}

/// How many moves of a scene's pieces are rib excursions.
fn rib_moves(scene: &serde_json::Value) -> usize {
    let rib = scene["ranges"]["segment_names"].as_array().unwrap().iter().position(|n| n == "rib").unwrap() as u64;
    scene["pieces"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|p| p["paths"].as_array().unwrap())
        .flat_map(|path| path["segment"].as_array().unwrap())
        .filter(|s| s.as_u64() == Some(rib))
        .count()
}

#[test]
fn view_serves_each_nodes_output_as_a_scene_of_its_layers() {
    let dir = workspace();
    let server = start(dir.path(), &["view", "g.ron"]);
    let addr = &server.addr;
    let state = state(addr);
    let viewable: Vec<&str> = state["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|n| n["viewable"] == true)
        .map(|n| n["id"].as_str().unwrap())
        .collect();
    assert_eq!(viewable, ["surface", "topo", "size", "angle", "paths", "offset", "gaps", "orient", "support", "ribs"]);
    let table = &state["table"];
    assert_eq!(table["columns"][4], "# pieces U");
    assert_eq!(table["rows"][0][4], "3", "{table}");

    let mesh = scene(addr, "surface");
    assert_eq!(mesh["format"], "shellflow.scene/1");
    assert_eq!(mesh["data_type"], "Mesh");
    let quads = mesh["mesh"]["quads"].as_array().unwrap().len() / 4;
    assert!(quads > 100, "{quads} quads");
    assert!(!mesh["mesh"]["edges_u"].as_array().unwrap().is_empty());
    assert!(!mesh["mesh"]["edges_v"].as_array().unwrap().is_empty());
    assert!(mesh["partition"].is_null());

    let partition = scene(addr, "angle");
    let sides = partition["partition"]["sides"].as_array().unwrap();
    assert_eq!(sides.iter().map(|s| s["patches"].as_u64().unwrap()).collect::<Vec<_>>(), [3, 3]);
    for side in sides {
        assert_eq!(side["face_patch"].as_array().unwrap().len(), quads);
        assert!(!side["cut"].as_array().unwrap().is_empty(), "{}", side["family"]);
    }

    let pieces = scene(addr, "ribs");
    assert_eq!(pieces["data_type"], "Pieces");
    let list = pieces["pieces"].as_array().unwrap();
    let names: Vec<&str> = list.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["U00", "U01", "U02", "V00", "V01", "V02"]);
    for p in list {
        assert_eq!(p["on_plate"], true);
        assert!(!p["wall"]["quads"].as_array().unwrap().is_empty());
        assert!(p["paths"].as_array().unwrap().iter().any(|path| path["kind"] == "platform"), "support");
        assert_eq!(p["failures"].as_array().unwrap().len(), 0, "{}", p["failures"]);
    }
    assert!(rib_moves(&pieces) > 0, "rib moves");
    assert!(pieces["screws"].as_array().unwrap().len() >= 3);

    let (status, body) = get(addr, "/api/scene?node=robot");
    assert_eq!(status, 415);
    assert!(String::from_utf8_lossy(&body).contains("outputs Export"));
    assert_eq!(get(addr, "/api/scene?node=nothing").0, 404);
    assert_eq!(get(addr, "/api/scene").0, 400);
    assert_eq!(get(addr, "/api/scene?node=ribs&format=xml").0, 400);
    // The page's packed form: a header length, the JSON header with references into the binary
    // block after it (read back in full by nodes/tests/viewdata.rs).
    let (status, packed) = get(addr, "/api/scene?node=ribs&format=packed");
    assert_eq!(status, 200);
    let length = u32::from_le_bytes(packed[..4].try_into().unwrap()) as usize;
    let header: serde_json::Value = serde_json::from_slice(&packed[4..4 + length]).unwrap();
    assert_eq!(header["format"], "shellflow.scene/1");
    assert_eq!(header["pieces"].as_array().unwrap().len(), 6);
    assert_eq!(header["pieces"][0]["paths"][0]["points"]["$buffer"], "f32");
    let json = serde_json::to_vec(&pieces).unwrap().len();
    assert!(packed.len() < json * 4 / 5, "{} bytes packed, {json} as JSON", packed.len());
    // Node ids are query values: escapes are decoded.
    assert_eq!(get(addr, "/api/scene?node=%72ibs").0, 200);
}

#[test]
fn view_shows_a_variant_graph_beside_the_first_one() {
    let dir = workspace();
    std::fs::write(dir.path().join("h.ron"), GRAPH.replace("every: 4", "every: 3")).unwrap();
    let server = start(dir.path(), &["view", "g.ron", "--beside", "h.ron"]);
    let addr = &server.addr;
    let state = state(addr);
    let sources = state["sources"].as_array().unwrap();
    assert_eq!(sources.iter().map(|s| s["label"].as_str().unwrap()).collect::<Vec<_>>(), ["g", "h"]);
    assert!(sources.iter().all(|s| s["nodes"].as_array().unwrap().len() == 11));
    // The first graph's state stays at the top level, as with one graph.
    assert_eq!(state["label"], "g");
    assert_eq!(state["nodes"].as_array().unwrap().len(), 11);
    assert_eq!(sources[1]["table"]["rows"][0][0], "h");

    let first = rib_moves(&scene_at(addr, "node=ribs"));
    let variant = rib_moves(&scene_at(addr, "node=ribs&source=1"));
    assert!(variant > first, "ribs every 3 strips ({variant} rib moves) against every 4 ({first})");
    assert_eq!(rib_moves(&scene_at(addr, "node=ribs&source=0")), first);
    assert_eq!(get(addr, "/api/scene?node=ribs&source=2").0, 404);
    assert_eq!(get(addr, "/api/scene?node=ribs&source=x").0, 400);
}

#[test]
fn a_variant_beside_that_writes_the_same_files_is_warned_about() {
    let dir = workspace();
    std::fs::write(dir.path().join("h.ron"), GRAPH.replace("every: 4", "every: 3")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shellflow"))
        .current_dir(dir.path())
        .args(["view", "g.ron", "--beside", "h.ron", "--port", "0", "--no-cache"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let first = BufReader::new(child.stderr.take().unwrap()).lines().next().unwrap().unwrap();
    let _ = child.kill();
    let _ = child.wait();
    assert!(first.starts_with("warning: g.ron and h.ron both write"), "{first}");
    assert!(first.contains("out/model/export"), "{first}");
}

#[cfg(unix)]
#[test]
fn view_refuses_a_symlink_out_of_the_output_folder() {
    let dir = workspace();
    std::fs::create_dir_all(dir.path().join("out")).unwrap();
    std::os::unix::fs::symlink(dir.path().join("secret.txt"), dir.path().join("out/link.txt")).unwrap();
    let server = start(dir.path(), &["view", "g.ron"]);
    assert_eq!(get(&server.addr, "/files/link.txt").0, 403);
}

#[test]
fn watch_view_pushes_changed_and_a_new_state_after_an_edit() {
    let dir = workspace();
    let server = start(dir.path(), &["watch", "g.ron", "--view"]);
    let addr = server.addr.clone();
    let deadline = Instant::now() + Duration::from_secs(120);
    while state(&addr)["generation"].as_u64().unwrap_or(0) < 1 {
        assert!(Instant::now() < deadline, "no first state");
        std::thread::sleep(Duration::from_millis(100));
    }
    let first = state(&addr);
    let first_scene = scene(&addr, "ribs");

    // Listen to the event stream, then edit the graph.
    let mut events = open_events(&addr);
    events.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let mut seen = String::new();
    read_events_until(&mut events, &mut seen, "event: hello\n");
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(dir.path().join("g.ron"), GRAPH.replace("every: 4", "every: 3")).unwrap();
    read_events_until(&mut events, &mut seen, "data: changed");
    let second = state(&addr);
    assert!(second["generation"].as_u64() > first["generation"].as_u64());
    // The scenes follow: ribs every 3 strips instead of 4 give more rib moves.
    assert!(rib_moves(&scene(&addr, "ribs")) > rib_moves(&first_scene), "more rib moves after `every: 3`");
    let status = |s: &serde_json::Value, id: &str| {
        s["nodes"].as_array().unwrap().iter().find(|n| n["id"] == id).unwrap()["status"].clone()
    };
    assert_eq!(status(&second, "ribs"), "ran");
    assert_eq!(status(&second, "surface"), "cached");
}

#[test]
fn snapshot_renders_a_mesh_a_partition_and_pieces_to_png() {
    let dir = workspace();
    for node in ["surface", "angle", "ribs"] {
        let out = dir.path().join(format!("{node}.png"));
        let status = Command::new(env!("CARGO_BIN_EXE_shellflow"))
            .current_dir(dir.path())
            .args(["snapshot", "g.ron", node])
            .arg(&out)
            .args(["--tile-width", "200", "--tile-height", "150"])
            .status()
            .unwrap();
        assert!(status.success(), "{node}");
        let png = std::fs::read(&out).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{node}");
        let mut reader = png::Decoder::new(std::io::Cursor::new(png)).read_info().expect("a PNG header");
        let mut pixels = vec![0; reader.output_buffer_size()];
        let frame = reader.next_frame(&mut pixels).expect("PNG data decodes");
        assert_eq!((frame.width, frame.height), (400, 300), "{node}: 2×2 tiles");
        let background = &pixels[..4];
        assert!(pixels.chunks(4).any(|p| p != background), "{node}: something was drawn");
    }
    let refused = Command::new(env!("CARGO_BIN_EXE_shellflow"))
        .current_dir(dir.path())
        .args(["snapshot", "g.ron", "robot", "robot.png"])
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("outputs Export"));
}

/// What the tests ask for besides the page: the API and an exported file.
const PROTECTED: [&str; 5] =
    ["/", "/api/state", "/api/scene?node=ribs", "/api/events", "/files/model/export/manifest.json"];

#[test]
fn a_request_naming_another_host_is_refused_as_dns_rebinding() {
    let dir = workspace();
    let server = start(dir.path(), &["view", "g.ron"]);
    let addr = &server.addr;
    let port = addr.rsplit(':').next().unwrap();
    for host in ["evil.example.com", &format!("evil.example.com:{port}"), "127.0.0.1", "127.0.0.1:1", "localhost"] {
        for target in PROTECTED {
            let response = raw(addr, "GET", target, &[format!("Host: {host}")]);
            assert_eq!(response.status, 403, "Host {host}, {target}: {}", response.text());
            assert!(response.text().contains("is not this viewer's address"), "{}", response.text());
            assert!(!response.text().contains("\"nodes\""), "Host {host}, {target} answered the state");
        }
    }
    // An absolute request target names the host too.
    let response = raw(addr, "GET", "http://evil.example.com/api/state", &[format!("Host: {addr}")]);
    assert_eq!(response.status, 403, "{}", response.text());
    // No Host at all (HTTP/1.0 allows it) is not the viewer's name either.
    let response = send(addr, "GET /api/state HTTP/1.0\r\n\r\n");
    assert_eq!(response.status, 400, "{}", response.text());

    // Its own names are served.
    for host in [addr.to_string(), format!("localhost:{port}"), format!("[::1]:{port}"), format!("LOCALHOST:{port}")] {
        let response = raw(addr, "GET", "/api/state", &[format!("Host: {host}")]);
        assert_eq!(response.status, 200, "Host {host}: {}", response.text());
        assert!(response.text().contains("\"nodes\""), "{}", response.text());
    }
}

#[test]
fn a_request_from_another_sites_page_is_refused() {
    let dir = workspace();
    let server = start(dir.path(), &["view", "g.ron"]);
    let addr = &server.addr;
    let port = addr.rsplit(':').next().unwrap();
    let host = format!("Host: {addr}");
    for origin in ["http://evil.example.com", "http://127.0.0.1:1", "https://127.0.0.1", "null"] {
        for target in PROTECTED {
            let response = raw(addr, "GET", target, &[host.clone(), format!("Origin: {origin}")]);
            assert_eq!(response.status, 403, "Origin {origin}, {target}: {}", response.text());
            assert!(response.text().contains("may not use this viewer"), "{}", response.text());
            assert!(!response.head.contains("access-control-allow-origin"), "{}", response.head);
        }
    }
    // The viewer's own origin, under any of its names, is served.
    for origin in [format!("http://{addr}"), format!("http://localhost:{port}")] {
        let response = raw(addr, "GET", "/api/state", &[host.clone(), format!("Origin: {origin}")]);
        assert_eq!(response.status, 200, "Origin {origin}: {}", response.text());
    }
}

#[test]
fn only_get_and_head_are_answered() {
    let dir = workspace();
    let server = start(dir.path(), &["view", "g.ron"]);
    let addr = &server.addr;
    let host = format!("Host: {addr}");
    for method in ["POST", "PUT", "DELETE", "PATCH", "OPTIONS"] {
        for target in PROTECTED {
            let response = raw(addr, method, target, &[host.clone(), "Content-Length: 0".into()]);
            assert_eq!(response.status, 405, "{method} {target}: {}", response.text());
            assert!(response.head.contains("\r\nallow: get, head"), "{method} {target}: {}", response.head);
            assert!(!response.text().contains("\"nodes\""), "{method} {target} answered the state");
        }
    }
    let head = raw(addr, "HEAD", "/api/state", std::slice::from_ref(&host));
    assert_eq!(head.status, 200);
    assert!(head.body.is_empty(), "HEAD has no body");
}

/// Reads `/api/events` until `wanted` is in the stream (for at most two minutes); everything
/// read is in `seen`.
fn read_events_until(events: &mut TcpStream, seen: &mut String, wanted: &str) {
    let deadline = Instant::now() + Duration::from_secs(120);
    let mut buf = [0u8; 1024];
    while !seen.contains(wanted) {
        assert!(Instant::now() < deadline, "no {wanted:?} in two minutes: {seen:?}");
        let n = events.read(&mut buf).unwrap_or_else(|e| panic!("waiting for {wanted:?} in {seen:?}: {e}"));
        assert!(n > 0, "the event stream closed before {wanted:?}: {seen:?}");
        seen.push_str(&String::from_utf8_lossy(&buf[..n]));
    }
}

fn open_events(addr: &str) -> TcpStream {
    let mut events = TcpStream::connect(addr).unwrap();
    events.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    write!(events, "GET /api/events HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    events
}

/// The JSON of the stream's `hello` event.
fn hello(seen: &str) -> serde_json::Value {
    let line = seen.lines().skip_while(|l| *l != "event: hello").find_map(|l| l.strip_prefix("data: ")).unwrap();
    serde_json::from_str(line).unwrap()
}

#[test]
fn the_event_stream_names_the_server_instance_and_says_it_is_alive() {
    let dir = workspace();
    let server = start(dir.path(), &["view", "g.ron"]);
    let first = state(&server.addr);
    let instance = first["instance"].as_str().expect("the state names the server instance").to_string();

    let mut events = open_events(&server.addr);
    let mut seen = String::new();
    read_events_until(&mut events, &mut seen, "event: hello\n");
    read_events_until(&mut events, &mut seen, "\n\n");
    let said = hello(&seen);
    assert_eq!(said["instance"], instance.as_str());
    assert_eq!(said["generation"], first["generation"]);
    assert!(seen.contains("retry: 1000"), "the browser retries after a second: {seen:?}");
    // Quiet servers say they are alive (every 5 s), so a page can tell a quiet one from a gone one.
    read_events_until(&mut events, &mut seen, "event: alive\n");

    // Another start of the server is another instance.
    let port = server.addr.rsplit(':').next().unwrap().to_string();
    drop(server);
    let again = start_on(dir.path(), &["view", "g.ron"], &port);
    let restarted = state(&again.addr);
    assert_eq!(again.addr.rsplit(':').next().unwrap(), port);
    assert_ne!(restarted["instance"].as_str().unwrap(), instance, "a restart is seen");
}
