//! The browser viewer behind `shellflow view` and `shellflow watch --view`: a small HTTP server
//! on the loopback interface only (axum on a tokio runtime in a background thread of its own).
//!
//! Every request first passes [`admission`]: the `Host` must be a loopback name with the served
//! port, an `Origin` the viewer's own, the method GET or HEAD (a refusal is 400, 403 or 405 with
//! its reason). It serves
//! - `/` and `/app.js`, `/vendor/…`: the embedded page and three.js (vendored, see `README.md`
//!   beside this file), so it works offline;
//! - `/files/REL`: files below the graph's output folder (the graph folder's `out/`) and nothing
//!   else ([`files::resolve`]: 403 outside, 404 missing);
//! - `/api/state`: JSON of the last run (node statuses and errors, the stats rows, per
//!   RobotExport the files its `manifest.json` lists, see [`files`]) with a `generation` counter
//!   and the server's `instance` (new at every start, so that a page sees a restart); with
//!   several graphs (`--beside`), the first one's at the top level and every one's under
//!   `sources`;
//! - `/api/scene?node=ID[&source=K][&format=json|packed]`: that node's output (in graph K, 0 the
//!   first) of the last run as the page's
//!   layered scene (`shellflow.scene/1`, built by `shellflow_nodes::viewdata` on the first
//!   request and kept while the output is unchanged; JSON, or packed for the page); 404 for an
//!   unknown node or one without output, 415 for an output the page cannot draw;
//! - `/api/events`: server-sent events: `hello` first (the instance, the generation and the alive
//!   interval), `changed` after every new state, `alive` every [`ALIVE_INTERVAL`], so that a
//!   page hearing nothing for a few intervals knows the server is gone.
//!
//! The command that owns the engine (a single run, or the watch loop) publishes each new state
//! and the run's outputs to [`Shared`]; the event streams watch its generation counter.
//!
//! (It was tiny_http first: tiny_http 0.12's connection pool can leave a new keep-alive
//! connection unserved when several arrive at once on a busy machine — the page then hung on one
//! of its scripts while the first run was computing.)

pub mod admission;
pub mod files;

use std::collections::HashMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::extract::{Request, State};
use axum::http::{header, StatusCode, Uri};
use axum::middleware::Next;
use axum::response::sse::{Event, Sse};
use axum::response::{IntoResponse, Response};
use futures_util::stream::{self, Stream};
use shellflow_engine::{Hash, Value};
use tokio::sync::watch;

use admission::Admission;

/// How often the event stream says it is alive.
pub const ALIVE_INTERVAL: Duration = Duration::from_secs(5);

/// The state shown by the page, shared by the runners and the server: one source per graph
/// shown (the first is the one given first on the command line; its output folder is the one
/// served).
pub struct Shared {
    /// The generation counter (bumped by every publish) and each source's last state.
    states: Mutex<(u64, Vec<serde_json::Value>)>,
    /// The generation of the current state, for the event streams.
    generation: watch::Sender<u64>,
    out_dir: PathBuf,
    labels: Vec<String>,
    outputs: Vec<Mutex<Outputs>>,
    /// Names this server process (the pid and the start time): a page that reconnects to
    /// another instance knows the server restarted.
    instance: String,
}

/// The outputs of a source's last run by node id, and the scenes built from them so far (by
/// output hash, so an output a rerun did not change keeps its scene).
#[derive(Default)]
struct Outputs {
    values: HashMap<String, Value>,
    scenes: HashMap<(Hash, SceneFormat), Arc<Vec<u8>>>,
}

/// How a scene is encoded (`shellflow_nodes::viewdata`): JSON, or packed (what the page loads).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SceneFormat {
    Json,
    Packed,
}

impl Shared {
    /// A viewer of the graphs labelled `labels` (at least one), serving the first one's
    /// `out_dir`.
    pub fn new(out_dir: PathBuf, labels: Vec<String>) -> Arc<Shared> {
        let empty = |label: &String| serde_json::json!({"label": label, "nodes": [], "stats": [], "exports": []});
        let started = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
        Arc::new(Shared {
            states: Mutex::new((0, labels.iter().map(empty).collect())),
            generation: watch::Sender::new(0),
            out_dir,
            outputs: labels.iter().map(|_| Mutex::new(Outputs::default())).collect(),
            labels,
            instance: format!("{}-{:x}", std::process::id(), started.as_nanos()),
        })
    }

    /// Replaces the outputs source `source`'s scenes are built from (call before
    /// [`Shared::publish`], so the page asking after the event sees them).
    pub fn publish_outputs(&self, source: usize, values: impl IntoIterator<Item = (String, Value)>) {
        let Some(outputs) = self.outputs.get(source) else { return };
        let mut guard = outputs.lock().unwrap_or_else(|e| e.into_inner());
        guard.values = values.into_iter().collect();
        let live: std::collections::HashSet<Hash> = guard.values.values().map(Value::hash).collect();
        guard.scenes.retain(|(hash, _), _| live.contains(hash));
    }

    /// The encoded scene of `node`'s output in source `source`, or the status to refuse with.
    pub fn scene(&self, source: usize, node: &str, format: SceneFormat) -> Result<Arc<Vec<u8>>, (u16, String)> {
        use shellflow_nodes::viewdata::{encode_json, encode_packed, scene_of};
        let outputs = self.outputs.get(source).ok_or((404, format!("no graph number {source}")))?;
        let value = {
            let guard = outputs.lock().unwrap_or_else(|e| e.into_inner());
            let value = guard.values.get(node).cloned().ok_or((404, format!("node \"{node}\" has no output")))?;
            if let Some(scene) = guard.scenes.get(&(value.hash(), format)) {
                return Ok(scene.clone());
            }
            value
        };
        // Built outside the lock: a large scene must not hold up the other requests.
        let scene = scene_of(&value)
            .ok_or((415, format!("node \"{node}\" outputs {}, which the viewer does not draw", value.type_name())))?;
        let bytes = Arc::new(match format {
            SceneFormat::Json => encode_json(&scene),
            SceneFormat::Packed => encode_packed(&scene),
        });
        let mut guard = outputs.lock().unwrap_or_else(|e| e.into_inner());
        guard.scenes.insert((value.hash(), format), bytes.clone());
        Ok(bytes)
    }

    /// Replaces source `source`'s state, bumps the generation and wakes the event streams.
    /// `state["exports"]` lists the RobotExport nodes ([`files::ExportEntry`]); for the first
    /// source (whose output folder is served) each gets the files its manifest lists now, for the
    /// others nothing is listed.
    pub fn publish(&self, source: usize, mut state: serde_json::Value) {
        if source >= self.labels.len() {
            return;
        }
        state["label"] = self.labels[source].clone().into();
        let exports: Vec<files::ExportEntry> = serde_json::from_value(state["exports"].take()).unwrap_or_default();
        let listings = if source == 0 { files::export_listings(&self.out_dir, &exports) } else { Vec::new() };
        state["exports"] = serde_json::to_value(listings).unwrap_or_default();
        let mut guard = self.states.lock().unwrap_or_else(|e| e.into_inner());
        guard.0 += 1;
        guard.1[source] = state;
        let generation = guard.0;
        drop(guard);
        self.generation.send_replace(generation);
    }

    /// The first source's state at the top level (what a single graph's page reads), every
    /// source's under `sources`, and the generation.
    fn state_json(&self) -> String {
        let guard = self.states.lock().unwrap_or_else(|e| e.into_inner());
        let mut state = guard.1[0].clone();
        state["generation"] = guard.0.into();
        state["instance"] = self.instance.clone().into();
        state["sources"] = guard.1.clone().into();
        state.to_string()
    }

    /// What the `hello` event says: this server's instance, the current generation and how often
    /// the stream says `alive`.
    fn hello(&self) -> String {
        let generation = *self.generation.borrow();
        let alive_ms = ALIVE_INTERVAL.as_millis() as u64;
        serde_json::json!({"instance": self.instance, "generation": generation, "alive_ms": alive_ms}).to_string()
    }
}

/// Starts the server on 127.0.0.1:`port` (0: any free port) in a background thread and returns
/// the address it listens on.
pub fn serve(port: u16, shared: Arc<Shared>) -> Result<SocketAddr, String> {
    let listener = std::net::TcpListener::bind(("127.0.0.1", port))
        .map_err(|e| format!("cannot listen on 127.0.0.1:{port}: {e}"))?;
    let addr = listener.local_addr().map_err(|e| format!("the server has no address: {e}"))?;
    let admission = Arc::new(Admission::for_port(addr.port()));
    listener.set_nonblocking(true).map_err(|e| format!("cannot listen on {addr}: {e}"))?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .thread_name("shellflow-viewer")
        .enable_io()
        .enable_time()
        .build()
        .map_err(|e| format!("cannot start the viewer's runtime: {e}"))?;
    std::thread::Builder::new()
        .name("shellflow-viewer".into())
        .spawn(move || {
            runtime.block_on(async move {
                let listener = match tokio::net::TcpListener::from_std(listener) {
                    Ok(l) => l,
                    Err(e) => return eprintln!("viewer: cannot listen on {addr}: {e}"),
                };
                let app = axum::Router::new()
                    .route("/api/events", axum::routing::get(events))
                    .fallback(handle)
                    .with_state(shared)
                    .layer(axum::middleware::from_fn_with_state(admission, admit));
                if let Err(e) = axum::serve(listener, app).await {
                    eprintln!("viewer: the server stopped: {e}");
                }
            })
        })
        .map_err(|e| format!("cannot start the viewer's thread: {e}"))?;
    Ok(addr)
}

const INDEX_HTML: &str = include_str!("assets/index.html");
const APP_JS: &str = include_str!("assets/app.js");
const THREE: &str = include_str!("assets/vendor/three.module.min.js");
const ORBIT: &str = include_str!("assets/vendor/controls/OrbitControls.js");
const LINE_SEGMENTS: &str = include_str!("assets/vendor/lines/LineSegments2.js");
const LINE_MATERIAL: &str = include_str!("assets/vendor/lines/LineMaterial.js");
const LINE_GEOMETRY: &str = include_str!("assets/vendor/lines/LineSegmentsGeometry.js");

fn reply(status: u16, content_type: &str, body: impl Into<axum::body::Body>) -> Response {
    let status = StatusCode::from_u16(status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    (
        status,
        [(header::CONTENT_TYPE, content_type.to_string()), (header::CACHE_CONTROL, "no-store".to_string())],
        body.into(),
    )
        .into_response()
}

fn plain(status: u16, message: impl Into<String>) -> Response {
    reply(status, "text/plain; charset=utf-8", message.into())
}

/// Serves a request only when [`Admission`] lets it in; otherwise answers why not.
async fn admit(State(admission): State<Arc<Admission>>, request: Request, next: Next) -> Response {
    match admission.check(request.method(), request.uri(), request.headers()) {
        Ok(()) => next.run(request).await,
        Err(refusal) => {
            let mut response = plain(refusal.status().as_u16(), format!("{refusal}\n"));
            if refusal.status() == StatusCode::METHOD_NOT_ALLOWED {
                response.headers_mut().insert(header::ALLOW, header::HeaderValue::from_static("GET, HEAD"));
            }
            response
        }
    }
}

/// Every request but the event stream. The path is taken as sent (not decoded or normalized),
/// so that `resolve` sees what the client asked for.
async fn handle(State(shared): State<Arc<Shared>>, uri: Uri) -> Response {
    let js = "text/javascript; charset=utf-8";
    match uri.path() {
        "/" | "/index.html" => reply(200, "text/html; charset=utf-8", INDEX_HTML),
        "/app.js" => reply(200, js, APP_JS),
        "/vendor/three.module.min.js" => reply(200, js, THREE),
        "/vendor/controls/OrbitControls.js" => reply(200, js, ORBIT),
        "/vendor/lines/LineSegments2.js" => reply(200, js, LINE_SEGMENTS),
        "/vendor/lines/LineMaterial.js" => reply(200, js, LINE_MATERIAL),
        "/vendor/lines/LineSegmentsGeometry.js" => reply(200, js, LINE_GEOMETRY),
        "/api/state" => reply(200, "application/json", shared.state_json()),
        "/api/scene" => {
            let query = uri.query().unwrap_or("");
            let param = |name: &str| {
                form_urlencoded::parse(query.as_bytes()).find(|(k, _)| k == name).map(|(_, v)| v.into_owned())
            };
            let Some(node) = param("node") else { return plain(400, "which node? /api/scene?node=ID\n") };
            let (format, content_type) = match param("format").as_deref() {
                None | Some("json") => (SceneFormat::Json, "application/json"),
                Some("packed") => (SceneFormat::Packed, "application/octet-stream"),
                Some(other) => return plain(400, format!("no scene format \"{other}\" (json or packed)\n")),
            };
            let source = match param("source").map(|s| s.parse::<usize>()) {
                None => 0,
                Some(Ok(k)) => k,
                Some(Err(_)) => return plain(400, "source is a graph's number: 0, 1, …\n"),
            };
            // Building a large scene takes a while: off the runtime's threads.
            let built = tokio::task::spawn_blocking(move || shared.scene(source, &node, format)).await;
            match built {
                Ok(Ok(bytes)) => reply(200, content_type, bytes.to_vec()),
                Ok(Err((status, message))) => plain(status, message + "\n"),
                Err(e) => plain(500, format!("the scene could not be built: {e}\n")),
            }
        }
        path => match path.strip_prefix("/files/") {
            Some(rel) => match files::resolve(&shared.out_dir, rel) {
                Ok(file) => match tokio::fs::read(&file).await {
                    Ok(bytes) => reply(200, files::content_type(&file), bytes),
                    Err(_) => plain(404, "not found\n"),
                },
                Err(status) => plain(status, if status == 403 { "forbidden\n" } else { "not found\n" }),
            },
            None => plain(404, "not found\n"),
        },
    }
}

/// A server-sent event stream: `hello` first (with a retry time of a second for the browser's
/// reconnection), `changed` after every new state, `alive` every [`ALIVE_INTERVAL`]. Ends when
/// the client goes away.
async fn events(State(shared): State<Arc<Shared>>) -> Sse<impl Stream<Item = Result<Event, std::convert::Infallible>>> {
    let mut generation = shared.generation.subscribe();
    generation.mark_unchanged();
    let hello = Event::default().event("hello").retry(Duration::from_secs(1)).data(shared.hello());
    let hello = stream::once(async { Ok(hello) });
    let changes = stream::unfold(generation, |mut generation| async move {
        generation.changed().await.ok()?;
        Some((Ok(Event::default().data("changed")), generation))
    });
    let mut ticks = tokio::time::interval_at(tokio::time::Instant::now() + ALIVE_INTERVAL, ALIVE_INTERVAL);
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let alive = stream::unfold(ticks, |mut ticks| async move {
        ticks.tick().await;
        Some((Ok(Event::default().event("alive").data("alive")), ticks))
    });
    Sse::new(futures_util::StreamExt::chain(hello, stream::select(changes, alive)))
}
