// skelseg annotate: the page. Plain JavaScript, no framework, nothing from the network;
// every number about cameras and geometry comes from the server (docs/annotate-api.md),
// which computes it with the same code `skelseg run` uses.
'use strict';

const state = {
  scan: null,           // GET /api/scan
  template: 'humanoid',
  tree: [],             // [[name, parent]...]
  inlineTree: null,     // an inline tree kept from a loaded file
  ground: [],           // clicks [{frame, pixel:[x, y]}]
  groundOther: null,    // a file's ground given as points or a plane: kept as it was
  nodes: {},            // name -> {clicks: [], radius: metres|null, position: [..]|null}
  selected: 'ground',
  frame: 0,
  zoom: 1,
  history: [],          // undo: snapshots of the annotations
  solved: {},           // name -> POST /api/node reply, or {error}
  groundFit: null,      // POST /api/ground reply, or {error}
  runErrors: {},        // name -> the last run's error text for that node
  lastRun: null,        // the last finished run (status.last)
  liveTimer: null,
  busy: 0,              // changes whose answers are not all drawn yet
};

const $ = (id) => document.getElementById(id);

function message(text, isError) {
  const m = $('message');
  m.textContent = text;
  m.className = isError ? 'error' : '';
}

async function api(method, path, body) {
  const init = { method, headers: {} };
  if (body !== undefined) {
    init.body = JSON.stringify(body);
    init.headers['Content-Type'] = 'application/json';
  }
  const response = await fetch(path, init);
  const text = await response.text();
  let json = null;
  try { json = JSON.parse(text); } catch (e) { json = { error: { text: text } }; }
  return { status: response.status, ok: response.ok, json };
}

// ---- the annotations document ------------------------------------------------------

function documentOf() {
  const nodes = {};
  for (const [name] of state.tree) {
    const n = state.nodes[name];
    if (!n) continue;
    const out = {};
    if (n.clicks.length) out.clicks = n.clicks.map((c) => ({ frame: c.frame, pixel: [c.pixel[0], c.pixel[1]] }));
    if (n.position) out.position = n.position;
    if (n.radius !== null && n.radius !== undefined) out.radius = n.radius;
    if (out.clicks || out.position) nodes[name] = out;
  }
  const skeleton = state.inlineTree ? { tree: state.inlineTree, nodes } : { template: state.template, nodes };
  const ground = state.groundOther && !state.ground.length ? state.groundOther : { clicks: state.ground };
  return { format: 'skelseg-annotations/1', ground, skeleton };
}

function snapshot() {
  return JSON.stringify({ template: state.template, inlineTree: state.inlineTree, ground: state.ground,
                          groundOther: state.groundOther, nodes: state.nodes });
}

function remember() {
  state.history.push(snapshot());
  if (state.history.length > 200) state.history.shift();
}

function restore(text) {
  const s = JSON.parse(text);
  state.template = s.template;
  state.inlineTree = s.inlineTree;
  state.ground = s.ground;
  state.groundOther = s.groundOther;
  state.nodes = s.nodes;
  setTree();
}

function setTree() {
  state.tree = state.inlineTree ? state.inlineTree : state.scan.templates[state.template];
  for (const [name] of state.tree) if (!state.nodes[name]) state.nodes[name] = { clicks: [], radius: null, position: null };
  for (const name of Object.keys(state.nodes)) if (!state.tree.some(([n]) => n === name)) delete state.nodes[name];
}

function load(file) {
  if (!file) return;
  const sk = file.skeleton || {};
  state.inlineTree = sk.tree || null;
  if (sk.template) state.template = sk.template;
  state.nodes = {};
  setTree();
  for (const [name, n] of Object.entries(sk.nodes || {})) {
    if (!state.nodes[name]) continue;
    state.nodes[name] = { clicks: (n.clicks || []).map((c) => ({ frame: c.frame, pixel: c.pixel })),
                          radius: n.radius === undefined ? null : n.radius, position: n.position || null };
  }
  const g = file.ground || {};
  state.ground = (g.clicks || []).map((c) => ({ frame: c.frame, pixel: c.pixel }));
  state.groundOther = g.clicks ? null : g;
}

function framesOf(clicks) { return new Set(clicks.map((c) => c.frame)).size; }

function allPlaced() {
  if (state.ground.length < 3 && !state.groundOther) return false;
  return state.tree.every(([name]) => {
    const n = state.nodes[name];
    return n.position || framesOf(n.clicks) >= 2;
  });
}

// ---- geometry from the server --------------------------------------------------------

async function solveNode(name) {
  const n = state.nodes[name];
  if (framesOf(n.clicks) < 2) { delete state.solved[name]; return; }
  const r = await api('POST', '/api/node', { clicks: n.clicks });
  state.solved[name] = r.ok ? r.json : { error: r.json.error.message };
}

async function solveGround() {
  if (state.ground.length < 3) { state.groundFit = null; return; }
  const r = await api('POST', '/api/ground', { clicks: state.ground });
  state.groundFit = r.ok ? r.json : { error: r.json.error.message };
}

async function solveAll() {
  await solveGround();
  for (const [name] of state.tree) await solveNode(name);
}

// ---- drawing -------------------------------------------------------------------------

const palette = ['#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#46f0f0', '#f032e6', '#bcf60c',
                 '#008080', '#9a6324', '#800000', '#808000', '#000075', '#ff7f50', '#2f4f4f', '#ff1493',
                 '#1e90ff', '#daa520', '#7b68ee', '#32cd32'];

function colorOf(name) {
  const i = state.tree.findIndex(([n]) => n === name);
  return palette[(i < 0 ? 0 : i) % palette.length];
}

function toScreen(pixel) { return [(pixel[0] + 0.5) * state.zoom, (pixel[1] + 0.5) * state.zoom]; }

function drawCross(ctx, p, color, size) {
  ctx.strokeStyle = color;
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(p[0] - size, p[1]); ctx.lineTo(p[0] + size, p[1]);
  ctx.moveTo(p[0], p[1] - size); ctx.lineTo(p[0], p[1] + size);
  ctx.stroke();
}

function label(ctx, p, text, color) {
  ctx.font = '12px system-ui, sans-serif';
  const w = ctx.measureText(text).width;
  ctx.fillStyle = 'rgba(255,255,255,0.85)';
  ctx.fillRect(p[0] + 6, p[1] - 14, w + 6, 16);
  ctx.fillStyle = color;
  ctx.fillText(text, p[0] + 9, p[1] - 2);
}

function draw() {
  const canvas = $('overlay');
  const ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const f = state.frame;
  if (state.groundFit && state.groundFit.grid) {
    ctx.strokeStyle = 'rgba(0, 200, 255, 0.7)';
    ctx.lineWidth = 1;
    for (const line of state.groundFit.grid[f]) {
      ctx.beginPath();
      line.forEach((p, i) => { const s = toScreen(p); if (i) ctx.lineTo(s[0], s[1]); else ctx.moveTo(s[0], s[1]); });
      ctx.stroke();
    }
  }
  state.ground.forEach((c, i) => {
    if (c.frame !== f) return;
    const rejected = state.groundFit && state.groundFit.rejected && state.groundFit.rejected.includes(i);
    drawCross(ctx, toScreen(c.pixel), rejected ? '#ff0000' : '#00c8ff', 7);
  });
  for (const [name] of state.tree) {
    const n = state.nodes[name];
    const color = colorOf(name);
    const solved = state.solved[name];
    n.clicks.forEach((c, i) => {
      if (c.frame !== f) return;
      const flagged = solved && solved.flagged && solved.flagged.includes(i);
      drawCross(ctx, toScreen(c.pixel), flagged ? '#ff0000' : color, 6);
      if (flagged) label(ctx, toScreen(c.pixel), name + ': ' + solved.reprojection_px[i].toFixed(1) + ' px off', '#b00020');
    });
    if (solved && solved.frames && solved.frames[f]) {
      const at = solved.frames[f];
      const s = toScreen(at.pixel);
      ctx.strokeStyle = color;
      ctx.lineWidth = 2;
      ctx.beginPath();
      const r = n.radius ? n.radius * at.px_per_m * state.zoom : 3;
      ctx.arc(s[0], s[1], Math.max(2, r), 0, 2 * Math.PI);
      ctx.stroke();
      const worst = Math.max(...solved.reprojection_px);
      label(ctx, s, name + ' ' + worst.toFixed(1) + ' px', color);
    }
  }
}

function renderTargets() {
  const list = $('targets');
  list.textContent = '';
  const rows = [['ground', null]].concat(state.tree);
  for (const [name] of rows) {
    const li = document.createElement('li');
    li.dataset.target = name;
    if (state.selected === name) li.className = 'selected';
    const title = document.createElement('span');
    title.className = 'name';
    title.textContent = name;
    title.style.color = name === 'ground' ? '#0090c0' : colorOf(name);
    const info = document.createElement('span');
    info.className = 'info';
    if (name === 'ground') {
      const fit = state.groundFit;
      info.textContent = state.groundOther && !state.ground.length ? 'from the file'
        : state.ground.length + ' clicks' + (fit ? (fit.error ? ': ' + fit.error
          : ', rms ' + (fit.rms_m * 1000).toFixed(1) + ' mm, ' + fit.rejected.length + ' rejected') : '');
      if (fit && fit.error) info.classList.add('error');
    } else {
      const n = state.nodes[name];
      const solved = state.solved[name];
      let text = n.position && !n.clicks.length ? 'position from the file'
        : framesOf(n.clicks) + ' frames';
      if (solved && solved.error) { text += ': ' + solved.error; info.classList.add('error'); }
      else if (solved) {
        text += ', ' + Math.max(...solved.reprojection_px).toFixed(1) + ' px';
        if (solved.flagged.length) { text += ' (a click disagrees)'; info.classList.add('error'); }
      }
      if (state.runErrors[name]) { text += ' | ' + state.runErrors[name]; info.classList.add('error'); }
      info.textContent = text;
    }
    li.appendChild(title);
    li.appendChild(info);
    if (name !== 'ground') {
      const radius = document.createElement('input');
      radius.type = 'number';
      radius.min = '0.1';
      radius.step = '0.5';
      radius.title = 'radius (mm)';
      radius.dataset.radius = name;
      const r = state.nodes[name].radius;
      radius.value = r ? (r * 1000).toFixed(1) : '';
      radius.placeholder = 'mm';
      radius.addEventListener('click', (e) => e.stopPropagation());
      radius.addEventListener('change', () => {
        remember();
        const mm = parseFloat(radius.value);
        state.nodes[name].radius = mm > 0 ? mm / 1000 : null;
        changed(false);
      });
      const estimate = document.createElement('button');
      estimate.textContent = 'estimate';
      estimate.title = "the radius the last run estimated from the solid";
      estimate.addEventListener('click', (e) => {
        e.stopPropagation();
        const last = state.lastRun;
        const node = last && last.ok && last.nodes ? last.nodes[name] : null;
        if (!node) { message('run once first: the estimate comes from the fused solid', true); return; }
        remember();
        state.nodes[name].radius = node.radius;
        changed(false);
      });
      li.appendChild(radius);
      li.appendChild(estimate);
    }
    li.addEventListener('click', () => { state.selected = name; renderTargets(); });
    list.appendChild(li);
  }
}

function showFrame(f) {
  state.frame = f;
  const img = $('frame');
  img.src = '/api/frame/' + f;
  for (const t of document.querySelectorAll('#strip img')) t.classList.toggle('current', Number(t.dataset.frame) === f);
  $('frame-caption').textContent = 'frame ' + f + ' of ' + state.scan.frames;
}

function sizeCanvas() {
  const img = $('frame');
  const w = state.scan.color.width * state.zoom, h = state.scan.color.height * state.zoom;
  img.style.width = w + 'px';
  img.style.height = h + 'px';
  const canvas = $('overlay');
  canvas.width = w;
  canvas.height = h;
  draw();
}

// ---- actions -------------------------------------------------------------------------

async function changed(geometry, which) {
  ++state.busy;  // tests wait for 0: every answer drawn
  try {
    if (geometry) {
      if (which === 'ground') await solveGround();
      else if (which) await solveNode(which);
      else await solveAll();
    }
    renderTargets();
    draw();
  } finally {
    --state.busy;
  }
  if ($('live').checked && allPlaced()) {
    clearTimeout(state.liveTimer);
    state.liveTimer = setTimeout(run, 500);
  }
}

function onCanvasClick(e) {
  if (e.button !== 0) return;
  const rect = $('overlay').getBoundingClientRect();
  const x = (e.clientX - rect.left) / state.zoom - 0.5, y = (e.clientY - rect.top) / state.zoom - 0.5;
  const click = { frame: state.frame, pixel: [Math.round(x * 1000) / 1000, Math.round(y * 1000) / 1000] };
  remember();
  if (state.selected === 'ground') {
    state.ground.push(click);
    changed(true, 'ground');
  } else {
    const n = state.nodes[state.selected];
    n.clicks = n.clicks.filter((c) => c.frame !== state.frame);  // one click per frame and node
    n.clicks.push(click);
    changed(true, state.selected);
  }
}

async function undo() {
  const last = state.history.pop();
  if (!last) { message('nothing to undo'); return; }
  restore(last);
  message('undone');
  await changed(true);
}

async function save() {
  const r = await api('POST', '/api/save', documentOf());
  if (r.ok) message('saved ' + r.json.saved);
  else message('not saved: ' + r.json.error.text, true);
}

async function run() {
  const r = await api('POST', '/api/run', documentOf());
  if (!r.ok) { message('run refused: ' + r.json.error.text, true); return; }
  $('run-status').textContent = 'running...';
  poll();
}

async function poll() {
  const r = await api('GET', '/api/status');
  const s = r.json;
  if (s.state === 'running' || s.state === 'queued') {
    $('run-status').textContent = s.state + '...';
    setTimeout(poll, 250);
    return;
  }
  showRun(s.last);
}

function showRun(last) {
  if (!last) return;
  state.lastRun = last;
  state.runErrors = {};
  const status = $('run-status');
  if (last.ok) {
    status.className = '';
    status.textContent = 'run ' + last.run + ': ' + last.wall_s.toFixed(2) + ' s; recomputed ' +
      (last.recomputed.length ? last.recomputed.join(', ') : 'nothing (all cached)');
    $('result').src = last.report;
  } else {
    status.className = 'error';
    status.textContent = 'run ' + last.run + ' failed: ' + last.error.text;
    const m = /^\/skeleton\/nodes\/([^/]+)/.exec(last.error.field || '');
    if (m) state.runErrors[m[1]] = last.error.message;
  }
  renderTargets();
}

async function start() {
  const r = await api('GET', '/api/scan');
  state.scan = r.json;
  $('scan-name').textContent = state.scan.name + ' (' + state.scan.frames + ' frames)';
  // The largest of 1x-4x that leaves room for the lists beside the frame.
  state.zoom = Math.max(1, Math.min(4, Math.floor((window.innerWidth - 600) / state.scan.color.width)));
  $('zoom').value = String(state.zoom);
  const select = $('template');
  for (const name of Object.keys(state.scan.templates)) {
    const o = document.createElement('option');
    o.value = name;
    o.textContent = name;
    select.appendChild(o);
  }
  load(state.scan.annotations);
  if (!state.tree.length) setTree();
  select.value = state.template;
  if (state.inlineTree) { select.disabled = true; select.title = 'the loaded file gives its own tree'; }
  select.addEventListener('change', () => { remember(); state.template = select.value; state.solved = {}; setTree(); changed(true); });
  $('zoom').addEventListener('change', () => { state.zoom = Number($('zoom').value); sizeCanvas(); });
  $('load-file').addEventListener('change', async () => {
    const file = $('load-file').files[0];
    if (!file) return;
    let parsed;
    try { parsed = JSON.parse(await file.text()); } catch (e) { message(file.name + ': not JSON: ' + e.message, true); return; }
    if (!parsed || typeof parsed !== 'object' || !parsed.skeleton) { message(file.name + ': no "skeleton" in it', true); return; }
    const t = parsed.skeleton.template, tree = parsed.skeleton.tree;
    if (tree ? !Array.isArray(tree) || !tree.every((e) => Array.isArray(e) && typeof e[0] === 'string')
             : !state.scan.templates[t]) {
      message(file.name + ': /skeleton: expected a "template" (' + Object.keys(state.scan.templates).join(' or ') +
              ') or a "tree" of [node, parent] pairs', true);
      return;
    }
    remember();
    state.solved = {};
    load(parsed);
    select.value = state.template;
    select.disabled = !!state.inlineTree;
    message('loaded ' + file.name + ' (not saved yet)');
    await changed(true);
  });
  const strip = $('strip');
  for (let f = 0; f < state.scan.frames; ++f) {
    const box = document.createElement('div');
    box.className = 'thumb';
    const t = document.createElement('img');
    t.src = '/api/thumb/' + f;
    t.alt = 'frame ' + f;
    t.dataset.frame = String(f);
    t.addEventListener('click', () => { showFrame(f); draw(); });
    const n = document.createElement('span');
    n.textContent = String(f);
    box.appendChild(t);
    box.appendChild(n);
    strip.appendChild(box);
  }
  // Pointer events carry fractional positions (mouse events are whole CSS pixels).
  $('overlay').addEventListener('pointerdown', onCanvasClick);
  // The result pane opens on the report's mesh and test poses, not its title.
  $('result').addEventListener('load', () => {
    const d = $('result').contentDocument;
    const h = d ? [...d.querySelectorAll('h2')].find((e) => e.textContent.startsWith('Mesh coloured')) : null;
    if (h) d.defaultView.scrollTo(0, h.offsetTop);  // the pane only: scrollIntoView would move the page too
  });
  $('undo').addEventListener('click', undo);
  $('save').addEventListener('click', save);
  $('run').addEventListener('click', run);
  document.addEventListener('keydown', (e) => { if ((e.ctrlKey || e.metaKey) && e.key === 'z') { e.preventDefault(); undo(); } });
  showFrame(0);
  sizeCanvas();
  await changed(true);
  message(state.scan.annotations ? 'resumed ' + state.scan.annotations_file : 'new annotations: ' + state.scan.annotations_file);
  document.body.dataset.ready = '1';
}

start().catch((e) => message('could not start: ' + e, true));
