//! The browser viewer behind `shellflow view` and `shellflow watch --view`: a small HTTP server
//! on the loopback interface only (tiny_http, one thread per request).
//!
//! It serves
//! - `/` and `/app.js`, `/vendor/…`: the embedded page and three.js (vendored, see `README.md`
//!   beside this file), so it works offline;
//! - `/files/REL`: files below the graph's output folder (the graph folder's `out/`) and nothing
//!   else: a path with `..`, a backslash, a `%` escape, an absolute path, or one whose canonical
//!   form (symlinks resolved) leaves the folder is refused (403), a missing file is 404;
//! - `/api/state`: JSON of the last run (node statuses and errors, the stats rows, the `.glb`
//!   files below the state's `export_dirs`, the RobotExport folders relative to the output
//!   folder) with a `generation` counter;
//! - `/api/scene?node=ID`: that node's output of the last run as the page's layered scene
//!   (`shellflow.scene/1`, built by `shellflow_nodes::viewdata` on the first request and kept
//!   while the output is unchanged); 404 for an unknown node or one without output, 415 for an
//!   output the page cannot draw;
//! - `/api/events`: server-sent events, one `changed` message after every new state.
//!
//! The command that owns the engine (a single run, or the watch loop) publishes each new state
//! and the run's outputs to [`Shared`]; the SSE handlers wait on its condition variable.

use std::collections::HashMap;
use std::io::Write;
use std::net::SocketAddr;
use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

use shellflow_engine::{Hash, Value};
use tiny_http::{Header, Request, Response, Server};

/// The state shown by the page, shared by the runner and the server.
pub struct Shared {
    state: Mutex<(u64, serde_json::Value)>,
    changed: Condvar,
    out_dir: PathBuf,
    outputs: Mutex<Outputs>,
}

/// The outputs of the last run by node id, and the scenes built from them so far (by output
/// hash, so an output a rerun did not change keeps its scene).
#[derive(Default)]
struct Outputs {
    values: HashMap<String, Value>,
    scenes: HashMap<Hash, Arc<Vec<u8>>>,
}

impl Shared {
    pub fn new(out_dir: PathBuf) -> Arc<Shared> {
        Arc::new(Shared {
            state: Mutex::new((0, serde_json::json!({"generation": 0, "nodes": [], "stats": [], "glb": []}))),
            changed: Condvar::new(),
            out_dir,
            outputs: Mutex::new(Outputs::default()),
        })
    }

    /// Replaces the outputs the scenes are built from (call before [`Shared::publish`], so the
    /// page asking after the event sees them).
    pub fn publish_outputs(&self, values: impl IntoIterator<Item = (String, Value)>) {
        let mut guard = self.outputs.lock().unwrap_or_else(|e| e.into_inner());
        guard.values = values.into_iter().collect();
        let live: std::collections::HashSet<Hash> = guard.values.values().map(Value::hash).collect();
        guard.scenes.retain(|hash, _| live.contains(hash));
    }

    /// The scene JSON of `node`'s output, or the status to refuse with.
    pub fn scene(&self, node: &str) -> Result<Arc<Vec<u8>>, (u16, String)> {
        let value = {
            let guard = self.outputs.lock().unwrap_or_else(|e| e.into_inner());
            let value = guard.values.get(node).cloned().ok_or((404, format!("node \"{node}\" has no output")))?;
            if let Some(scene) = guard.scenes.get(&value.hash()) {
                return Ok(scene.clone());
            }
            value
        };
        // Built outside the lock: a large scene must not hold up the other requests.
        let scene = shellflow_nodes::viewdata::scene_of(&value)
            .ok_or((415, format!("node \"{node}\" outputs {}, which the viewer does not draw", value.type_name())))?;
        let bytes = Arc::new(serde_json::to_vec(&scene).map_err(|e| (500, format!("cannot encode the scene: {e}")))?);
        let mut guard = self.outputs.lock().unwrap_or_else(|e| e.into_inner());
        guard.scenes.insert(value.hash(), bytes.clone());
        Ok(bytes)
    }

    /// Replaces the state (adding `generation` and the current `.glb` list) and wakes the event
    /// streams.
    pub fn publish(&self, mut state: serde_json::Value) {
        let mut guard = self.state.lock().unwrap_or_else(|e| e.into_inner());
        guard.0 += 1;
        state["generation"] = guard.0.into();
        let dirs: Vec<String> = state["export_dirs"]
            .as_array()
            .map(|a| a.iter().filter_map(|d| d.as_str().map(str::to_string)).collect())
            .unwrap_or_default();
        let glb: Vec<String> = glb_files(&self.out_dir)
            .into_iter()
            .filter(|f| dirs.iter().any(|d| d.is_empty() || f.starts_with(&format!("{d}/"))))
            .collect();
        state["glb"] = glb.into();
        guard.1 = state;
        drop(guard);
        self.changed.notify_all();
    }

    fn snapshot(&self) -> (u64, String) {
        let guard = self.state.lock().unwrap_or_else(|e| e.into_inner());
        (guard.0, guard.1.to_string())
    }

    /// Waits until the generation differs from `seen` or `timeout` passes; the current one.
    fn wait_change(&self, seen: u64, timeout: Duration) -> u64 {
        let guard = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let (guard, _) =
            self.changed.wait_timeout_while(guard, timeout, |s| s.0 == seen).unwrap_or_else(|e| e.into_inner());
        guard.0
    }
}

/// Every `.glb` file below `root` (symlinks not followed), as `/`-separated relative paths, sorted.
pub fn glb_files(root: &Path) -> Vec<String> {
    fn walk(dir: &Path, rel: &str, out: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for entry in entries.flatten() {
            let Ok(ty) = entry.file_type() else { continue };
            let name = entry.file_name().to_string_lossy().to_string();
            let child = if rel.is_empty() { name.clone() } else { format!("{rel}/{name}") };
            if ty.is_dir() {
                walk(&entry.path(), &child, out);
            } else if ty.is_file() && name.ends_with(".glb") {
                out.push(child);
            }
        }
    }
    let mut out = Vec::new();
    walk(root, "", &mut out);
    out.sort();
    out
}

/// Starts the server on 127.0.0.1:`port` (0: any free port) in a background thread and returns
/// the address it listens on.
pub fn serve(port: u16, shared: Arc<Shared>) -> Result<SocketAddr, String> {
    let server = Server::http(("127.0.0.1", port)).map_err(|e| format!("cannot listen on 127.0.0.1:{port}: {e}"))?;
    let addr = server.server_addr().to_ip().ok_or("the server has no IP address")?;
    std::thread::spawn(move || {
        for request in server.incoming_requests() {
            let shared = Arc::clone(&shared);
            std::thread::spawn(move || handle(request, &shared));
        }
    });
    Ok(addr)
}

const INDEX_HTML: &str = include_str!("assets/index.html");
const APP_JS: &str = include_str!("assets/app.js");
const THREE: &str = include_str!("assets/vendor/three.module.min.js");
const ORBIT: &str = include_str!("assets/vendor/controls/OrbitControls.js");
const LINE_SEGMENTS: &str = include_str!("assets/vendor/lines/LineSegments2.js");
const LINE_MATERIAL: &str = include_str!("assets/vendor/lines/LineMaterial.js");
const LINE_GEOMETRY: &str = include_str!("assets/vendor/lines/LineSegmentsGeometry.js");

fn header(name: &str, value: &str) -> Header {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("valid header")
}

fn text(status: u16, body: &str, content_type: &str) -> Response<std::io::Cursor<Vec<u8>>> {
    Response::from_data(body.as_bytes().to_vec())
        .with_status_code(status)
        .with_header(header("Content-Type", content_type))
        .with_header(header("Cache-Control", "no-store"))
}

fn handle(request: Request, shared: &Shared) {
    let url = request.url().to_string();
    let path = url.split(['?', '#']).next().unwrap_or("").to_string();
    let js = "text/javascript; charset=utf-8";
    let response = match path.as_str() {
        "/" | "/index.html" => text(200, INDEX_HTML, "text/html; charset=utf-8"),
        "/app.js" => text(200, APP_JS, js),
        "/vendor/three.module.min.js" => text(200, THREE, js),
        "/vendor/controls/OrbitControls.js" => text(200, ORBIT, js),
        "/vendor/lines/LineSegments2.js" => text(200, LINE_SEGMENTS, js),
        "/vendor/lines/LineMaterial.js" => text(200, LINE_MATERIAL, js),
        "/vendor/lines/LineSegmentsGeometry.js" => text(200, LINE_GEOMETRY, js),
        "/api/state" => text(200, &shared.snapshot().1, "application/json"),
        "/api/events" => return events(request, shared),
        "/api/scene" => {
            let query = url.split_once('?').map(|(_, q)| q.split('#').next().unwrap_or("")).unwrap_or("");
            let node = form_urlencoded::parse(query.as_bytes()).find(|(k, _)| k == "node").map(|(_, v)| v.into_owned());
            match node {
                None => text(400, "which node? /api/scene?node=ID\n", "text/plain"),
                Some(node) => match shared.scene(&node) {
                    Ok(bytes) => Response::from_data(bytes.to_vec())
                        .with_header(header("Content-Type", "application/json"))
                        .with_header(header("Cache-Control", "no-store")),
                    Err((status, message)) => text(status, &(message + "\n"), "text/plain; charset=utf-8"),
                },
            }
        }
        _ => match path.strip_prefix("/files/") {
            Some(rel) => match resolve(&shared.out_dir, rel) {
                Ok(file) => match std::fs::read(&file) {
                    Ok(bytes) => Response::from_data(bytes)
                        .with_header(header("Content-Type", content_type(&file)))
                        .with_header(header("Cache-Control", "no-store")),
                    Err(_) => text(404, "not found\n", "text/plain"),
                },
                Err(status) => text(status, if status == 403 { "forbidden\n" } else { "not found\n" }, "text/plain"),
            },
            None => text(404, "not found\n", "text/plain"),
        },
    };
    let _ = request.respond(response);
}

/// The file `rel` names below `root`, or the status to refuse it with (403 outside, 404 missing).
pub fn resolve(root: &Path, rel: &str) -> Result<PathBuf, u16> {
    if rel.is_empty() || rel.contains(['\\', '%', '\0']) || rel.starts_with('/') {
        return Err(403);
    }
    let rel_path = Path::new(rel);
    if !rel_path.components().all(|c| matches!(c, Component::Normal(_))) {
        return Err(403);
    }
    let root = root.canonicalize().map_err(|_| 404u16)?;
    let file = root.join(rel_path).canonicalize().map_err(|_| 404u16)?;
    if !file.starts_with(&root) {
        return Err(403);
    }
    if !file.is_file() {
        return Err(404);
    }
    Ok(file)
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("glb") => "model/gltf-binary",
        Some("json") => "application/json",
        Some("png") => "image/png",
        Some("txt" | "script" | "obj" | "csv") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// A server-sent event stream: a comment every 15 s to keep it open, `changed` on every new
/// state. Ends when the client goes away.
fn events(request: Request, shared: &Shared) {
    let mut writer = request.into_writer();
    let head =
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
    let (mut seen, _) = shared.snapshot();
    if writer
        .write_all(head.as_bytes())
        .and_then(|_| writer.write_all(b": hello\n\n"))
        .and_then(|_| writer.flush())
        .is_err()
    {
        return;
    }
    loop {
        let now = shared.wait_change(seen, Duration::from_secs(15));
        let message: &[u8] = if now != seen { b"data: changed\n\n" } else { b": keep-alive\n\n" };
        seen = now;
        if writer.write_all(message).and_then(|_| writer.flush()).is_err() {
            return;
        }
    }
}
