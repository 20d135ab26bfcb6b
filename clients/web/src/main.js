// kinedyn live viewer: the relay's frames drawn with three.js, commands sent back over the same
// WebSocket (see clients/python/kinedyn/viewer/relay.py).
import * as THREE from 'three';
import { decodeFrame, garmentVertices } from './wire.js';
import { SnapshotBuffer, blendSegments, lerpArray, DELAY_S } from './interp.js';
import { Scene } from './scene.js';
import { ui } from './ui.js';

const canvas = document.getElementById('view');
const scene = new Scene(canvas);
const buffer = new SnapshotBuffer();
const state = {
  hello: null,
  owned: new Set(),
  frames: 0,
  rendered: 0,
  fps: 0,
  arrivalMs: [], // relay → page handler, ms
  displayMs: [], // relay → on screen, ms (includes the fixed interpolation delay)
  serverMs: [], // server's stream → on screen, ms (the same, plus the relay's decoding)
  renderMs: [], // the page's own work: a render (draw() to scene.render() done), ms
  handleMs: [], // decoding a frame message, ms
  events: [],
  replies: [],
  stats: null,
  triangles: new Map(), // "id/name" → {topo, indices}
  follow: null,
  bytes: 0,
};

function resize() {
  scene.resize(window.innerWidth, window.innerHeight);
}
window.addEventListener('resize', resize);
resize();

// ---- the connection ------------------------------------------------------------------------
let ws = null;
// Frames in flight (?window=N to try others).
const FLOW_WINDOW = Math.max(1, Number(new URLSearchParams(window.location.search).get('window')) || 2);
const ACK = '{"op":"ack"}';
let nextId = 1;
const pending = new Map();

function connect() {
  const url = new URL('ws', window.location.href);
  url.protocol = url.protocol === 'https:' ? 'wss:' : 'ws:';
  ws = new WebSocket(url);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => {
    ui.status('connected');
    // Flow control: at most FLOW_WINDOW frames in flight, so a slow page gets the newest frames
    // rather than a backlog (the relay drops the stale ones).
    ws.send(JSON.stringify({ op: 'flow', window: FLOW_WINDOW }));
  };
  ws.onclose = () => {
    ui.status('disconnected, retrying…');
    setTimeout(connect, 1000);
  };
  ws.onmessage = (msg) => {
    if (typeof msg.data === 'string') onJson(JSON.parse(msg.data));
    else if (onBinary(msg.data)) ws.send(ACK); // frames are acknowledged (flow control)
  };
}

export function send(request) {
  const id = nextId++;
  return new Promise((resolve) => {
    pending.set(id, resolve);
    ws.send(JSON.stringify({ ...request, id }));
  });
}

function onJson(m) {
  if (m.type === 'hello') {
    state.hello = m;
    scene.models = m.models;
    state.owned = new Set(m.owned);
    ui.hello(m);
  } else if (m.type === 'models') {
    scene.models = m.models;
  } else if (m.type === 'owned') {
    state.owned = new Set(m.owned);
    ui.owned(state.owned);
  } else if (m.type === 'stats') {
    state.stats = m.stats;
    ui.stats(m.stats, state);
  } else if (m.type === 'reply') {
    state.replies.push(m);
    const resolve = pending.get(m.id);
    pending.delete(m.id);
    if (resolve) resolve(m);
  } else if (m.type === 'events') {
    // Events come as text too (never dropped, unlike frames under flow control): used from here.
    for (const e of m.events) {
      state.events.push(e);
      if (state.events.length > 500) state.events.shift();
      ui.event(e, scene.overlays.captions);
    }
  } else if (m.type === 'error') {
    ui.caption(m.error, 'bad');
  }
}

// A binary message: a frame (true) or the garments' triangles ("topology", never dropped).
function onBinary(data) {
  const t0 = performance.now();
  const f = decodeFrame(data);
  if (f.type === 'topology') {
    for (const g of f.garments) state.triangles.set(`${g.id}/${g.name}`, { topo: g.topo, indices: f.u32(g.idx, 3 * g.ntri).slice() });
    return false;
  }
  onFrame(data, f, t0);
  return true;
}

function onFrame(data, f, t0) {
  const nowMs = performance.timeOrigin + t0;
  state.frames++;
  state.bytes += data.byteLength;
  state.arrivalMs.push(nowMs - f.relay_ms);
  if (state.arrivalMs.length > 120) state.arrivalMs.shift();
  // Copy the arrays out of the message (the buffer is the message's own).
  for (const c of f.chars) {
    const s = scene.models[c.model].segments.length;
    c.segments = f.f32(c.seg, 7 * s).slice();
    c.targetSegments = c.target !== undefined ? f.f32(c.target, 7 * s).slice() : null;
  }
  for (const g of f.garments) {
    const v = garmentVertices(data, f.base, g);
    g.positions = v.positions;
    g.normals = v.normals;
    const key = `${g.id}/${g.name}`;
    if (g.idx >= 0) state.triangles.set(key, { topo: g.topo, indices: f.u32(g.idx, 3 * g.ntri).slice() });
  }
  for (const d of f.diag) {
    const c = f.chars.find((x) => x.id === d.id);
    const n = c ? 4 * scene.models[c.model].segments.length : 0;
    if (d.stress !== undefined && c) d.stressVectors = f.f32(d.stress, n).slice();
    if (d.held && d.held.stress !== undefined && c) d.held.stressVectors = f.f32(d.held.stress, n).slice();
  }
  delete f.f32;
  delete f.u32;
  buffer.push(f, nowMs / 1000);
  state.handleMs.push(performance.now() - t0);
  if (state.handleMs.length > 120) state.handleMs.shift();
}

// ---- drawing -------------------------------------------------------------------------------
const scratch = new Map();
const scratchTarget = new Map();
let fpsCount = 0, fpsSince = performance.now();

function draw() {
  requestAnimationFrame(draw);
  const t0 = performance.now();
  const nowMs = performance.timeOrigin + t0;
  const s = buffer.sample(nowMs / 1000);
  if (s) {
    const ids = new Set();
    const bChars = new Map(s.b.chars.map((c) => [c.id, c]));
    const aChars = new Map(s.a.chars.map((c) => [c.id, c]));
    for (const [id, cb] of bChars) {
      ids.add(id);
      const ca = aChars.get(id) || cb;
      let out = scratch.get(id);
      if (!out || out.length !== cb.segments.length) scratch.set(id, (out = new Float32Array(cb.segments.length)));
      blendSegments(ca.segments, cb.segments, s.alpha, out);
      const fig = scene.figure(id, cb.model, state.owned.has(id));
      fig.place(out);
      // The target (input) motion, interpolated the same way (the ghost overlay).
      if (cb.targetSegments) {
        let t = scratchTarget.get(id);
        if (!t || t.length !== cb.targetSegments.length) scratchTarget.set(id, (t = new Float32Array(cb.targetSegments.length)));
        blendSegments((ca.targetSegments && ca.targetSegments.length === t.length) ? ca.targetSegments : cb.targetSegments, cb.targetSegments, s.alpha, t);
        fig.placeTarget(t);
      } else {
        fig.placeTarget(null);
      }
    }
    const aG = new Map(s.a.garments.map((g) => [`${g.id}/${g.name}`, g]));
    for (const g of scene.garments.values()) g.mesh.visible = scene.overlays.cloth;
    for (const gb of scene.overlays.cloth ? s.b.garments : []) {
      const key = `${gb.id}/${gb.name}`;
      const ga = aG.get(key) || gb;
      const g = scene.garment(gb.id, gb.name);
      const tri = state.triangles.get(key);
      if (tri && tri.topo !== g.topo) g.setTriangles(tri.indices, tri.topo);
      const pos = lerpArray(ga.positions, gb.positions, s.alpha, new Float32Array(gb.positions.length));
      const nrm = lerpArray(ga.normals, gb.normals, s.alpha, new Float32Array(gb.normals.length));
      g.setSurface(pos, nrm);
    }
    scene.removeMissing(ids);
    scene.update(new Map(s.b.diag.map((d) => [d.id, d])));
    state.shownTick = s.b.tick;
    state.displayMs.push(nowMs - s.b.relay_ms); // the age of the newer frame on screen
    if (state.displayMs.length > 120) state.displayMs.shift();
    // From the frame coming out of the server's stream (at the relay) to the screen.
    if (s.b.recv_ms) {
      state.serverMs.push(nowMs - s.b.recv_ms);
      if (state.serverMs.length > 120) state.serverMs.shift();
    }
    follow();
  }
  scene.render();
  state.renderMs.push(performance.now() - t0);
  if (state.renderMs.length > 120) state.renderMs.shift();
  state.rendered++;
  fpsCount++;
  const t = performance.now();
  if (t - fpsSince >= 1000) {
    state.fps = (fpsCount * 1000) / (t - fpsSince);
    fpsCount = 0;
    fpsSince = t;
    ui.pageStats(state, buffer);
  }
}

const lastTarget = new THREE.Vector3();
function follow() {
  const fig = state.follow !== null ? scene.characters.get(state.follow) : null;
  if (!fig || !fig.transforms) return;
  const p = new THREE.Vector3(fig.transforms[0], 0.9, fig.transforms[2]);
  const delta = p.clone().sub(lastTarget.lengthSq() ? lastTarget : scene.controls.target);
  scene.controls.target.add(delta);
  scene.camera.position.add(delta);
  lastTarget.copy(p);
  scene.controls.update();
}
export function setFollow(id) {
  state.follow = id;
  lastTarget.set(0, 0, 0);
}

// ---- push by dragging ----------------------------------------------------------------------
let drag = null;
const dragLine = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0xffffff, 0.06, 0.04);
dragLine.visible = false;
scene.scene.add(dragLine);
const IMPULSE_PER_METRE = 60; // N·s per metre of drag

function ndc(ev) {
  const r = canvas.getBoundingClientRect();
  return [((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1];
}

function dragPoint(ev) {
  const [x, y] = ndc(ev);
  scene.raycaster.setFromCamera(new THREE.Vector2(x, y), scene.camera);
  const p = new THREE.Vector3();
  return scene.raycaster.ray.intersectPlane(drag.plane, p) ? p : drag.start.clone();
}

function impulseOf(end) {
  const v = end.clone().sub(drag.start).multiplyScalar(IMPULSE_PER_METRE);
  const cap = state.hello ? state.hello.max_impulse : 60;
  if (v.length() > cap) v.setLength(cap);
  return v;
}

canvas.addEventListener('pointerdown', (ev) => {
  if (ev.button !== 0) return;
  const hit = scene.pick(...ndc(ev));
  if (!hit) return;
  scene.controls.enabled = false;
  const normal = scene.camera.getWorldDirection(new THREE.Vector3());
  drag = {
    figure: hit.figure,
    segment: hit.segment,
    start: hit.point,
    local: hit.figure.toSegment(hit.segment, hit.point),
    plane: new THREE.Plane().setFromNormalAndCoplanarPoint(normal, hit.point),
  };
  canvas.setPointerCapture(ev.pointerId);
});
canvas.addEventListener('pointermove', (ev) => {
  if (!drag) return;
  const v = impulseOf(dragPoint(ev));
  dragLine.visible = v.length() > 0.01;
  dragLine.position.copy(drag.start);
  if (dragLine.visible) {
    dragLine.setDirection(v.clone().normalize());
    dragLine.setLength(v.length() / IMPULSE_PER_METRE, 0.06, 0.04);
  }
});
canvas.addEventListener('pointerup', async (ev) => {
  if (!drag) return;
  const v = impulseOf(dragPoint(ev));
  const d = drag;
  drag = null;
  dragLine.visible = false;
  scene.controls.enabled = true;
  if (v.length() < 0.5) return; // a click, not a push
  const segment = d.figure.model.segments[d.segment].name;
  const impulse = [v.x, v.y, v.z].map((x) => +x.toFixed(3));
  const r = await send({ op: 'push', character: d.figure.id, segment, impulse, point: [d.local.x, d.local.y, d.local.z] });
  ui.reply(r, `push ${segment} of ${d.figure.id} (${v.length().toFixed(1)} N·s)`);
});

// ---- what tests and people can reach from the console --------------------------------------
window.kinedyn = {
  state,
  buffer,
  scene,
  send,
  // Where a segment of a character is on the canvas (CSS pixels), for a drag.
  project(id, segmentName) {
    const fig = scene.characters.get(id);
    if (!fig) return null;
    const i = fig.model.segments.findIndex((s) => s.name === segmentName);
    const p = fig.segmentWorld(i).project(scene.camera);
    const r = canvas.getBoundingClientRect();
    return { x: r.left + ((p.x + 1) / 2) * r.width, y: r.top + ((1 - p.y) / 2) * r.height };
  },
  delay: DELAY_S,
};

ui.init({ send, scene, state, setFollow });
connect();
requestAnimationFrame(draw);
