// End-to-end test of the viewer in headless Chromium: starts `shellflow watch GRAPH --view` on a
// copy of graphs/default.ron in a temporary folder, opens the page, waits for
// window.shellflowState.loaded, checks the piece count and what each layer draws (the mesh's U/V
// edges, a partition's patches and cuts, the pieces' walls, paths, support, ribs and screws),
// toggles layers, shows one piece on its plate, puts two nodes side by side and checks that
// dragging one pane turns the other's view too, edits the graph and sees the page update without
// a reload, sees the error of a broken edit and of a node that fails when it runs, and saves a
// screenshot to target/viewer-e2e.png.
//
// Needs Debian's chromium (/usr/bin/chromium, or $CHROMIUM) and `npm ci` here (playwright-core);
// the binary is $SHELLFLOW_BIN, else target/debug/shellflow. Run: `node tests/browser/e2e.mjs`.
import { mkdtempSync, readFileSync, writeFileSync, rmSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import assert from 'node:assert/strict';
import { repo, startViewer, launchChromium, waitLoaded } from './lib.mjs';

const dir = mkdtempSync(join(tmpdir(), 'shellflow-e2e-'));
const graphPath = join(dir, 'g.ron');
const graph = readFileSync(join(repo, 'graphs', 'default.ron'), 'utf8').replace('resolution: 8', 'resolution: 6');
writeFileSync(graphPath, graph);

const { server, address } = await startViewer(['watch', 'g.ron', '--view', '--no-cache'], dir, 120000);
const servers = [server];
const browser = await launchChromium();
let code = 0;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on('pageerror', err => console.error('page error:', err.message));
  // The first state comes once the first run is done; the page loads it from /api/state.
  await page.goto(address);
  await waitLoaded(page, 1, 120000);
  const first = await page.evaluate(() => window.shellflowState);
  console.log('first state:', JSON.stringify(first));
  assert.equal(first.pieces, 6, 'six pieces (3 U + 3 V)');
  assert.deepEqual(first.errors, []);
  assert.match(await page.textContent('#nodes'), /ribs/);
  assert.match(await page.textContent('#stats'), /# pieces U/);
  assert.match(await page.textContent('#pieces'), /U00/);

  const view = async options => {
    await page.evaluate(o => window.shellflowView.set(o), options);
    return page.evaluate(() => window.shellflowState);
  };
  const drawn = state => state.panes[0].drawn;

  // All pieces assembled: walls, paths, ribs and screws; the support stays in the print frames.
  let d = drawn(first);
  assert.equal(first.panes[0].node, 'ribs');
  for (const layer of ['walls', 'paths', 'ribs', 'screws']) assert.ok(d[layer] > 0, layer + ' drawn: ' + JSON.stringify(d));
  assert.equal(d.support, 0);

  // A layer toggled off draws nothing, and the URL says so.
  await page.click('#layers input[data-layer=walls]');
  let s = await page.evaluate(() => window.shellflowState);
  assert.equal(drawn(s).walls, 0);
  assert.ok(drawn(s).paths > 0);
  assert.match(page.url(), /off=walls/);
  await page.click('#layers input[data-layer=walls]');

  // Paths by flow: the legend says so.
  await page.selectOption('#color', 'flow');
  await page.waitForFunction(() => /flow/.test(document.getElementById('legend').textContent));

  // One piece in its print frame: on the plate, with its support.
  s = await view({ piece: 'U01' });
  d = drawn(s);
  assert.ok(d.plate === 1 && d.support > 0 && d.paths > 0 && d.travel === 0, JSON.stringify(d));
  // Half printed: each layer shows about half its moves, the support (printed first) all of it.
  await page.evaluate(() => { const p = document.getElementById('progress'); p.value = 500; p.dispatchEvent(new Event('input')); });
  const half = drawn(await page.evaluate(() => window.shellflowState));
  assert.ok(half.paths > 0 && half.paths < d.paths, 'half of the wall: ' + JSON.stringify(half));
  assert.equal(half.support, d.support, 'the support is printed before the wall');
  await page.evaluate(() => { const p = document.getElementById('progress'); p.value = 1000; p.dispatchEvent(new Event('input')); });
  assert.equal(drawn(await page.evaluate(() => window.shellflowState)).paths, d.paths);

  // The moves without extrusion (between paths), on request.
  s = await view({ layers: { travel: true } });
  assert.ok(drawn(s).travel > 0, JSON.stringify(drawn(s)));
  await view({ layers: { travel: false } });
  assert.match(await page.textContent('#pane-left .caption'), /U01/);

  // The mesh: its U and V edges and its D6; a partition: patches and cuts of the chosen side.
  s = await view({ left: 'surface', piece: null });
  d = drawn(s);
  assert.ok(d.mesh > 0 && d.edgesU > 0 && d.edgesV > 0 && d.singularities === 1, JSON.stringify(d));
  s = await view({ left: 'angle', side: 'V' });
  d = drawn(s);
  assert.ok(d.patches > 0 && d.cuts > 0, JSON.stringify(d));

  // Both sides of one partition: side U here, side V beside, on the same node.
  s = await view({ right: null });
  await page.selectOption('#patch-side', 'UV');
  await page.waitForFunction(() => window.shellflowState.panes.length === 2);
  s = await page.evaluate(() => window.shellflowState);
  assert.deepEqual(s.panes.map(p => p.node), ['angle', 'angle']);
  assert.ok(s.panes.every(p => p.drawn.patches > 0 && p.drawn.cuts > 0), JSON.stringify(s.panes));
  await page.selectOption('#patch-side', 'U');

  // Two nodes side by side share one camera: dragging in the right pane turns the left one too.
  s = await view({ left: 'surface', right: 'angle' });
  assert.equal(s.panes.length, 2);
  assert.deepEqual(s.panes.map(p => p.node), ['surface', 'angle']);
  await page.waitForTimeout(300);
  const leftBefore = await page.locator('#pane-left canvas').screenshot();
  const cameraBefore = await page.evaluate(() => window.shellflowView.camera());
  const box = await page.locator('#pane-right canvas').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, { steps: 8 });
  await page.mouse.up();
  await page.waitForTimeout(300);
  const cameraAfter = await page.evaluate(() => window.shellflowView.camera());
  const leftAfter = await page.locator('#pane-left canvas').screenshot();
  assert.notDeepEqual(cameraAfter.position, cameraBefore.position, 'the drag turned the camera');
  assert.deepEqual(cameraAfter.targets[0], cameraAfter.targets[1], 'both panes orbit the same point');
  assert.ok(!leftBefore.equals(leftAfter), 'the left pane follows a drag in the right one');
  mkdirSync(join(repo, 'target'), { recursive: true });
  await page.screenshot({ path: join(repo, 'target', 'viewer-e2e-compare.png') });
  await view({ left: 'ribs', right: null });

  // Edit the graph: the page must update without a reload (the marker survives).
  await page.evaluate(() => { window.__sameDocument = true; });
  await new Promise(r => setTimeout(r, 300));
  const saved = Date.now();
  writeFileSync(graphPath, graph.replace('every: 4', 'every: 3'));
  await page.waitForFunction(g => window.shellflowState.generation > g && window.shellflowState.loaded, first.generation,
    { timeout: 120000, polling: 10 });
  // Reported, not asserted: a time depends on the machine (debug build, software WebGL here).
  console.log('the page showed the rerun ' + (Date.now() - saved) + ' ms after the save; the page\'s part (ms): ' +
    JSON.stringify(await page.evaluate(() => window.shellflowState.timing)));
  const second = await page.evaluate(() => ({ state: window.shellflowState, same: window.__sameDocument === true }));
  console.log('after the edit:', JSON.stringify(second.state));
  assert.ok(second.same, 'updated without a reload');
  assert.equal(second.state.pieces, 6);
  assert.match(await page.textContent('#nodes'), /ran/);

  // A broken edit shows its error and keeps the last good run.
  writeFileSync(graphPath, graph.replace('every: 4', 'every: "four"'));
  await page.waitForFunction(g => window.shellflowState.generation > g && window.shellflowState.errors.length > 0,
    second.state.generation, { timeout: 120000 });
  console.log('after a broken edit:', JSON.stringify(await page.evaluate(() => window.shellflowState.errors)).slice(0, 200));
  assert.match(await page.textContent('#errors'), /every/);

  // A node that fails when it runs: its error is shown with the node, the rest is drawn.
  const failing = await page.evaluate(() => window.shellflowState.generation);
  writeFileSync(graphPath, graph.replace('layer_height_mm: 2.0', 'layer_height_mm: 90.0'));
  await page.waitForFunction(g => window.shellflowState.generation > g && window.shellflowState.errors.length > 0,
    failing, { timeout: 120000 });
  assert.match(await page.textContent('#errors'), /robot: .*flow/);
  assert.match(await page.textContent('#nodes'), /failed/);
  s = await page.evaluate(() => window.shellflowState);
  assert.equal(s.pieces, 6, 'the pieces of the node that ran are still drawn');

  writeFileSync(graphPath, graph);
  await page.waitForFunction(() => window.shellflowState.errors.length === 0, null, { timeout: 120000 });
  await page.waitForTimeout(500);
  await page.screenshot({ path: join(repo, 'target', 'viewer-e2e.png') });
  console.log('ok: screenshot in target/viewer-e2e.png');

  // A variant file beside the graph: `watch g.ron --view --beside h.ron` shows h's ribs beside
  // g's, and an edit of h.ron updates the right pane only.
  const variantPath = join(dir, 'h.ron');
  writeFileSync(variantPath, graph.replace('every: 4', 'every: 3'));
  const beside = await startViewer(['watch', 'g.ron', '--view', '--beside', 'h.ron', '--no-cache'], dir, 120000);
  servers.push(beside.server);
  const page2 = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page2.on('pageerror', err => console.error('page error:', err.message));
  await page2.goto(beside.address);
  await page2.waitForFunction(() => window.shellflowState && window.shellflowState.loaded &&
    (window.shellflowState.generation || 0) >= 2, null, { timeout: 120000 });
  await page2.click('#compare');
  await page2.waitForFunction(() => window.shellflowState.panes.length === 2);
  let v = await page2.evaluate(() => window.shellflowState);
  assert.deepEqual(v.panes.map(p => p.node), ['ribs', '1:ribs'], 'the same node of the variant beside');
  assert.deepEqual(v.errors, []);
  assert.match(await page2.textContent('#pane-right .caption'), /^h · ribs/);
  assert.match(await page2.textContent('#stats'), /g[\s\S]*h/);
  const ribsBefore = v.panes.map(p => p.drawn.ribs);
  assert.ok(ribsBefore[1] > ribsBefore[0], 'ribs every 3 strips beside every 4: ' + ribsBefore);
  writeFileSync(variantPath, graph.replace('every: 4', 'every: 2'));
  await page2.waitForFunction(g => window.shellflowState.generation > g && window.shellflowState.loaded, v.generation,
    { timeout: 120000 });
  v = await page2.evaluate(() => window.shellflowState);
  assert.equal(v.panes[0].drawn.ribs, ribsBefore[0], 'the first graph did not change');
  assert.ok(v.panes[1].drawn.ribs > ribsBefore[1], 'the variant reran: ' + v.panes[1].drawn.ribs);
  console.log('ok: a variant file beside the graph, updated on its own save');
} catch (err) {
  console.error(err);
  code = 1;
} finally {
  await browser.close();
  for (const s of servers) s.kill();
  rmSync(dir, { recursive: true, force: true });
}
process.exit(code);
