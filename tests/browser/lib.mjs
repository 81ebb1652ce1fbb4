// Shared by the browser scripts: start shellflow and wait for its viewer address, and launch
// Debian's headless Chromium (or $CHROMIUM) the way both the test and the screenshots need it.
import { chromium } from 'playwright-core';
import { spawn } from 'node:child_process';
import { createInterface } from 'node:readline';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');

// The binary: $SHELLFLOW_BIN, else target/debug/shellflow.
export const bin = process.env.SHELLFLOW_BIN || join(repo, 'target', 'debug', 'shellflow');

// Runs `shellflow ARGS --port PORT` (0: any free port) in `cwd`; resolves to {server, address}
// once it prints "viewer at http://…".
export function startViewer(args, cwd, timeoutMs = 300000, port = 0) {
  const server = spawn(bin, [...args, '--port', String(port)], { cwd, stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((ok, fail) => {
    const timer = setTimeout(() => fail(new Error('no viewer address in ' + timeoutMs / 1000 + ' s')), timeoutMs);
    createInterface({ input: server.stdout }).on('line', line => {
      const m = line.match(/^viewer at (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); ok({ server, address: m[1] }); }
    });
    server.on('exit', code => fail(new Error('shellflow exited with ' + code)));
  });
}

// `extraArgs`: more Chromium switches (the test maps a made-up host name to 127.0.0.1 with
// --host-resolver-rules, as a rebinding DNS server would).
export function launchChromium(extraArgs = []) {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run', '--enable-unsafe-swiftshader', ...extraArgs],
  });
}

// Waits until the page has drawn the state of at least `generation`.
export function waitLoaded(page, generation = 1, timeout = 300000) {
  return page.waitForFunction(g => window.shellflowState && window.shellflowState.loaded && window.shellflowState.generation >= g,
    generation, { timeout });
}
