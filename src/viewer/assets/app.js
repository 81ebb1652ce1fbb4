// The shellflow viewer: loads the .glb files listed by /api/state with three.js, shows the stats
// and node statuses, and refreshes on every "changed" server-sent event (no page reload).
// Exposes window.shellflowState = {pieces, loaded, errors, generation} for tests.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

window.shellflowState = { pieces: 0, loaded: false, errors: [], generation: 0 };

const container = document.getElementById('view');
// Without WebGL the page still loads the models and shows the panel; the error is reported.
let renderer = null, webglError = null;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  container.appendChild(renderer.domElement);
} catch (err) {
  webglError = 'WebGL is not available: ' + (err && err.message || err);
  container.textContent = webglError;
}
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xfafaf8);
scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(1, -1, 2);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(40, 1, 0.1, 100000);
// glTF is y-up (the exporter maps the mesh's z to y, in metres).
const controls = new OrbitControls(camera, renderer ? renderer.domElement : container);
const loader = new GLTFLoader();
const select = document.getElementById('piece');
let root = new THREE.Group();
scene.add(root);
let files = [];
let framed = false;

function resize() {
  const w = container.clientWidth || 800, h = container.clientHeight || 600;
  if (renderer) renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();
(function animate() {
  requestAnimationFrame(animate);
  controls.update();
  if (renderer) renderer.render(scene, camera);
})();

function escapeHtml(s) {
  return String(s).replace(/[&<>"]/g, c => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));
}

function frame() {
  const box = new THREE.Box3().setFromObject(root);
  if (box.isEmpty()) return;
  const c = box.getCenter(new THREE.Vector3()), r = box.getSize(new THREE.Vector3()).length() / 2 || 1;
  controls.target.copy(c);
  // Far enough for the bounding sphere to fit the narrower of the two fields of view.
  const fov = Math.min(camera.fov, camera.fov * camera.aspect) * Math.PI / 180;
  const dir = new THREE.Vector3(1.1, 1.6, 1.1).normalize();
  camera.position.copy(c).addScaledVector(dir, 1.1 * r / Math.sin(fov / 2));
  camera.near = r / 100; camera.far = r * 100; camera.updateProjectionMatrix();
  framed = true;
}

function pieceFiles() { return files.filter(f => !f.endsWith('/assembly.glb') && f !== 'assembly.glb'); }

async function loadModels(generation) {
  const chosen = select.value;
  const list = chosen === '__all__'
    ? (files.filter(f => f.endsWith('assembly.glb')).length ? files.filter(f => f.endsWith('assembly.glb')) : pieceFiles())
    : [chosen];
  const group = new THREE.Group();
  const errors = [];
  await Promise.all(list.map(f => new Promise(resolve => {
    loader.load('/files/' + f.split('/').map(encodeURIComponent).join('/') + '?g=' + generation,
      gltf => {
        // Walls are open surfaces: show both sides of them.
        gltf.scene.traverse(o => { if (o.isMesh && o.material) o.material.side = THREE.DoubleSide; });
        group.add(gltf.scene);
        resolve();
      },
      undefined,
      err => { errors.push(f + ': ' + (err && err.message || err)); resolve(); });
  })));
  scene.remove(root);
  root = group;
  scene.add(root);
  if (!framed) frame();
  return errors;
}

function renderPanel(state) {
  document.getElementById('gen').textContent = ' run #' + state.generation;
  const stats = state.stats || [];
  if (stats.length) {
    const keys = Object.keys(stats[0].stats);
    document.getElementById('stats').innerHTML = stats.map(row =>
      '<table><tr><th colspan=2>' + escapeHtml(row.label) + '</th></tr>' +
      keys.map(k => '<tr><td>' + escapeHtml(k) + '</td><td>' + escapeHtml(JSON.stringify(row.stats[k])) + '</td></tr>').join('') +
      '</table>').join('');
  } else {
    document.getElementById('stats').textContent = 'no finished piece chain';
  }
  let html = '';
  if (state.load_error) html += '<pre class="error">' + escapeHtml(state.load_error) + '</pre>';
  html += '<table><tr><th>node</th><th>kind</th><th>status</th></tr>' + (state.nodes || []).map(n =>
    '<tr><td>' + escapeHtml(n.id) + '</td><td>' + escapeHtml(n.kind) + '</td><td class="' + escapeHtml(n.status) + '">' +
    escapeHtml(n.status) + (n.error ? '<pre class="error">' + escapeHtml(n.error) + '</pre>' : '') + '</td></tr>').join('') + '</table>';
  document.getElementById('nodes').innerHTML = html;
}

function fillSelect() {
  const current = select.value;
  select.innerHTML = '<option value="__all__">all pieces</option>' +
    pieceFiles().map(f => '<option value="' + escapeHtml(f) + '">' + escapeHtml(f) + '</option>').join('');
  select.value = [...select.options].some(o => o.value === current) ? current : '__all__';
}

let refreshing = Promise.resolve();
function refresh() {
  refreshing = refreshing.then(async () => {
    try {
      const state = await (await fetch('/api/state', { cache: 'no-store' })).json();
      files = state.glb || [];
      fillSelect();
      renderPanel(state);
      const errors = await loadModels(state.generation);
      for (const n of state.nodes || []) if (n.error) errors.push(n.id + ': ' + n.error);
      if (state.load_error) errors.push(state.load_error);
      if (webglError) errors.push(webglError);
      window.shellflowState = { pieces: pieceFiles().length, loaded: true, errors, generation: state.generation };
    } catch (err) {
      window.shellflowState = { ...window.shellflowState, loaded: true, errors: [String(err)] };
    }
  });
  return refreshing;
}

// A piece is in its print frame, the assembly in mesh coordinates: frame again on a new choice.
select.addEventListener('change', () => { framed = false; loadModels(window.shellflowState.generation); });
const events = new EventSource('/api/events');
events.onmessage = e => { if (e.data === 'changed') refresh(); };
refresh();
