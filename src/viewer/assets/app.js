// The shellflow viewer page: draws the scenes /api/scene serves (shellflow.scene/1, built by
// shellflow_nodes::viewdata) with three.js, in one pane or two side by side with one shared
// camera; shows the Table 1 row, the pieces, each node's status and the exported files; and
// refreshes on every "changed" server-sent event, without a reload.
//
// It says what it cannot vouch for: when the server stops answering (the event stream breaks,
// or stays silent for three of its `alive` intervals) a banner says so and every pane is marked
// as what was served before, while the page reconnects (and reloads everything from a restarted
// server); after a graph that no longer loads, each pane of that graph is marked as the last
// good run. Pieces whose checks failed are outlined where they are drawn, with their failed
// checks in words beside them (the text the scene carries, shown as it is).
//
// With graphs beside the first (`--beside`), a node of graph K is `K:id` (the first graph's are
// plain ids). The view is in the URL
// (?left=ribs&right=1:ribs&piece=U00&color=flow&side=V&printed=500&on=mesh&off=walls), so a view
// can be bookmarked, shared and screenshotted again. Layers the user has not touched follow
// the data type (a mesh shows its U/V edges, a partition its patches and cuts, pieces their walls,
// paths, support, ribs and screws).
//
// Exposes window.shellflowState for tests: {loaded, generation, errors, pieces, compare,
// connection: {status: connecting | open | lost, instance, reconnects, restarts},
// panes: [{node, dataType, pieces, stale: why or null, marked: [pieces outlined as failed],
// drawn: {layer: primitives drawn}}], timing}.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { LineSegments2 } from 'three/addons/lines/LineSegments2.js';
import { LineSegmentsGeometry } from 'three/addons/lines/LineSegmentsGeometry.js';
import { LineMaterial } from 'three/addons/lines/LineMaterial.js';

const LAYERS = ['mesh', 'edgesU', 'edgesV', 'singularities', 'patches', 'cuts', 'walls', 'paths', 'travel',
  'support', 'ribs', 'screws', 'plate', 'checks'];
const DEFAULT_LAYERS = {
  Mesh: ['mesh', 'edgesU', 'edgesV', 'singularities'],
  Partition: ['patches', 'cuts', 'singularities'],
  // All pieces put back on the mesh: the support would stand off the surface in every direction.
  pieces: ['walls', 'paths', 'ribs', 'screws', 'checks'],
  piece: ['walls', 'paths', 'support', 'ribs', 'screws', 'plate', 'checks'],
};
// The colours of fab::view (the PNG renderer) for what the palette does not carry; the drawing
// and the legend both read them here.
const COLORS = { sharedCut: '#00b4d8', platform: '#707070', scaffold: '#9a8a6a', travel: '#b0b0b0', screw: '#101010',
  failed: '#e0115f' };
// fab::view::ramp, blue → green → yellow → red.
const RAMP = [[0.16, 0.25, 0.75], [0.10, 0.60, 0.80], [0.20, 0.70, 0.30], [0.95, 0.80, 0.15], [0.85, 0.15, 0.10]];

const $ = id => document.getElementById(id);
const ui = {
  left: $('node-left'), right: $('node-right'), compare: $('compare'), piece: $('piece'), color: $('color'),
  side: $('patch-side'), progress: $('progress'), boxes: [...document.querySelectorAll('#layers input[data-layer]')],
};

// The event stream's state (see "the connection to the server" below).
const connection = { status: 'connecting', instance: null, lostAt: 0, heardAt: Date.now(), aliveMs: 5000,
  reconnects: 0, restarts: 0, retries: 0 };

window.shellflowState = { loaded: false, generation: 0, errors: [], pieces: 0, compare: false, panes: [],
  connection: { status: 'connecting' } };

// ---- the view's settings, from and to the URL -----------------------------------------------

const query = new URLSearchParams(location.search);
const touched = new Map(); // layer → on/off, for the layers the user (or the URL) set
for (const [key, on] of [['on', true], ['off', false]]) {
  for (const name of (query.get(key) || '').split(',')) if (LAYERS.includes(name)) touched.set(name, on);
}
if (query.get('color')) ui.color.value = query.get('color');
if (query.get('side')) ui.side.value = query.get('side');
if (query.get('printed')) ui.progress.value = query.get('printed');
ui.compare.checked = query.has('right');
let wanted = { left: query.get('left'), right: query.get('right'), piece: query.get('piece') || '__all__' };
let rightChosen = !!wanted.right;
// Both sides of one partition: the same node beside itself.
if (ui.side.value === 'UV' && !wanted.right) { ui.compare.checked = true; wanted.right = wanted.left; rightChosen = true; }

function saveUrl() {
  const q = new URLSearchParams();
  if (ui.left.value) q.set('left', ui.left.value);
  if (ui.compare.checked && ui.right.value) q.set('right', ui.right.value);
  if (ui.piece.value && ui.piece.value !== '__all__') q.set('piece', ui.piece.value);
  if (ui.color.value !== 'height') q.set('color', ui.color.value);
  if (ui.side.value !== 'U') q.set('side', ui.side.value);
  if (ui.progress.value !== ui.progress.max) q.set('printed', ui.progress.value);
  const on = [...touched].filter(([, v]) => v).map(([k]) => k), off = [...touched].filter(([, v]) => !v).map(([k]) => k);
  if (on.length) q.set('on', on.join(','));
  if (off.length) q.set('off', off.join(','));
  history.replaceState(null, '', q.toString() ? '?' + q : location.pathname);
}

function layerOn(pane, name) {
  if (touched.has(name)) return touched.get(name);
  const type = pane.scene ? pane.scene.data_type : 'Mesh';
  const defaults = DEFAULT_LAYERS[type] || (ui.piece.value === '__all__' ? DEFAULT_LAYERS.pieces : DEFAULT_LAYERS.piece);
  return defaults.includes(name);
}

// ---- three.js: one renderer per pane, one camera for both ---------------------------------

const camera = new THREE.PerspectiveCamera(35, 1, 1, 100000);
camera.up.set(0, 0, 1); // shellflow's frames are z up (the build plate is z = 0)
const lineMaterials = new Set(); // fat-line materials need the pane's size in pixels
let webglError = null;

class Pane {
  constructor(element) {
    this.element = element;
    this.caption = element.querySelector('.caption');
    this.message = element.querySelector('.message');
    this.staleNote = element.querySelector('.stale');
    this.labelLayer = element.querySelector('.labels');
    this.labels = []; // {element, anchor: THREE.Vector3 in `object`'s frame, object}
    this.node = null;
    this.scene = null; // the shellflow.scene/1 JSON
    this.world = new THREE.Scene();
    this.world.background = new THREE.Color(0xfafaf8);
    const hemi = new THREE.HemisphereLight(0xffffff, 0x8a8a80, 2.2);
    hemi.position.set(0, 0, 1);
    const sun = new THREE.DirectionalLight(0xffffff, 1.3);
    sun.position.set(1, -1.5, 2);
    this.world.add(hemi, sun);
    this.root = new THREE.Group();
    this.world.add(this.root);
    this.objects = {}; // layer → [Object3D]
    this.counts = {}; // layer → primitives
    this.renderer = null;
    try {
      this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
      this.renderer.setPixelRatio(window.devicePixelRatio);
      element.appendChild(this.renderer.domElement);
    } catch (err) {
      webglError = 'WebGL is not available: ' + (err && err.message || err);
      this.message.textContent = webglError;
    }
    this.controls = new OrbitControls(camera, this.renderer ? this.renderer.domElement : element);
  }
  get visible() { return !this.element.hidden; }
}

const panes = [new Pane($('pane-left')), new Pane($('pane-right'))];
// Both controls move the one camera; keep their targets equal so neither jumps.
for (const [a, b] of [[0, 1], [1, 0]]) {
  panes[a].controls.addEventListener('change', () => panes[b].controls.target.copy(panes[a].controls.target));
}

function resize() {
  for (const pane of panes) {
    if (!pane.visible || !pane.renderer) continue;
    pane.renderer.setSize(pane.element.clientWidth || 400, pane.element.clientHeight || 400);
  }
  const el = panes[0].element;
  camera.aspect = (el.clientWidth || 400) / (el.clientHeight || 400);
  camera.updateProjectionMatrix();
  for (const m of lineMaterials) m.resolution.set(el.clientWidth || 400, el.clientHeight || 400);
  requestRender();
}
// The window, the panel or the connection banner may change the panes' size.
new ResizeObserver(resize).observe($('views'));
// Drawn on demand (a camera move, a new scene, a toggle), not every frame: an idle page costs
// nothing, which matters on a machine that is also running the pipeline.
let frameRequested = false;
function requestRender() {
  if (frameRequested) return;
  frameRequested = true;
  requestAnimationFrame(() => {
    frameRequested = false;
    for (const pane of panes) {
      if (!pane.visible || !pane.renderer) continue;
      pane.renderer.render(pane.world, camera);
      placeLabels(pane);
    }
  });
}
for (const pane of panes) pane.controls.addEventListener('change', requestRender);

// ---- colours --------------------------------------------------------------------------------

const colorCache = new Map();
function linear(hex) {
  let c = colorCache.get(hex);
  if (!c) { c = new THREE.Color(hex); colorCache.set(hex, c); }
  return c;
}
const RAMP_LUT = Array.from({ length: 256 }, (_, i) => {
  const f = i / 255 * (RAMP.length - 1), k = Math.min(Math.floor(f), RAMP.length - 2), t = f - k;
  const [r, g, b] = [0, 1, 2].map(j => RAMP[k][j] * (1 - t) + RAMP[k + 1][j] * t);
  return new THREE.Color().setRGB(r, g, b, THREE.SRGBColorSpace);
});
function ramp(x) { return RAMP_LUT[Math.round(Math.min(1, Math.max(0, Number.isFinite(x) ? x : 0)) * 255)]; }
function rampCss(x) { return '#' + ramp(x).getHexString(); }
function familyColor(scene, side) { return side === 'V' ? scene.palette.v : scene.palette.u; }
function lighten(hex, t) { return '#' + new THREE.Color(hex).lerp(new THREE.Color(0xffffff), t).getHexString(); }
function patchColor(scene, i) { return scene.palette.patches[i % scene.palette.patches.length]; }
function singularityColor(scene, valence) {
  const found = scene.palette.singularities.find(([k]) => k === String(valence));
  return (found || scene.palette.singularities[3])[1];
}

// ---- geometry builders ------------------------------------------------------------------------

// Quads as a triangle soup with a colour per face (flat shading shows the facets).
function quadSurface(positions, quads, faceColor, material) {
  const nq = quads.length / 4, pos = new Float32Array(nq * 18), col = new Float32Array(nq * 18);
  for (let q = 0; q < nq; q++) {
    const c = linear(faceColor(q)), v = quads.subarray ? quads.subarray(q * 4, q * 4 + 4) : quads.slice(q * 4, q * 4 + 4);
    [v[0], v[1], v[2], v[0], v[2], v[3]].forEach((vi, k) => {
      const o = (q * 6 + k) * 3;
      pos[o] = positions[vi * 3]; pos[o + 1] = positions[vi * 3 + 1]; pos[o + 2] = positions[vi * 3 + 2];
      col[o] = c.r; col[o + 1] = c.g; col[o + 2] = c.b;
    });
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.computeVertexNormals();
  return [new THREE.Mesh(g, material), nq];
}

function surfaceMaterial(opts = {}) {
  return new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide, polygonOffset: true,
    polygonOffsetFactor: 1, polygonOffsetUnits: 1, ...opts });
}

// Segments (flat xyz pairs) as screen-space lines `width` pixels wide, one colour or per-vertex.
function fatLines(segments, colors, hex, width) {
  if (!segments.length) return [null, 0];
  const g = new LineSegmentsGeometry();
  g.setPositions(segments);
  if (colors) g.setColors(colors);
  const m = new LineMaterial({ color: colors ? 0xffffff : linear(hex), linewidth: width, vertexColors: !!colors });
  const el = panes[0].element;
  m.resolution.set(el.clientWidth || 400, el.clientHeight || 400);
  lineMaterials.add(m);
  return [new LineSegments2(g, m), segments.length / 6];
}

function edgeSegments(positions, pairs) {
  const out = new Float32Array(pairs.length * 3);
  for (let i = 0; i < pairs.length; i++) {
    const v = pairs[i] * 3;
    out[i * 3] = positions[v]; out[i * 3 + 1] = positions[v + 1]; out[i * 3 + 2] = positions[v + 2];
  }
  return out;
}

let discTexture = null;
function disc() {
  if (discTexture) return discTexture;
  const c = document.createElement('canvas');
  c.width = c.height = 64;
  const ctx = c.getContext('2d');
  ctx.fillStyle = '#fff';
  ctx.beginPath(); ctx.arc(32, 32, 30, 0, 2 * Math.PI); ctx.fill();
  discTexture = new THREE.CanvasTexture(c);
  return discTexture;
}

// Points (flat xyz) as discs in front of everything: `size` pixels wide (marks such as
// singularities), or with `worldSize`, that many millimetres wide, so that they shrink with the
// distance (screw points: a thousand of them must not cover the shell seen whole).
function dots(points, colors, hex, size, worldSize = 0) {
  if (!points.length) return [null, 0];
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(Float32Array.from(points), 3));
  if (colors) g.setAttribute('color', new THREE.BufferAttribute(Float32Array.from(colors), 3));
  const m = new THREE.PointsMaterial({ size: worldSize || size, sizeAttenuation: worldSize > 0, map: disc(),
    alphaTest: 0.5, color: colors ? 0xffffff : linear(hex), vertexColors: !!colors, depthTest: false });
  const p = new THREE.Points(g, m);
  p.renderOrder = 10;
  return [p, points.length / 3];
}

// ---- a pane's scene → three.js objects, one list per layer --------------------------------

function build(pane, ranges) {
  for (const m of lineMaterials) if (m.__pane === pane) lineMaterials.delete(m);
  pane.world.remove(pane.root);
  pane.root.traverse(o => { if (o.geometry) o.geometry.dispose(); if (o.material) o.material.dispose(); });
  pane.root = new THREE.Group();
  pane.world.add(pane.root);
  pane.objects = Object.fromEntries(LAYERS.map(l => [l, []]));
  pane.counts = Object.fromEntries(LAYERS.map(l => [l, 0]));
  pane.labelLayer.replaceChildren();
  pane.labels = [];
  pane.marked = [];
  const scene = pane.scene;
  if (!scene) return;
  const add = (layer, parent, [object, count]) => {
    if (!object) return;
    parent.add(object);
    object.userData.count = count;
    pane.objects[layer].push(object);
    pane.counts[layer] += count;
    if (object.material && object.material.isLineMaterial) object.material.__pane = pane;
  };
  const piece = ui.piece.value === '__all__' ? null : scene.pieces.find(p => p.name === ui.piece.value);
  if (ui.piece.value !== '__all__' && !piece && scene.pieces.length) {
    pane.message.textContent = 'no piece ' + ui.piece.value + ' here';
  }
  // "UV": side U in the left pane, side V in the right one.
  const side = ui.side.value === 'UV' ? (pane === panes[1] ? 1 : 0) : ui.side.value === 'V' ? 1 : 0;

  // The mesh layers, in mesh coordinates (or in the chosen piece's frame).
  const meshGroup = new THREE.Group();
  if (piece) {
    meshGroup.matrix.fromArray(piece.to_mesh).invert();
    meshGroup.matrixAutoUpdate = false;
  }
  pane.root.add(meshGroup);
  const m = scene.mesh;
  add('mesh', meshGroup, quadSurface(m.positions, m.quads, () => scene.palette.surface, surfaceMaterial()));
  add('edgesU', meshGroup, fatLines(edgeSegments(m.positions, m.edges_u), null, scene.palette.u, 1.2));
  add('edgesV', meshGroup, fatLines(edgeSegments(m.positions, m.edges_v), null, scene.palette.v, 1.2));
  add('singularities', meshGroup, dots(m.singularities.flatMap(s => s.position),
    m.singularities.flatMap(s => { const c = linear(singularityColor(scene, s.valence)); return [c.r, c.g, c.b]; }), null, 12));
  if (scene.partition) {
    const s = scene.partition.sides[side];
    add('patches', meshGroup, quadSurface(m.positions, m.quads,
      f => s.face_patch[f] === 4294967295 ? scene.palette.surface : patchColor(scene, s.face_patch[f]), surfaceMaterial()));
    add('cuts', meshGroup, fatLines(edgeSegments(m.positions, s.cut), null, scene.palette.cut, 3.5));
    add('cuts', meshGroup, fatLines(edgeSegments(m.positions, s.shared), null, COLORS.sharedCut, 4.5));
  }

  // Screw discs: 8 mm, or a 150th of the mesh where that is larger, to be seen from afar.
  const [lo, hi] = scene.bbox;
  const screwSize = Math.max(8, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 150);
  // The pieces, each in its print frame (one piece) or put back on the mesh (all).
  // Each move's type is an index into segment_names.
  const names = scene.ranges.segment_names;
  const segmentCode = Object.fromEntries(['wall', 'rib', 'transition', 'platform', 'scaffold', 'support_transition']
    .map(n => [n, names.indexOf(n)]));
  const mode = ui.color.value;
  const span = (r, pad) => r[1] > r[0] ? r : [r[0] - pad, r[1] + pad];
  const [hLo, hHi] = span(ranges.h, 0.5), [fLo, fHi] = span(ranges.flow, 1);
  for (const p of piece ? [piece] : scene.pieces) {
    const group = new THREE.Group();
    if (!piece) { group.matrix.fromArray(p.to_mesh); group.matrixAutoUpdate = false; }
    pane.root.add(group);
    const family = familyColor(scene, p.side);
    if (p.wall) {
      add('walls', group, quadSurface(p.wall.positions, p.wall.quads, () => lighten(family, 0.55),
        surfaceMaterial({ transparent: true, opacity: 0.55, depthWrite: false })));
    }
    // Per layer: segments, per-vertex colours (or null) and each segment's move number in the
    // piece's print order, for the print-progress slider.
    const seg = { paths: [[], [], []], ribs: [[], null, []], support: [[], [], []], travel: [[], null, []] };
    const famC = linear(family);
    // The move ending at a point starts at the point before it in the piece's sequence (for a
    // path's first point, the previous path's last point).
    let prev = null, moves = 0;
    for (const path of p.paths) {
      const pts = path.points;
      const stripColor = linear(patchColor(scene, path.strip || 0));
      for (let i = 0; i < path.segment.length; i++) {
        const s = path.segment[i], b = i * 3;
        const from = i > 0 ? [pts[b - 3], pts[b - 2], pts[b - 1]] : prev;
        if (!from) continue;
        const move = moves++;
        const push = (layer, c) => {
          layer[0].push(from[0], from[1], from[2], pts[b], pts[b + 1], pts[b + 2]);
          if (c) layer[1].push(c.r, c.g, c.b, c.r, c.g, c.b);
          layer[2].push(move);
        };
        if (s === segmentCode.wall) {
          let c = famC;
          if (mode === 'height') c = ramp((path.h[i] - hLo) / (hHi - hLo));
          else if (mode === 'flow') c = ramp((path.flow[i] - fLo) / (fHi - fLo));
          else if (mode === 'strip') c = stripColor;
          push(seg.paths, c);
        } else if (s === segmentCode.rib) {
          push(seg.ribs, null);
        } else if (s === segmentCode.platform || s === segmentCode.scaffold) {
          push(seg.support, linear(s === segmentCode.platform ? COLORS.platform : COLORS.scaffold));
        } else if (s === segmentCode.transition || s === segmentCode.support_transition) {
          push(seg.travel, null);
        }
      }
      const n = pts.length;
      if (n >= 3) prev = [pts[n - 3], pts[n - 2], pts[n - 1]];
    }
    const printed = (layer, [segments, colors, order], hex, width) => {
      const made = fatLines(segments, colors, hex, width);
      if (made[0]) made[0].userData.progress = { order, moves };
      add(layer, group, made);
    };
    printed('paths', seg.paths, null, 1.6);
    printed('ribs', seg.ribs, scene.palette.cut, 2.6);
    printed('support', seg.support, null, 1.4);
    printed('travel', seg.travel, COLORS.travel, 1);
    if (piece) add('screws', group, dots(p.screws, null, COLORS.screw, 0, screwSize));
    if (p.failures.length) markFailed(pane, p, group, made => add('checks', group, made));
  }
  if (!piece) add('screws', pane.root, dots(scene.screws, null, COLORS.screw, 0, screwSize));
  if (piece && piece.on_plate) {
    const box = new THREE.Box3();
    for (let i = 0; i < piece.paths.length; i++) {
      const pts = piece.paths[i].points;
      for (let k = 0; k < pts.length; k += 3) box.expandByPoint(new THREE.Vector3(pts[k], pts[k + 1], pts[k + 2]));
    }
    if (!box.isEmpty()) {
      const c = box.getCenter(new THREE.Vector3()), s = box.getSize(new THREE.Vector3());
      const size = Math.ceil(Math.max(s.x, s.y) * 1.3 / 50) * 50 || 100;
      const grid = new THREE.GridHelper(size, size / 10, 0x999999, 0xdddddd);
      grid.rotation.x = Math.PI / 2;
      grid.position.set(Math.round(c.x / 10) * 10, Math.round(c.y / 10) * 10, 0);
      add('plate', pane.root, [grid, 1]);
    }
  }
}

// A piece whose checks failed: its outline where it is drawn (the border of its wall, in its
// own frame, so it follows the piece onto the mesh or the plate; before Offset, without a wall,
// the box of its wall paths) and a label on it with the failed checks, one line each, in the
// words the scene carries.
function markFailed(pane, p, group, add) {
  const [segments, anchor] = p.wall && p.wall.quads.length ? wallBorder(p.wall) : pathBox(p.paths);
  if (!segments.length) return;
  const [outline] = fatLines(segments, null, COLORS.failed, 3);
  add([outline, 1]);
  const label = document.createElement('div');
  label.className = 'check-label';
  label.dataset.piece = p.name;
  label.innerHTML = '<b>' + escapeHtml(p.name) + ': ' + p.failures.length + ' failed check' + (p.failures.length > 1 ? 's' : '') +
    '</b>' + p.failures.map(f => '<div class="failure">' + escapeHtml(f) + '</div>').join('');
  label.title = p.name + ' failed:\n' + p.failures.join('\n');
  pane.labelLayer.appendChild(label);
  pane.labels.push({ element: label, anchor, object: outline });
  pane.marked.push(p.name);
}

// The edges of a wall that belong to one quad only, as segments, and the wall vertex nearest
// its centroid (where the label goes: on the piece).
function wallBorder({ positions, quads }) {
  const n = positions.length / 3, uses = new Map();
  for (let f = 0; f < quads.length; f += 4) {
    for (let k = 0; k < 4; k++) {
      const a = quads[f + k], b = quads[f + (k + 1) % 4], key = Math.min(a, b) * n + Math.max(a, b);
      uses.set(key, (uses.get(key) || 0) + 1);
    }
  }
  const segments = [];
  for (const [key, count] of uses) {
    if (count !== 1) continue;
    const a = Math.floor(key / n), b = key % n;
    segments.push(positions[a * 3], positions[a * 3 + 1], positions[a * 3 + 2], positions[b * 3], positions[b * 3 + 1], positions[b * 3 + 2]);
  }
  const centroid = new THREE.Vector3(), v = new THREE.Vector3();
  for (let i = 0; i < n; i++) centroid.add(v.fromArray(positions, i * 3));
  centroid.divideScalar(n || 1);
  let nearest = centroid.clone(), best = Infinity;
  for (let i = 0; i < n; i++) {
    const d = v.fromArray(positions, i * 3).distanceToSquared(centroid);
    if (d < best) { best = d; nearest.copy(v); }
  }
  return [segments, nearest];
}

// The twelve edges of the box of a piece's wall paths, and its top centre.
function pathBox(paths) {
  const box = new THREE.Box3(), v = new THREE.Vector3();
  for (const path of paths) {
    if (path.kind !== 'wall') continue;
    for (let k = 0; k + 2 < path.points.length; k += 3) box.expandByPoint(v.fromArray(path.points, k));
  }
  if (box.isEmpty()) return [[], null];
  const [a, b] = [box.min, box.max];
  const corner = i => [i & 1 ? b.x : a.x, i & 2 ? b.y : a.y, i & 4 ? b.z : a.z];
  const edges = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]];
  return [edges.flatMap(([i, j]) => [...corner(i), ...corner(j)]), new THREE.Vector3((a.x + b.x) / 2, (a.y + b.y) / 2, b.z)];
}

// Puts each failed piece's label on its piece as the camera sees it now (hidden with the
// outline's layer, or out of view), inside the pane, a label that would cover another one moved
// down below it.
function placeLabels(pane) {
  const width = pane.element.clientWidth, height = pane.element.clientHeight, v = new THREE.Vector3();
  const shown = [];
  for (const { element, anchor, object } of pane.labels) {
    object.updateWorldMatrix(true, false);
    v.copy(anchor).applyMatrix4(object.matrixWorld).project(camera);
    const seen = object.visible && v.z < 1 && Math.abs(v.x) <= 1 && Math.abs(v.y) <= 1;
    element.hidden = !seen;
    if (!seen) continue;
    const w = element.offsetWidth, h = element.offsetHeight;
    // (x, y): the label's left edge and its bottom, where the anchor is.
    shown.push({ element, w, h, x: Math.max(0, Math.min((v.x + 1) / 2 * width, width - w)), y: Math.max((1 - v.y) / 2 * height, h) });
  }
  shown.sort((a, b) => a.y - b.y);
  const placed = [];
  for (const label of shown) {
    let over;
    while ((over = placed.find(o => label.x < o.x + o.w && o.x < label.x + label.w && label.y - label.h < o.y && o.y - o.h < label.y))) {
      label.y = over.y + label.h + 2;
    }
    placed.push(label);
    label.element.style.transform = 'translate(' + label.x.toFixed(0) + 'px,' + (label.y - label.h).toFixed(0) + 'px)';
  }
}

// The print-progress slider: each piece drawn up to the same share of its moves, in print order.
function applyProgress(pane) {
  const share = Number(ui.progress.value) / Number(ui.progress.max);
  $('progress-label').textContent = share >= 1 ? 'all' : (100 * share).toFixed(0) + ' %';
  for (const layer of ['paths', 'ribs', 'support', 'travel']) {
    for (const o of pane.objects[layer] || []) {
      const { order, moves } = o.userData.progress || {};
      if (!order) continue;
      const upTo = share * moves;
      let lo = 0, hi = order.length; // the segments with a move number below upTo
      while (lo < hi) { const mid = (lo + hi) >> 1; if (order[mid] < upTo) lo = mid + 1; else hi = mid; }
      o.geometry.instanceCount = share >= 1 ? order.length : lo;
    }
  }
}

function applyVisibility(pane) {
  for (const layer of LAYERS) for (const o of pane.objects[layer] || []) o.visible = layerOn(pane, layer);
  if (pane.objects.patches && pane.objects.patches.length && layerOn(pane, 'patches')) {
    for (const o of pane.objects.mesh) o.visible = false; // patches colour the same faces
  }
  placeLabels(pane);
}

// Primitives drawn per layer: those of the visible objects, up to the print progress.
function drawn(pane) {
  const out = {};
  for (const layer of LAYERS) {
    out[layer] = (pane.objects[layer] || []).filter(o => o.visible)
      .reduce((n, o) => n + Math.min(o.userData.count, o.geometry && o.geometry.isInstancedBufferGeometry
        ? o.geometry.instanceCount : Infinity), 0);
  }
  return out;
}

// Puts the camera where it sees everything drawn, from the front-left, above.
function frame() {
  const box = new THREE.Box3();
  for (const pane of panes) if (pane.visible) { pane.root.updateMatrixWorld(true); box.union(new THREE.Box3().setFromObject(pane.root)); }
  if (box.isEmpty()) return false;
  const c = box.getCenter(new THREE.Vector3()), r = box.getSize(new THREE.Vector3()).length() / 2 || 1;
  const fov = Math.min(camera.fov, camera.fov * camera.aspect) * Math.PI / 180;
  const dir = new THREE.Vector3(-0.55, -1.0, 0.75).normalize();
  camera.position.copy(c).addScaledVector(dir, 0.85 * r / Math.sin(fov / 2));
  camera.near = r / 100; camera.far = r * 100; camera.updateProjectionMatrix();
  for (const pane of panes) pane.controls.target.copy(c);
  camera.lookAt(c);
  for (const pane of panes) pane.controls.update();
  requestRender();
  return true;
}

// ---- the panel ------------------------------------------------------------------------------

function escapeHtml(s) {
  return String(s).replace(/[&<>"]/g, c => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
}
const fmt = (x, d) => x === null || x === undefined ? '–' : Number(x).toFixed(d);

// Every graph shown: the first one's state, or each one's under `sources` (`--beside`).
function sources() { return state.sources && state.sources.length ? state.sources : [state]; }
const several = () => sources().length > 1;

// A node's key in the selects and the URL: its id in the first graph, `K:id` in graph K.
const keyOf = (source, id) => source ? source + ':' + id : id;
function parseKey(key) {
  const m = /^(\d+):(.*)$/.exec(key || '');
  if (m && Number(m[1]) > 0 && Number(m[1]) < sources().length) return { source: Number(m[1]), id: m[2] };
  return { source: 0, id: key || '' };
}
// How a node is named on the page: its id, after its graph's label when there are several.
function nodeName(key) {
  const { source, id } = parseKey(key);
  return several() ? sources()[source].label + ' · ' + id : id;
}

function renderStats() {
  const tables = sources().map(s => s.table).filter(t => t && t.rows.length);
  const t = tables.length ? { columns: tables[0].columns, rows: tables.flatMap(t => t.rows) } : null;
  if (!t) { $('stats').textContent = 'no finished chain (no node outputs Pieces or Export)'; return; }
  // Transposed: a row per column of the paper's table, a column per variant.
  let html = '<table><tr><th></th>' + t.rows.map(r => '<th>' + escapeHtml(r[0]) + '</th>').join('') + '</tr>';
  for (let c = 1; c < t.columns.length; c++) {
    html += '<tr><td>' + escapeHtml(t.columns[c]) + '</td>' + t.rows.map(r => '<td class="num">' + escapeHtml(r[c]) + '</td>').join('') + '</tr>';
  }
  $('stats').innerHTML = html + '</table>';
}

function renderPieces() {
  let html = '';
  for (const pane of panes) {
    if (!pane.visible || !pane.scene || !pane.scene.pieces.length) continue;
    html += '<table><tr><th colspan=8>' + escapeHtml(nodeName(pane.node)) + ' (' + escapeHtml(pane.scene.data_type) + ')</th></tr>' +
      '<tr><th>piece</th><th>faces</th><th>paths</th><th>time h</th><th>support</th><th>extent mm</th><th>tilt°</th><th>checks</th></tr>';
    for (const p of pane.scene.pieces) {
      const r = p.row, ext = r.extent_mm.map(x => x.toFixed(0)).join('×');
      const checks = p.failures.length
        ? '<span class="bad">✗ ' + p.failures.length + ' failed</span>' : '<span class="good">ok</span>';
      html += '<tr data-piece="' + escapeHtml(p.name) + '" style="cursor:pointer"><td>' + escapeHtml(p.name) + '</td><td class="num">' + r.faces +
        '</td><td class="num">' + r.wall_paths + '+' + r.support_paths + '</td><td class="num">' + fmt(r.time_h, 2) +
        '</td><td class="num">' + fmt(r.support_share_pct, 0) + '%</td><td class="num">' + ext + '</td><td class="num">' +
        fmt(r.max_tilt_deg, 0) + '</td><td>' + checks + '</td></tr>';
    }
    const failing = pane.scene.pieces.filter(p => p.failures.length);
    if (failing.length) {
      html += '<tr><td colspan=8 class="failures">' + failing.map(p => '<div class="bad">' + escapeHtml(p.name) + ' failed ' +
        p.failures.length + ' check' + (p.failures.length > 1 ? 's' : '') + ':</div><ul>' +
        p.failures.map(f => '<li>' + escapeHtml(f) + '</li>').join('') + '</ul>').join('') + '</td></tr>';
    }
    if (pane.scene.decimated) {
      html += '<tr><td colspan=8>showing every ' + pane.scene.decimated.wall_path_stride + 'th wall path of ' +
        pane.scene.decimated.path_points + ' points</td></tr>';
    }
    html += '</table>';
  }
  $('pieces').innerHTML = html || 'this node has no pieces (pieces start at Paths)';
  for (const row of $('pieces').querySelectorAll('tr[data-piece]')) {
    row.addEventListener('click', () => { ui.piece.value = row.dataset.piece; changed({ reframe: true }); });
  }
}

// Every problem of every graph, as lines: load errors, then each failed node's error.
function problems() {
  return sources().flatMap(src => {
    const where = several() ? src.label + ': ' : '';
    return [...(src.load_error ? [where + src.load_error] : []),
      ...(src.nodes || []).filter(n => n.error).map(n => where + n.id + ': ' + n.error)];
  });
}

function renderNodes() {
  let html = '';
  for (const src of sources()) {
    if (src.load_error) html += '<pre class="error">' + escapeHtml(src.load_error) + '</pre>';
    html += '<table>' + (several() ? '<tr><th colspan=4>' + escapeHtml(src.label) + '</th></tr>' : '') +
      '<tr><th>node</th><th>kind</th><th>status</th><th>ms</th></tr>' + (src.nodes || []).map(n =>
      '<tr><td>' + escapeHtml(n.id) + '</td><td>' + escapeHtml(n.kind) + '</td><td class="' + escapeHtml(n.status) + '">' +
      escapeHtml(n.status) + (n.error ? '<pre class="error">' + escapeHtml(n.error) + '</pre>' : '') + '</td><td class="num">' +
      fmt(n.ms, 1) + '</td></tr>').join('') + '</table>';
  }
  $('nodes').innerHTML = html;
  $('errors').innerHTML = problems().map(p => '<pre class="error">' + escapeHtml(p) + '</pre>').join('');
  renderFiles();
}

// Per RobotExport of the first graph, the files its manifest.json lists now (the server reads
// it; files of an earlier run that the manifest no longer lists are not there), the piece
// folders' files on one line each.
function renderFiles() {
  const link = f => '<a href="/files/' + f.split('/').map(encodeURIComponent).join('/') + '" download title="out/' +
    escapeHtml(f) + '">' + escapeHtml(f.split('/').pop()) + '</a>';
  let html = '';
  for (const e of state.exports || []) {
    html += '<div class="export"><b>' + escapeHtml(e.node) + '</b>' + (e.dir !== null ? ' → out/' + escapeHtml(e.dir) : '') + '</div>';
    if (e.problem) html += '<div class="bad">' + escapeHtml(e.problem) + '</div>';
    const prefix = e.dir ? e.dir + '/' : '';
    const folders = new Map(); // '' for the export folder's own files, else a piece folder
    for (const f of e.files) {
      const rest = f.slice(prefix.length), cut = rest.indexOf('/');
      const folder = cut < 0 ? '' : rest.slice(0, cut);
      if (!folders.has(folder)) folders.set(folder, []);
      folders.get(folder).push(f);
    }
    for (const [folder, files] of folders) {
      html += '<div class="files">' + (folder ? escapeHtml(folder) + ': ' : '') + files.map(link).join(' · ') + '</div>';
    }
    if (e.missing.length) {
      html += '<div class="bad">listed in the manifest but not there: ' + e.missing.map(escapeHtml).join(', ') + '</div>';
    }
  }
  $('files').innerHTML = html || 'this graph exports nothing (no RobotExport node)';
}

function renderLegend(ranges) {
  const shown = panes.filter(p => p.visible && p.scene);
  const s = shown.length ? shown[0].scene : null;
  if (!s) { $('legend').innerHTML = ''; return; }
  // A layer is in the legend when some pane draws it.
  const drawnAnywhere = layer => shown.some(pane => layerOn(pane, layer) && pane.counts[layer] > 0);
  const items = [];
  const swatch = (hex, label) => '<span class="swatch" style="background:' + hex + '"></span>' + escapeHtml(label);
  if (drawnAnywhere('edgesU')) items.push(swatch(s.palette.u, 'U edges'));
  if (drawnAnywhere('edgesV')) items.push(swatch(s.palette.v, 'V edges'));
  if (drawnAnywhere('patches')) {
    items.push(ui.side.value === 'UV' ? 'patches of side U (left), V (right)' : 'patches of side ' + ui.side.value);
  }
  if (drawnAnywhere('cuts')) items.push(swatch(s.palette.cut, 'cut') + swatch(COLORS.sharedCut, 'cut on both sides'));
  if (drawnAnywhere('singularities')) items.push(['2', '6', '8'].map(v => swatch(singularityColor(s, v), 'D' + v)).join(''));
  if (drawnAnywhere('paths')) {
    const mode = ui.color.value;
    if (mode === 'height' || mode === 'flow') {
      const r = mode === 'height' ? ranges.h : ranges.flow, unit = mode === 'height' ? 'layer height (mm)' : 'flow (mm³/s)';
      items.push(escapeHtml(unit) + '<div class="bar" style="background:linear-gradient(to right,' +
        [0, 0.25, 0.5, 0.75, 1].map(rampCss).join(',') + ')"></div><div class="ends"><span>' + fmt(r[0], 2) +
        '</span><span>' + fmt(r[1], 2) + '</span></div>');
    } else if (mode === 'strip') {
      items.push('paths by strip, in print order: ' + [0, 1, 2, 3, 4].map(i => swatch(patchColor(s, i), String(i + 1))).join('') + ' …');
    } else {
      items.push(swatch(s.palette.u, 'U paths') + swatch(s.palette.v, 'V paths'));
    }
  }
  if (drawnAnywhere('ribs')) items.push(swatch(s.palette.cut, 'ribs'));
  if (drawnAnywhere('support')) items.push(swatch(COLORS.platform, 'platform') + swatch(COLORS.scaffold, 'scaffold'));
  if (drawnAnywhere('travel')) items.push(swatch(COLORS.travel, 'moves without extrusion'));
  if (drawnAnywhere('screws')) items.push(swatch(COLORS.screw, 'screw points'));
  if (drawnAnywhere('checks')) items.push(swatch(COLORS.failed, 'piece with failed checks'));
  $('legend').innerHTML = items.map(i => '<div>' + i + '</div>').join('');
}

// ---- keeping it all current -------------------------------------------------------------------

let state = { nodes: [] };
let viewable = [];

function fillNodeSelects() {
  viewable = sources().flatMap((src, k) => (src.nodes || []).filter(n => n.viewable).map(n => ({ ...n, key: keyOf(k, n.id), source: k })));
  const option = n => '<option value="' + escapeHtml(n.key) + '">' + escapeHtml(n.id) + ' (' + escapeHtml(n.output) +
    (n.error ? ', failed' : '') + ')</option>';
  const options = several()
    ? sources().map((src, k) => '<optgroup label="' + escapeHtml(src.label) + '">' +
      viewable.filter(n => n.source === k).map(option).join('') + '</optgroup>').join('')
    : viewable.map(option).join('');
  for (const [select, key] of [[ui.left, 'left'], [ui.right, 'right']]) {
    const keep = select.value || wanted[key];
    select.innerHTML = options;
    // Until the user picks the right pane's node, it follows the left one (a graph beside may
    // only now have published its nodes).
    const followsLeft = key === 'right' && !rightChosen;
    if (!followsLeft && viewable.some(n => n.key === keep)) select.value = keep;
    else select.value = key === 'left' ? defaultLeft() : defaultRight();
  }
  ui.right.disabled = !ui.compare.checked;
}

// The first graph's last piece stage, else its last viewable node.
function defaultLeft() {
  const first = viewable.filter(n => n.source === 0);
  const pieces = first.filter(n => !['Mesh', 'Partition'].includes(n.output));
  return (pieces.length ? pieces[pieces.length - 1] : first[first.length - 1] || {}).key || '';
}
// The same node in the next graph (a variant file), else another node with the left one's type
// (a variant branch), else the one before it.
function defaultRight() {
  const left = viewable.find(n => n.key === ui.left.value);
  if (left && several()) {
    const twin = viewable.find(n => n.source === (left.source + 1) % sources().length && n.id === left.id);
    if (twin) return twin.key;
  }
  const same = viewable.filter(n => left && n.source === left.source && n.output === left.output && n.key !== left.key);
  if (same.length) return same[same.length - 1].key;
  const i = viewable.findIndex(n => n.key === ui.left.value);
  return (viewable[i > 0 ? i - 1 : 0] || {}).key || '';
}

function fillPieceSelect() {
  const names = [...new Set(panes.filter(p => p.visible && p.scene).flatMap(p => p.scene.pieces.map(x => x.name)))].sort();
  const keep = ui.piece.value !== '__all__' ? ui.piece.value : wanted.piece;
  ui.piece.innerHTML = '<option value="__all__">all pieces, assembled</option>' +
    names.map(n => '<option value="' + escapeHtml(n) + '">' + escapeHtml(n) + '</option>').join('');
  ui.piece.value = names.includes(keep) ? keep : '__all__';
  wanted.piece = '__all__';
}

async function loadScene(pane, node, generation) {
  pane.node = node;
  pane.message.textContent = '';
  if (!node) {
    pane.scene = null;
    pane.message.textContent = 'no node of this graph outputs what the viewer draws (Mesh, Partition, Paths … Pieces)';
    return null;
  }
  const { source, id } = parseKey(node);
  const response = await fetch('/api/scene?format=packed&source=' + source + '&node=' + encodeURIComponent(id) +
    '&g=' + generation, { cache: 'no-store' });
  if (!response.ok) {
    pane.scene = null;
    const why = (await response.text()).trim();
    pane.message.textContent = why;
    return null; // a failed node's error is reported with the node
  }
  pane.scene = unpack(await response.arrayBuffer());
  return null;
}

// A packed scene (viewdata::encode_packed): a u32 header length, the JSON header, padding to 4
// bytes, then the arrays the header refers to as {$buffer, offset, count}; they become typed
// arrays over the same bytes, without copying or parsing numbers.
function unpack(buffer) {
  const length = new DataView(buffer).getUint32(0, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, length)));
  const base = (4 + length + 3) & ~3;
  const types = { f32: Float32Array, u32: Uint32Array, u16: Uint16Array, u8: Uint8Array };
  const revive = v => {
    if (Array.isArray(v)) return v.map(revive);
    if (v && typeof v === 'object') {
      if (v.$buffer) return new types[v.$buffer](buffer, base + v.offset, v.count);
      for (const k of Object.keys(v)) v[k] = revive(v[k]);
    }
    return v;
  };
  return revive(header);
}

function unionRanges() {
  // Both panes on one colour scale, so equal colours mean equal values.
  const r = { h: [Infinity, -Infinity], flow: [Infinity, -Infinity] };
  for (const pane of panes) {
    if (!pane.visible || !pane.scene || !pane.scene.pieces.length) continue;
    for (const k of ['h', 'flow']) r[k] = [Math.min(r[k][0], pane.scene.ranges[k][0]), Math.max(r[k][1], pane.scene.ranges[k][1])];
  }
  for (const k of ['h', 'flow']) if (!(r[k][0] <= r[k][1])) r[k] = [0, 0];
  return r;
}

let framedFor = '';
function redraw({ reframe = false } = {}) {
  const ranges = unionRanges();
  for (const pane of panes) {
    if (!pane.visible) continue;
    build(pane, ranges);
    applyVisibility(pane);
    applyProgress(pane);
    const type = pane.scene ? pane.scene.data_type : '';
    pane.caption.textContent = pane.node
      ? nodeName(pane.node) + ' · ' + type + (ui.piece.value !== '__all__' ? ' · ' + ui.piece.value : '') : '';
  }
  for (const box of ui.boxes) box.checked = layerOn(panes[0], box.dataset.layer);
  markStale();
  renderLegend(ranges);
  renderPieces();
  // Frame again when what is shown moves to another frame (another piece, mesh ↔ print frame).
  const key = ui.piece.value + '|' + panes.filter(p => p.visible).map(p => p.scene ? p.scene.data_type : '').join('|');
  if (reframe || key !== framedFor) { if (frame()) framedFor = key; }
  for (const pane of panes) if (pane.visible) placeLabels(pane);
  requestRender();
}

// `timing`: how long the last update took to fetch the state, the scenes and to draw, in ms.
function publishState(errors, timing = window.shellflowState.timing) {
  const shown = panes.filter(p => p.visible);
  const { status, instance, reconnects, restarts } = connection;
  window.shellflowState = {
    loaded: state.generation !== undefined, generation: state.generation || 0, errors, compare: ui.compare.checked,
    timing, connection: { status, instance, reconnects, restarts },
    pieces: panes[0].scene ? panes[0].scene.pieces.length : 0,
    panes: shown.map(p => ({ node: p.node, dataType: p.scene ? p.scene.data_type : null,
      pieces: p.scene ? p.scene.pieces.length : 0, stale: p.stale || null, marked: p.marked || [], drawn: drawn(p) })),
  };
}

// ---- what the page cannot vouch for ------------------------------------------------------------

const clock = ms => new Date(ms).toLocaleTimeString();

// Why what `pane` shows may not be the graph's current run, or null.
function staleness(pane) {
  if (!pane.node) return null;
  if (connection.status === 'lost') {
    return 'Not current: the server is not answering since ' + clock(connection.lostAt) + '; this is what it served before.';
  }
  const src = sources()[parseKey(pane.node).source] || {};
  if (src.load_error) {
    return 'Last good run' + (src.finished_ms ? ', finished ' + clock(src.finished_ms) : '') +
      ': the graph as saved now did not run (its error is in the panel).';
  }
  return null;
}

// The panes' marks and the connection banner, as things are now.
function markStale() {
  for (const pane of panes) {
    pane.stale = pane.visible ? staleness(pane) : null;
    pane.staleNote.hidden = !pane.stale;
    pane.staleNote.textContent = pane.stale || '';
    pane.element.classList.toggle('is-stale', !!pane.stale);
  }
  const banner = $('connection');
  banner.hidden = connection.status !== 'lost';
  banner.textContent = banner.hidden ? '' : 'The viewer\'s server is not answering since ' + clock(connection.lostAt) +
    ' (stopped, restarted or busy): the page shows what it served before and reconnects as soon as it can.';
}

let work = Promise.resolve();
// Reloads what `what` says changed: the state (a new run), the scenes, or only the drawing.
function changed({ fetchState = false, fetchScenes = false, reframe = false } = {}) {
  work = work.then(async () => {
    const errors = [];
    const t0 = performance.now(), timing = {};
    try {
      if (fetchState) {
        state = await (await fetch('/api/state', { cache: 'no-store' })).json();
        fillNodeSelects();
        renderStats();
        renderNodes();
        $('gen').textContent = 'run #' + state.generation + ' · ' + new Date().toLocaleTimeString();
      }
      timing.state_ms = performance.now() - t0;
      panes[1].element.hidden = !ui.compare.checked;
      ui.right.disabled = !ui.compare.checked;
      resize();
      const nodes = [ui.left.value, ui.compare.checked ? ui.right.value : null];
      await Promise.all(panes.map(async (pane, i) => {
        if (!pane.visible) { pane.scene = null; pane.node = null; return; }
        if (fetchState || fetchScenes || pane.node !== nodes[i]) {
          const err = await loadScene(pane, nodes[i], state.generation || 0);
          if (err) errors.push(err);
        }
      }));
      timing.scenes_ms = performance.now() - t0 - timing.state_ms;
      fillPieceSelect();
      redraw({ reframe });
      saveUrl();
      timing.draw_ms = performance.now() - t0 - timing.state_ms - timing.scenes_ms;
    } catch (err) {
      errors.push(String(err && err.stack || err));
    }
    errors.push(...problems());
    if (webglError) errors.push(webglError);
    publishState(errors, timing);
  });
  return work;
}

ui.left.addEventListener('change', () => {
  if (!rightChosen) ui.right.value = defaultRight();
  changed({ reframe: true });
});
ui.right.addEventListener('change', () => { rightChosen = true; changed({}); });
ui.compare.addEventListener('change', () => {
  if (ui.compare.checked && (!ui.right.value || ui.right.value === ui.left.value)) ui.right.value = defaultRight();
  changed({ reframe: true });
});
ui.piece.addEventListener('change', () => changed({ reframe: true }));
ui.color.addEventListener('change', () => changed({}));
ui.side.addEventListener('change', () => {
  // Both sides of one partition: the same node beside itself.
  if (ui.side.value === 'UV' && !ui.compare.checked) {
    ui.compare.checked = true;
    ui.right.value = ui.left.value;
    rightChosen = true;
  }
  changed({});
});
$('frame').addEventListener('click', () => frame());
ui.progress.addEventListener('input', () => {
  for (const pane of panes) if (pane.visible) applyProgress(pane);
  requestRender();
  saveUrl();
  publishState(window.shellflowState.errors);
});
for (const box of ui.boxes) {
  box.addEventListener('change', () => {
    touched.set(box.dataset.layer, box.checked);
    for (const pane of panes) if (pane.visible) applyVisibility(pane);
    requestRender();
    renderLegend(unionRanges());
    saveUrl();
    publishState(window.shellflowState.errors);
  });
}

// For tests and scripts: choose what to show without clicking.
window.shellflowView = {
  set(options) {
    if ('left' in options) ui.left.value = options.left;
    if ('right' in options) {
      ui.compare.checked = !!options.right;
      if (options.right) { ui.right.value = options.right; rightChosen = true; }
    }
    if ('piece' in options) ui.piece.value = options.piece || '__all__';
    if ('color' in options) ui.color.value = options.color;
    if ('side' in options) ui.side.value = options.side;
    for (const [k, v] of Object.entries(options.layers || {})) touched.set(k, v);
    return changed({ reframe: true });
  },
  // The one camera both panes draw with, and each pane's orbit target.
  camera: () => ({ position: camera.position.toArray(), targets: panes.map(p => p.controls.target.toArray()) }),
};

// ---- the connection to the server --------------------------------------------------------------

// `hello` opens every stream (the server's instance, its generation, how often it says `alive`),
// `changed` follows every new state. A broken stream or three alive intervals of silence make
// the page say the server is gone; the browser reconnects by itself (a second after, as the
// server asks) and the page does when the browser gives up or the stream went silent. On
// reconnecting, whatever it missed is loaded again: everything, from a restarted server.
let events = null;

function connect() {
  if (events) events.close();
  events = new EventSource('/api/events');
  events.addEventListener('hello', e => {
    const hello = JSON.parse(e.data);
    heard();
    if (connection.status === 'lost') connection.reconnects++;
    if (connection.instance && hello.instance !== connection.instance) connection.restarts++;
    Object.assign(connection, { status: 'open', instance: hello.instance, aliveMs: hello.alive_ms || 5000, retries: 0 });
    work.then(() => {
      if (hello.instance !== state.instance || hello.generation !== state.generation) changed({ fetchState: true });
      else connectionChanged();
    });
  });
  events.addEventListener('alive', heard);
  events.onmessage = e => { heard(); if (e.data === 'changed') changed({ fetchState: true }); };
  events.onerror = () => {
    lost();
    if (events.readyState === EventSource.CLOSED) {
      setTimeout(connect, Math.min(10000, 1000 * 2 ** connection.retries++));
    }
  };
}

function heard() { connection.heardAt = Date.now(); }

function lost() {
  if (connection.status === 'lost') return;
  connection.status = 'lost';
  connection.lostAt = Date.now();
  connectionChanged();
}

function connectionChanged() {
  markStale();
  publishState(window.shellflowState.errors);
}

// A server that stops without closing the stream (a suspended process, a sleeping machine).
setInterval(() => {
  if (connection.status === 'open' && Date.now() - connection.heardAt > 3 * connection.aliveMs) { lost(); connect(); }
}, 1000);

connect();
changed({ fetchState: true });
