// End-to-end test of the viewer in headless Chromium: starts `shellflow watch GRAPH --view` on a
// copy of graphs/default.ron in a temporary folder, opens the page, waits for
// window.shellflowState.loaded, then checks, each in a section of its own (a failing section is
// reported and the next one runs; the exit status is 1 when any failed):
// - the piece count and what each layer draws (the mesh's U/V edges, a partition's patches and
//   cuts, the pieces' walls, paths, support, ribs and screws), layers toggled, one piece on its
//   plate, a half-printed piece, two nodes side by side turning with one camera;
// - the page under the server's other name (localhost) works, and a made-up name that resolves
//   to 127.0.0.1 (DNS rebinding) gets a refusal instead of the viewer;
// - the support's scaffold drawn in the colour of its legend swatch (read off the canvas);
// - the Files list shows what the export's manifest lists, not an earlier run's file left in
//   the folder;
// - pieces whose checks fail (a build box too small for some) outlined and labelled with their
//   failed checks in words, on those pieces only;
// - an edit updating the page without a reload, a broken edit's error with the pane marked as
//   the last good run, a node failing at run time;
// - the server killed: the page says so and marks the panes; started again on the same port:
//   the page reconnects and reloads without a reload of the document; the server stopped
//   (SIGSTOP) without closing its stream: the page notices the silence, and reconnects when it
//   continues;
// - a variant graph beside the first (`--beside`), updated on its own save.
// Screenshots go to target/viewer-e2e*.png.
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
// What an earlier run with more pieces left in the export folder (no manifest lists it).
mkdirSync(join(dir, 'out', 'default', 'export', 'U07'), { recursive: true });
writeFileSync(join(dir, 'out', 'default', 'export', 'U07', 'U07.glb'), 'an earlier run\'s');

const REBIND_HOST = 'rebind.test';
const watchArgs = ['watch', 'g.ron', '--view', '--no-cache'];
let { server, address } = await startViewer(watchArgs, dir, 120000);
const port = Number(new URL(address).port);
const servers = [server];
const browser = await launchChromium([`--host-resolver-rules=MAP ${REBIND_HOST} 127.0.0.1`]);
mkdirSync(join(repo, 'target'), { recursive: true });

const failed = [];
async function section(name, body) {
  try {
    await body();
    console.log('ok: ' + name);
  } catch (err) {
    failed.push(name);
    console.error('FAILED: ' + name + '\n', err);
  }
}

// Saves `text` as the graph and waits until the page has drawn a state newer than the one now:
// `until` 'any' state, one with 'errors', or a 'clean' one.
async function saveGraph(page, text, until = 'any') {
  const generation = await page.evaluate(() => window.shellflowState.generation);
  await new Promise(r => setTimeout(r, 300));
  writeFileSync(graphPath, text);
  await page.waitForFunction(([g, until]) => {
    const s = window.shellflowState;
    return s.loaded && s.generation > g && (until === 'any' || (until === 'errors') === (s.errors.length > 0));
  }, [generation, until], { timeout: 120000, polling: 50 });
  return page.evaluate(() => window.shellflowState);
}

// How many pixels of the canvas in `selector` are within `tolerance` (per channel) of each colour.
function pixelsOf(page, selector, colours, tolerance = 14) {
  return page.evaluate(async ([selector, colours, tolerance]) => {
    await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));
    const canvas = document.querySelector(selector);
    const copy = document.createElement('canvas');
    copy.width = canvas.width; copy.height = canvas.height;
    const ctx = copy.getContext('2d');
    ctx.drawImage(canvas, 0, 0);
    const data = ctx.getImageData(0, 0, copy.width, copy.height).data;
    const rgb = colours.map(c => { const v = parseInt(c.replace('#', ''), 16); return [v >> 16, (v >> 8) & 255, v & 255]; });
    const counts = colours.map(() => 0);
    for (let i = 0; i < data.length; i += 4) {
      rgb.forEach(([r, g, b], k) => {
        if (Math.abs(data[i] - r) <= tolerance && Math.abs(data[i + 1] - g) <= tolerance && Math.abs(data[i + 2] - b) <= tolerance) counts[k]++;
      });
    }
    return counts;
  }, [selector, colours, tolerance]);
}

// The legend swatch before the text `label`, as #rrggbb.
function swatchColour(page, label) {
  return page.evaluate(label => {
    for (const sw of document.querySelectorAll('#legend .swatch')) {
      if ((sw.nextSibling && sw.nextSibling.textContent || '').startsWith(label)) {
        const [r, g, b] = getComputedStyle(sw).backgroundColor.match(/\d+/g).map(Number);
        return '#' + [r, g, b].map(x => x.toString(16).padStart(2, '0')).join('');
      }
    }
    return null;
  }, label);
}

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

  const view = async options => {
    await page.evaluate(o => window.shellflowView.set(o), options);
    return page.evaluate(() => window.shellflowState);
  };
  const drawn = state => state.panes[0].drawn;
  const allLayers = on => Object.fromEntries(['mesh', 'edgesU', 'edgesV', 'singularities', 'patches', 'cuts', 'walls',
    'paths', 'travel', 'support', 'ribs', 'screws', 'plate', 'checks'].map(l => [l, on.includes(l)]));

  await section('the panel and the layers of every data type', async () => {
    assert.match(await page.textContent('#nodes'), /ribs/);
    assert.match(await page.textContent('#stats'), /# pieces U/);
    assert.match(await page.textContent('#pieces'), /U00/);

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
    await view({ right: null });
    await page.selectOption('#patch-side', 'UV');
    await page.waitForFunction(() => window.shellflowState.panes.length === 2);
    s = await page.evaluate(() => window.shellflowState);
    assert.deepEqual(s.panes.map(p => p.node), ['angle', 'angle']);
    assert.ok(s.panes.every(p => p.drawn.patches > 0 && p.drawn.cuts > 0), JSON.stringify(s.panes));
    await page.selectOption('#patch-side', 'U');
  });

  await section('two nodes side by side turn with one camera', async () => {
    const s = await view({ left: 'surface', right: 'angle' });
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
    await page.screenshot({ path: join(repo, 'target', 'viewer-e2e-compare.png') });
  });
  await view({ left: 'ribs', right: null, piece: null, layers: allLayers(['walls', 'paths', 'ribs', 'screws', 'checks']) });

  await section('the page works under its other loopback name, and a rebinding name is refused', async () => {
    const other = await browser.newPage({ viewport: { width: 1000, height: 700 } });
    try {
      await other.goto(`http://localhost:${port}/`);
      await waitLoaded(other, 1, 60000);
      const s = await other.evaluate(() => window.shellflowState);
      assert.equal(s.pieces, 6);
      assert.deepEqual(s.errors, []);
      // A page of another name that resolves to 127.0.0.1 gets a refusal, not the viewer.
      const response = await other.goto(`http://${REBIND_HOST}:${port}/`);
      assert.equal(response.status(), 403);
      assert.match(await other.textContent('body'), /is not this viewer's address/);
      assert.equal(await other.evaluate(() => typeof window.shellflowState), 'undefined');
      const api = await other.goto(`http://${REBIND_HOST}:${port}/api/state`);
      assert.equal(api.status(), 403);
      assert.doesNotMatch(await other.textContent('body'), /"nodes"/);
    } finally {
      await other.close();
    }
  });

  await section('the support scaffold is drawn in its legend colour', async () => {
    const s = await view({ piece: 'U01', layers: allLayers(['support']) });
    assert.ok(drawn(s).support > 0, JSON.stringify(drawn(s)));
    const scaffold = await swatchColour(page, 'scaffold'), platform = await swatchColour(page, 'platform');
    assert.ok(scaffold && platform, 'the legend shows the platform and the scaffold');
    const [scaffoldPixels, platformPixels] = await pixelsOf(page, '#pane-left canvas', [scaffold, platform]);
    console.log(`support pixels: scaffold ${scaffold} ${scaffoldPixels}, platform ${platform} ${platformPixels}`);
    await page.screenshot({ path: join(repo, 'target', 'viewer-e2e-support.png') });
    assert.ok(platformPixels > 200, 'the platform in its legend colour: ' + platformPixels + ' pixels');
    assert.ok(scaffoldPixels > 200, 'the scaffold in its legend colour: ' + scaffoldPixels + ' pixels');
  });
  await view({ piece: null, layers: allLayers(['walls', 'paths', 'ribs', 'screws', 'checks']) });

  await section('the Files list shows what the manifest lists, nothing else', async () => {
    const manifest = JSON.parse(readFileSync(join(dir, 'out', 'default', 'export', 'manifest.json'), 'utf8'));
    const links = await page.$$eval('#files a', as => as.map(a => decodeURIComponent(a.getAttribute('href'))));
    const expected = ['default/export/manifest.json', ...manifest.files.map(f => 'default/export/' + f)];
    assert.deepEqual(links.sort(), expected.map(f => '/files/' + f).sort());
    assert.ok(links.some(l => l.endsWith('U00/U00_part01.script')), links.join(' '));
    assert.doesNotMatch(await page.textContent('#files'), /U07/, 'an earlier run\'s file is not listed');
    // A listed file is served.
    const glb = links.find(l => l.endsWith('assembly.glb'));
    assert.equal(await page.evaluate(async href => (await fetch(href)).status, glb), 200);
  });

  await section('failed checks are drawn on their piece and read in words', async () => {
    // A build box that all pieces but the shortest (V00, 151 mm long with its support) overrun.
    try {
      await saveGraph(page, graph.replace('Orient(shells: "gaps")', 'Orient(shells: "gaps", box_mm: (152.0, 152.0, 152.0))'));
      let s = await view({ left: 'ribs', piece: null });
      const scene = await page.evaluate(async () => (await fetch('/api/scene?node=ribs')).json());
      const failing = scene.pieces.filter(p => p.failures.length);
      console.log('failing pieces:', failing.map(p => p.name + ': ' + p.failures.length).join(', '));
      assert.ok(failing.length > 0 && failing.length < scene.pieces.length, 'some pieces fail, some do not');
      assert.equal(await page.locator('#pane-left .check-label').count(), failing.length, 'a label per failing piece');
      const outline = await swatchColour(page, 'piece with failed checks');
      assert.ok(outline, 'the legend shows the outline of a failing piece');
      const [outlinePixels] = await pixelsOf(page, '#pane-left canvas', [outline]);
      assert.ok(outlinePixels > 100, 'the outlines are drawn: ' + outlinePixels + ' pixels');
      assert.deepEqual([...s.panes[0].marked].sort(), failing.map(p => p.name).sort(), 'the failing pieces are marked');
      assert.equal(drawn(s).checks, failing.length, 'one outline per failing piece');
      const labels = await page.$$eval('#pane-left .check-label', ls => ls.map(l => ({
        piece: l.dataset.piece, text: l.textContent, hidden: l.hidden, box: l.getBoundingClientRect().toJSON(),
      })));
      const pane = await page.locator('#pane-left').boundingBox();
      assert.deepEqual(labels.map(l => l.piece).sort(), failing.map(p => p.name).sort());
      for (const p of failing) {
        const label = labels.find(l => l.piece === p.name);
        for (const f of p.failures) assert.ok(label.text.includes(f), p.name + ' label reads ' + f);
        assert.ok(!label.hidden && label.box.x >= pane.x - 1 && label.box.x < pane.x + pane.width &&
          label.box.y + label.box.height > pane.y && label.box.y < pane.y + pane.height, 'label in view: ' + JSON.stringify(label.box));
      }
      const pieces = await page.textContent('#pieces');
      for (const f of failing.flatMap(p => p.failures)) assert.ok(pieces.includes(f), 'the panel reads ' + f);
      await page.screenshot({ path: join(repo, 'target', 'viewer-e2e-failed-checks.png') });

      // One failing piece alone: its own outline and label; a passing one: none.
      s = await view({ piece: failing[0].name });
      assert.deepEqual(s.panes[0].marked, [failing[0].name]);
      assert.equal(await page.locator('#pane-left .check-label').count(), 1);
      const passing = scene.pieces.find(p => !p.failures.length);
      s = await view({ piece: passing.name });
      assert.deepEqual(s.panes[0].marked, []);
      assert.equal(await page.locator('#pane-left .check-label').count(), 0);

      // The layer off: no outline, no label.
      s = await view({ piece: null, layers: { checks: false } });
      assert.equal(drawn(s).checks, 0);
      assert.equal(await page.locator('#pane-left .check-label:not([hidden])').count(), 0);
    } finally {
      await view({ piece: null, layers: { checks: true } });
      await saveGraph(page, graph);
    }
  });

  let second = null;
  await section('an edit updates the page without a reload', async () => {
    await page.evaluate(() => { window.__sameDocument = true; });
    const saved = Date.now();
    const s = await saveGraph(page, graph.replace('every: 4', 'every: 3'));
    // Reported, not asserted: a time depends on the machine (debug build, software WebGL here).
    console.log('the page showed the rerun ' + (Date.now() - saved) + ' ms after the save; the page\'s part (ms): ' +
      JSON.stringify(s.timing));
    second = { state: s, same: await page.evaluate(() => window.__sameDocument === true) };
    assert.ok(second.same, 'updated without a reload');
    assert.equal(s.pieces, 6);
    assert.match(await page.textContent('#nodes'), /ran/);
  });

  await section('after a broken edit the pane is marked as the last good run', async () => {
    try {
      const s = await saveGraph(page, graph.replace('every: 4', 'every: "four"'), 'errors');
      console.log('after a broken edit:', JSON.stringify(s.errors).slice(0, 200));
      assert.match(await page.textContent('#errors'), /every/);
      assert.equal(s.pieces, 6, 'the last good run stays drawn');
      assert.match(await page.textContent('#pane-left'), /Last good run/, 'the pane says what it shows');
      assert.ok(await page.isVisible('#pane-left .stale'));
      assert.match(s.panes[0].stale, /^Last good run, finished \d/);
      await page.screenshot({ path: join(repo, 'target', 'viewer-e2e-last-good-run.png') });
    } finally {
      await saveGraph(page, graph, 'clean');
    }
    const s = await page.evaluate(() => window.shellflowState);
    assert.equal(s.panes[0].stale, null, 'a good run again: not marked');
    assert.ok(!(await page.isVisible('#pane-left .stale')));
  });

  await section('a node failing at run time shows its error while the rest is drawn', async () => {
    try {
      // A speed whose flow the robot's analog output cannot carry.
      await saveGraph(page, graph.replace('layer_height_mm: 2.0', 'layer_height_mm: 2.0, speed_mm_s: 500.0'), 'errors');
      assert.match(await page.textContent('#errors'), /robot: .*flow/);
      assert.match(await page.textContent('#nodes'), /failed/);
      const s = await page.evaluate(() => window.shellflowState);
      assert.equal(s.pieces, 6, 'the pieces of the node that ran are still drawn');
      assert.match(await page.textContent('#files'), /robot failed in this run/);
      assert.equal(await page.locator('#files a').count(), 0, 'a failed export lists no file');
    } finally {
      await saveGraph(page, graph, 'clean');
    }
    await page.waitForTimeout(500);
    await page.screenshot({ path: join(repo, 'target', 'viewer-e2e.png') });
  });

  await section('the server killed and started again: the page says so, then reconnects', async () => {
    await page.evaluate(() => { window.__sameDocument = true; });
    const before = await page.evaluate(() => window.shellflowState);
    server.kill('SIGKILL');
    await page.waitForSelector('#connection:not([hidden])', { timeout: 15000 });
    assert.match(await page.textContent('#connection'), /not answering/);
    let s = await page.evaluate(() => window.shellflowState);
    assert.equal(s.connection.status, 'lost');
    assert.match(s.panes[0].stale || '', /^Not current: the server is not answering/);
    assert.equal(s.pieces, 6, 'what it served before stays drawn, marked');
    await page.screenshot({ path: join(repo, 'target', 'viewer-e2e-server-gone.png') });

    ({ server, address } = await startViewer(watchArgs, dir, 120000, port));
    servers.push(server);
    // The restarted server serves before its first run is done; the page shows that run once it is.
    await page.waitForFunction(() => window.shellflowState.connection.status === 'open' &&
      window.shellflowState.connection.restarts === 1 && window.shellflowState.generation >= 1, null, { timeout: 120000 });
    s = await page.evaluate(() => window.shellflowState);
    assert.notEqual(s.connection.instance, before.connection.instance);
    assert.equal(s.pieces, 6);
    assert.ok(s.panes[0].drawn.paths > 0);
    assert.equal(s.panes[0].stale, null);
    assert.ok(!(await page.isVisible('#connection')));
    assert.ok(await page.evaluate(() => window.__sameDocument === true), 'reconnected without a reload');
  });

  await section('a server that stops answering without closing is noticed, and reconnected to', async () => {
    const before = await page.evaluate(() => window.shellflowState.connection);
    server.kill('SIGSTOP');
    try {
      await page.waitForSelector('#connection:not([hidden])', { timeout: 30000 });
      assert.match(await page.textContent('#connection'), /not answering/);
      assert.equal(await page.evaluate(() => window.shellflowState.connection.status), 'lost');
    } finally {
      server.kill('SIGCONT');
    }
    await page.waitForFunction(r => window.shellflowState.connection.status === 'open' &&
      window.shellflowState.connection.reconnects > r, before.reconnects, { timeout: 30000 });
    const s = await page.evaluate(() => window.shellflowState);
    assert.equal(s.connection.instance, before.instance, 'the same server');
    assert.equal(s.connection.restarts, before.restarts);
    assert.equal(s.panes[0].stale, null);
  });

  await section('a variant file beside the graph, updated on its own save', async () => {
    // `watch g.ron --view --beside h.ron` shows h's ribs beside g's, and an edit of h.ron
    // updates the right pane only.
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
  });
} catch (err) {
  console.error(err);
  code = 1;
} finally {
  await browser.close();
  for (const s of servers) { s.kill('SIGCONT'); s.kill(); }
  rmSync(dir, { recursive: true, force: true });
}
if (failed.length) {
  console.error(failed.length + ' section(s) failed:\n  ' + failed.join('\n  '));
  code = 1;
}
process.exit(code);
