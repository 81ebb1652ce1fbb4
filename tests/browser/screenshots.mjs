// The README's screenshots of the viewer, made again: runs `shellflow view` on graphs/default.ron
// and graphs/costa.ron and saves each view below examples/screenshots/. Not a test; run it after
// changing the page or the stages, then look at the pictures before committing them:
//
//   cargo build --release && SHELLFLOW_BIN=target/release/shellflow node tests/browser/screenshots.mjs
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { repo, startViewer, launchChromium, waitLoaded } from './lib.mjs';

const out = join(repo, 'examples', 'screenshots');
mkdirSync(out, { recursive: true });

// [graph, file, view settings (the page's URL parameters)]
const shots = [
  ['graphs/default.ron', 'default-pieces.png', 'left=ribs'],
  ['graphs/default.ron', 'default-piece-on-plate.png', 'left=ribs&piece=U01'],
  ['graphs/default.ron', 'default-mesh-and-partition.png', 'left=surface&right=angle'],
  ['graphs/costa.ron', 'costa-paper-vs-greedy.png', 'left=angle&right=angle_g&side=V'],
];

const browser = await launchChromium();
let code = 0;
try {
  for (const graph of [...new Set(shots.map(s => s[0]))]) {
    const { server, address } = await startViewer(['view', graph], repo);
    try {
      for (const [, file, query] of shots.filter(s => s[0] === graph)) {
        const page = await browser.newPage({ viewport: { width: 1400, height: 820 } });
        await page.goto(address + '?' + query);
        await waitLoaded(page);
        await page.waitForTimeout(1000);
        const state = await page.evaluate(() => window.shellflowState);
        if (state.errors.length) throw new Error(file + ': ' + state.errors.join('\n'));
        await page.screenshot({ path: join(out, file) });
        console.log('wrote', join('examples', 'screenshots', file), JSON.stringify(state.panes.map(p => p.node)));
        await page.close();
      }
    } finally {
      server.kill();
    }
  }
} catch (err) {
  console.error(err);
  code = 1;
} finally {
  await browser.close();
}
process.exit(code);
