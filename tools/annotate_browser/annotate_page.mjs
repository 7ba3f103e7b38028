// Drives the annotate page in Debian's headless chromium over the DevTools protocol
// (chrome-remote-interface), clicking as a person would: the ground points and every
// node of an annotations file in the frames it names, each node's radius typed in, then
// Save; then it waits for the live run (the page runs once every node is placed) and its
// report; then one bad click. A screenshot of the page after each step goes to OUT.
// Prints one JSON line: what the page said at each step.
//
//   node tools/annotate_browser/annotate_page.mjs URL ANNOTATIONS.json OUT_DIR
//
// Exit 0 when every step ran (the caller judges the results), 1 when the page or the
// browser failed (printed), 2 on bad arguments.
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import CDP from 'chrome-remote-interface';

const [url, annotationsFile, outDir] = process.argv.slice(2);
if (!url || !annotationsFile || !outDir) {
  console.error('usage: node annotate_page.mjs URL ANNOTATIONS.json OUT_DIR');
  process.exit(2);
}
const annotations = JSON.parse(readFileSync(annotationsFile, 'utf8'));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Chromium on a port it picks (--remote-debugging-port=0), read from its "DevTools
// listening on ws://127.0.0.1:PORT/..." line: no port of ours can collide.
async function startChromium() {
  const profile = mkdtempSync(join(tmpdir(), 'skelseg-annotate-chromium-'));
  const chromium = spawn('chromium', ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync',
    '--remote-debugging-port=0', `--user-data-dir=${profile}`, '--window-size=1400,1000', 'about:blank'],
  { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  chromium.stderr.on('data', (d) => { log += d; });
  for (let i = 0; i < 200; ++i) {
    const m = /DevTools listening on ws:\/\/[^:]+:(\d+)\//.exec(log);
    if (m) {
      const port = Number(m[1]);
      try {
        const targets = await CDP.List({ port });
        if (targets.some((t) => t.type === 'page')) return { chromium, port, profile, log: () => log };
      } catch (e) { /* not up yet */ }
    }
    await sleep(100);
  }
  chromium.kill('SIGKILL');
  throw new Error('chromium did not start: ' + log.slice(-2000));
}

const result = { steps: [], screenshots: [], console: [] };
let browser;
let client;
try {
  browser = await startChromium();
  client = await CDP({ port: browser.port });
  const { Page, Runtime, Input } = client;
  await Page.enable();
  await Runtime.enable();
  Runtime.consoleAPICalled((e) => result.console.push(e.args.map((a) => a.value).join(' ')));
  Runtime.exceptionThrown((e) => result.console.push('exception: ' + e.exceptionDetails.text + ' ' +
    (e.exceptionDetails.exception ? e.exceptionDetails.exception.description : '')));

  const evaluate = async (expression) => {
    const r = await Runtime.evaluate({ expression, awaitPromise: true, returnByValue: true });
    if (r.exceptionDetails) throw new Error('page: ' + r.exceptionDetails.text + ' in ' + expression);
    return r.result.value;
  };
  const waitFor = async (expression, ms) => {
    const until = Date.now() + ms;
    for (;;) {
      const v = await evaluate(expression);
      if (v) return v;
      if (Date.now() > until) throw new Error('timed out waiting for ' + expression);
      await sleep(50);
    }
  };
  let shots = 0;
  const screenshot = async (name) => {
    const { data } = await Page.captureScreenshot({ format: 'png' });
    const file = join(outDir, String(++shots).padStart(2, '0') + '_' + name + '.png');
    writeFileSync(file, Buffer.from(data, 'base64'));
    result.screenshots.push(file);
  };
  const message = () => evaluate("document.getElementById('message').textContent");
  const idle = () => waitFor('window.__pending === 0 && state.busy === 0', 10000);

  const t0 = Date.now();
  await Page.navigate({ url });
  await waitFor("document.body && document.body.dataset.ready === '1'", 20000);
  result.open_ms = Date.now() - t0;
  // Count the page's requests in flight, to know when a click's answers have come back.
  await evaluate(`(() => { window.__pending = 0; const f = window.fetch;
    window.fetch = (...a) => { ++window.__pending; return f(...a).finally(() => --window.__pending); }; return 1; })()`);
  await evaluate("(() => { document.getElementById('live').checked = false; return 1; })()");  // runs by the steps below
  await screenshot('opened');

  const select = (target) => evaluate(`(() => { document.querySelector('#targets li[data-target="${target}"]').click(); return 1; })()`);
  const showFrame = (frame) => evaluate(`(() => { document.querySelector('#strip img[data-frame="${frame}"]').click(); return 1; })()`);
  // A click on the frame's pixel (x, y): at the canvas's CSS position of that pixel's point.
  const clickPixel = async (pixel) => {
    const at = await evaluate(`(() => { const r = document.getElementById('overlay').getBoundingClientRect();
      return [r.left, r.top, r.width / ${'state.scan.color.width'}]; })()`);
    const x = at[0] + (pixel[0] + 0.5) * at[2], y = at[1] + (pixel[1] + 0.5) * at[2];
    await Input.dispatchMouseEvent({ type: 'mouseMoved', x, y });
    await Input.dispatchMouseEvent({ type: 'mousePressed', x, y, button: 'left', clickCount: 1 });
    await Input.dispatchMouseEvent({ type: 'mouseReleased', x, y, button: 'left', clickCount: 1 });
    await idle();
  };

  // Ground.
  await select('ground');
  for (const c of annotations.ground.clicks) {
    await showFrame(c.frame);
    await clickPixel(c.pixel);
  }
  result.steps.push({ step: 'ground', info: await evaluate(`document.querySelector('#targets li[data-target="ground"] .info').textContent`) });
  await screenshot('ground');
  // Nodes, then their radii.
  const nodes = Object.entries(annotations.skeleton.nodes);
  for (const [name, node] of nodes) {
    await select(name);
    for (const c of node.clicks) {
      await showFrame(c.frame);
      await clickPixel(c.pixel);
    }
  }
  await showFrame(nodes[0][1].clicks[0].frame);
  await screenshot('nodes');
  for (const [name, node] of nodes) {
    if (node.radius === undefined) continue;
    await evaluate(`(() => { const i = document.querySelector('input[data-radius="${name}"]');
      i.value = '${node.radius * 1000}'; i.dispatchEvent(new Event('change')); return 1; })()`);
  }
  await idle();
  await screenshot('radii');
  result.steps.push({ step: 'nodes', infos: await evaluate(`[...document.querySelectorAll('#targets li .info')].map((e) => e.textContent)`) });
  // Save.
  await evaluate("(() => { document.getElementById('save').click(); return 1; })()");
  await idle();
  result.steps.push({ step: 'save', message: await message() });
  // The live run: the Run button, then its report in the result pane.
  const tRun = Date.now();
  await evaluate("(() => { document.getElementById('run').click(); return 1; })()");
  await waitFor("document.getElementById('result').src.includes('/api/result/report.html') || document.getElementById('run-status').className === 'error'", 300000);
  await waitFor(`(() => { const f = document.getElementById('result'); const d = f.contentDocument;
    const i = d && d.body ? d.body.dataset.images || '' : ''; return /^(ok|broken)/.test(i) ? i : ''; })()`, 60000).catch(() => '');
  result.run_ms = Date.now() - tRun;
  result.steps.push({ step: 'run', status: await evaluate("document.getElementById('run-status').textContent"),
                      images: await evaluate(`(() => { const d = document.getElementById('result').contentDocument;
                        return d && d.body ? (d.body.dataset.images || '') : ''; })()`) });
  await screenshot('run');
  // A bad click: the first node clicked again in another frame, far from where it is.
  const [badName, badNode] = nodes[0];
  const used = new Set(badNode.clicks.map((c) => c.frame));
  let badFrame = 0;
  while (used.has(badFrame)) ++badFrame;
  await select(badName);
  await showFrame(badFrame);
  await clickPixel([2, 2]);
  result.steps.push({ step: 'bad_click', node: badName, frame: badFrame,
                      info: await evaluate(`document.querySelector('#targets li[data-target="${badName}"] .info').textContent`) });
  await screenshot('bad_click');
  // Undo takes it back.
  await evaluate("(() => { document.getElementById('undo').click(); return 1; })()");
  await idle();
  result.steps.push({ step: 'undo', info: await evaluate(`document.querySelector('#targets li[data-target="${badName}"] .info').textContent`) });
} catch (e) {
  result.error = String(e && e.stack ? e.stack : e);
} finally {
  if (client) await client.close().catch(() => {});
  if (browser) {
    const exited = new Promise((r) => browser.chromium.once('exit', r));
    browser.chromium.kill('SIGTERM');
    await Promise.race([exited, sleep(3000)]);
    browser.chromium.kill('SIGKILL');
    await sleep(200);  // its helper processes may still be writing the profile
    try { rmSync(browser.profile, { recursive: true, force: true, maxRetries: 5, retryDelay: 200 }); } catch (e) { /* a temp folder left */ }
  }
}
console.log(JSON.stringify(result));
process.exit(result.error ? 1 : 0);
