// The panels: spawning, the action menu of each owned character, the follow camera, overlay
// toggles, server stats (GetStats through the relay), page stats and event captions.

const $ = (id) => document.getElementById(id);
let ctx = null;
const replyOf = new Map(); // character id → the row's reply element

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function select(options, cls) {
  return el('select', { class: cls }, ...options.map((o) => el('option', { value: o }, o)));
}

// One caption line per event a person cares about; the full list is kept in #events.
function describe(e) {
  const who = `#${e.character}`;
  switch (e.kind) {
    case 'ACTION_STARTED': return [`${who} started ${e.action}`, 'ok'];
    case 'ACTION_ENDED': return [`${who} finished ${e.action}`, ''];
    case 'ACTION_REJECTED': return [`${who} rejected ${e.action}: ${e.detail}`, 'bad'];
    case 'ACTION_REQUESTED': return [`${who} request queued`, ''];
    case 'IMPULSE_RECEIVED': {
      const v = e.vector || [0, 0, 0];
      return [`${who} pushed on ${e.segment} (${Math.hypot(...v).toFixed(1)} N·s)`, ''];
    }
    case 'PROTECTIVE_STEP': return [`${who} protective step`, 'ok'];
    case 'REACTION_STARTED': return [`${who} reaction: ${e.detail}`, ''];
    case 'FALL': return [`${who} falls`, 'bad'];
    case 'FELL': return [`${who} is on the ground`, 'bad'];
    case 'RECOVERED': return [`${who} stands again`, 'ok'];
    case 'COLLISION': return [`${who} collision on ${e.segment}`, ''];
    case 'SPAWNED': return [`${who} spawned`, ''];
    case 'DESPAWNED': return [`${who} despawned`, ''];
    default: return [`${who} ${e.kind.toLowerCase()}`, ''];
  }
}

function fmt(x, d = 2) {
  return typeof x === 'number' ? x.toFixed(d) : String(x);
}

function table(id, rows) {
  const t = $(id);
  t.replaceChildren(...rows.map(([k, v]) => el('tr', {}, el('td', {}, k), el('td', {}, String(v)))));
}

export const ui = {
  init(c) {
    ctx = c;
    $('spawn').addEventListener('click', async () => {
      const x = parseFloat($('spawn-x').value) || 0, z = parseFloat($('spawn-z').value) || 0;
      const r = await ctx.send({ op: 'spawn', position: [x, 0, z], heading: 0, garment: $('spawn-skirt').checked ? 'skirt' : '' });
      ui.reply(r, 'spawn');
      $('spawn-x').value = (x + 1).toString();
    });
    document.querySelectorAll('[data-overlay]').forEach((box) => {
      box.addEventListener('change', () => { ctx.scene.overlays[box.dataset.overlay] = box.checked; });
    });
    $('follow').addEventListener('change', () => {
      const v = $('follow').value;
      ctx.setFollow(v === '' ? null : Number(v));
    });
  },

  status(text) {
    $('status').textContent = text;
  },

  hello(h) {
    $('world').textContent = `world ${h.world} · ${h.tick_hz} Hz · session ${h.session}`;
    $('cap').textContent = String(h.max_impulse);
    ui.owned(new Set(h.owned));
  },

  owned(ids) {
    const box = $('owned');
    const actions = ctx.state.hello ? ctx.state.hello.actions : [];
    const rows = [...ids].sort((a, b) => a - b).map((id) => {
      const action = select(actions, 'action');
      const pick = actions.indexOf('punch');
      if (pick >= 0) action.selectedIndex = pick;
      const transition = select(['BLEND', 'CONNECT'], 'transition');
      const timing = select(['AFTER_CURRENT', 'IMMEDIATE'], 'timing');
      const reply = el('div', { class: 'reply dim' }, '');
      replyOf.set(id, reply);
      const go = el('button', {
        class: 'request',
        onclick: async () => {
          reply.textContent = '…';
          const r = await ctx.send({ op: 'act', character: id, action: action.value, transition: transition.value, timing: timing.value });
          if (!r.ok) { reply.className = 'reply bad'; reply.textContent = r.error; return; }
          reply.className = r.accepted ? 'reply ok' : 'reply bad';
          reply.textContent = r.accepted
            ? `accepted: ${r.action} starts at tick ${r.start_tick}`
            : `rejected: ${r.reason}`;
        },
      }, 'Request');
      return el('div', { class: 'owned-row', 'data-character': String(id) },
        el('b', {}, `#${id} `), action, el('br'), transition, timing, go, reply);
    });
    if (rows.length) box.replaceChildren(...rows);
    const follow = $('follow');
    const known = new Set([...follow.options].map((o) => o.value));
    for (const id of ids) if (!known.has(String(id))) follow.append(el('option', { value: String(id) }, `#${id} (yours)`));
  },

  reply(r, what) {
    if (r.ok) {
      if (r.op === 'spawn') ui.caption(`spawned #${r.character} (yours)`, 'ok');
      else if (r.op === 'push') ui.caption(`${what}: applied at tick ${r.tick}`, '');
    } else {
      ui.caption(`${what}: ${r.error}`, 'bad');
    }
  },

  event(e, show) {
    const [text, cls] = describe(e);
    $('events').append(el('li', { 'data-kind': e.kind, 'data-character': String(e.character) }, `tick ${e.tick} ${text}`));
    while ($('events').children.length > 200) $('events').firstChild.remove();
    if (e.kind === 'ACTION_REJECTED' && replyOf.has(e.character)) {
      const r = replyOf.get(e.character);
      r.className = 'reply bad';
      r.textContent = `rejected: ${e.detail}`;
    }
    if (show && e.kind !== 'ACTION_REQUESTED') ui.caption(`tick ${e.tick}: ${text}`, cls);
  },

  caption(text, cls) {
    const box = $('captions');
    const line = el('div', { class: cls || '' }, text);
    box.append(line);
    while (box.children.length > 6) box.firstChild.remove();
    setTimeout(() => { line.style.opacity = '0'; }, 3500);
    setTimeout(() => line.remove(), 4200);
  },

  stats(s) {
    if (s.error) { table('stats', [['error', s.error]]); return; }
    table('stats', [
      ['tick', s.tick],
      ['tick p50 / p99 ms', `${fmt(s.tick_ms.p50)} / ${fmt(s.tick_ms.p99)}`],
      ['tick max ms', fmt(s.tick_ms.max)],
      ['late ticks', s.late_ticks],
      ['characters', s.characters],
      ['garments', s.garments],
      ['subscribers', s.subscribers],
      ['frames dropped', s.frames_dropped],
      ['relay tabs', s.relay.tabs],
      ['relay frames', s.relay.frames_relayed],
      ['dropped to tabs', s.relay.frames_dropped_to_tabs],
    ]);
  },

  pageStats(state, buffer) {
    const mean = (a) => (a.length ? a.reduce((x, y) => x + y, 0) / a.length : 0);
    table('page-stats', [
      ['fps', fmt(state.fps, 1)],
      ['frames received', state.frames],
      ['relay → page ms', fmt(mean(state.arrivalMs), 1)],
      ['relay → screen ms', fmt(mean(state.displayMs), 1)],
      ['server → screen ms', fmt(mean(state.serverMs), 1)],
      ['interp. delay ms', (buffer && 1000 * 0.1).toFixed(0)],
      ['late renders', buffer ? buffer.starved : 0],
      ['kB / s', fmt(state.bytes / 1024 / Math.max(1, performance.now() / 1000), 1)],
    ]);
  },
};
