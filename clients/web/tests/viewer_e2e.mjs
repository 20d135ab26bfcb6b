// The viewer end to end in headless Chromium (driven by tests/python/test_viewer.py, which runs
// the real server and `kinedyn view`):  node tests/viewer_e2e.mjs URL SCREENSHOT.png
// Prints one JSON object with what it saw; the Python test asserts on it.
import { chromium } from 'playwright-core';

const [url, shot] = process.argv.slice(2);
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
const out = { steps: [] };
const step = (name, value) => { out.steps.push(name); out[name] = value; };

const browser = await chromium.launch({
  executablePath,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-quic',
    '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.kinedyn && window.kinedyn.state.hello, null, { timeout: 15000 });
  step('hello', await page.evaluate(() => window.kinedyn.state.hello));

  // Spawn from the panel, as a person would: the character becomes ours and gets a menu.
  await page.fill('#spawn-x', '0');
  await page.fill('#spawn-z', '0');
  if (process.env.SKIRT !== '1') await page.uncheck('#spawn-skirt');
  await page.click('#spawn');
  await page.waitForSelector('.owned-row', { timeout: 15000 });
  const id = Number(await page.getAttribute('.owned-row', 'data-character'));
  step('character', id);
  await page.waitForFunction((i) => window.kinedyn.scene.characters.has(i), id, { timeout: 15000 });
  // Follow it so it is in the middle of the view, then let the camera settle.
  await page.selectOption('#follow', String(id));
  await page.waitForTimeout(600);

  // Pixels: where the projection puts the pelvis, the canvas is not the background.
  const pixels = () => page.evaluate((i) => {
    const k = window.kinedyn;
    const c = document.getElementById('view');
    const g = document.createElement('canvas');
    g.width = c.width; g.height = c.height;
    const ctx = g.getContext('2d');
    k.scene.render(); // the drawing buffer is valid until this task ends
    ctx.drawImage(c, 0, 0);
    const data = ctx.getImageData(0, 0, g.width, g.height).data;
    const scale = c.width / c.getBoundingClientRect().width;
    const at = (p) => { const x = Math.round(p.x * scale), y = Math.round(p.y * scale); const o = 4 * (y * g.width + x); return [data[o], data[o + 1], data[o + 2]]; };
    const distinct = new Set();
    for (let o = 0; o < data.length; o += 4 * 97) distinct.add((data[o] >> 4) << 8 | (data[o + 1] >> 4) << 4 | (data[o + 2] >> 4));
    // A coarse fingerprint of the region around the character (for "did it move").
    const p = k.project(i, 'pelvis');
    const region = [];
    for (let y = -120; y <= 120; y += 4) for (let x = -120; x <= 120; x += 4) {
      const o = 4 * (Math.round((p.y + y) * scale) * g.width + Math.round((p.x + x) * scale));
      region.push(data[o] + data[o + 1] + data[o + 2]);
    }
    return { pelvis: at(p), chest: at(k.project(i, 'chest')), background: at({ x: 5, y: 715 }), distinct: distinct.size, region, projected: p };
  }, id);
  const before = await pixels();
  step('pixels', { pelvis: before.pelvis, chest: before.chest, background: before.background, distinct: before.distinct, projected: before.projected });
  if (shot) await page.screenshot({ path: shot });

  // A drag from the chest: an impulse the server acknowledges with an event in the stream.
  const chest = await page.evaluate((i) => window.kinedyn.project(i, 'chest'), id);
  await page.mouse.move(chest.x, chest.y);
  await page.mouse.down();
  await page.mouse.move(chest.x + 40, chest.y, { steps: 4 });
  await page.mouse.move(chest.x + 120, chest.y - 10, { steps: 4 });
  await page.mouse.up();
  const impulseSeen = (i) => window.kinedyn.state.events.some((e) => e.kind === 'IMPULSE_RECEIVED' && e.character === i);
  try {
    await page.waitForFunction(impulseSeen, id, { timeout: 15000 });
  } catch (err) {
    const seen = await page.evaluate(() => ({ replies: window.kinedyn.state.replies, events: window.kinedyn.state.events.slice(-10) }));
    console.error(JSON.stringify({ chest, ...seen, errors }));
    throw err;
  }
  step('push', await page.evaluate((i) => ({
    reply: window.kinedyn.state.replies.find((r) => r.op === 'push'),
    event: window.kinedyn.state.events.find((e) => e.kind === 'IMPULSE_RECEIVED' && e.character === i),
    listed: document.querySelectorAll(`#events li[data-kind=IMPULSE_RECEIVED][data-character="${i}"]`).length,
  }), id));
  await page.waitForTimeout(1000);
  const after = await pixels();
  let changed = 0;
  for (let k = 0; k < before.region.length; k++) if (Math.abs(before.region[k] - after.region[k]) > 30) changed++;
  step('moved', { changed, of: before.region.length });

  // The action menu: a request and the answer shown in the row (accepted or the reason).
  const row = `.owned-row[data-character="${id}"]`;
  await page.selectOption(`${row} select.action`, process.env.ACTION || 'punch');
  await page.selectOption(`${row} select.transition`, 'BLEND');
  await page.selectOption(`${row} select.timing`, 'IMMEDIATE');
  await page.click(`${row} button.request`);
  await page.waitForFunction((r) => /accepted|rejected|: /.test(document.querySelector(`${r} .reply`).textContent), row, { timeout: 15000 });
  step('act', {
    text: await page.textContent(`${row} .reply`),
    reply: await page.evaluate(() => window.kinedyn.state.replies.find((r) => r.op === 'act')),
  });
  // More requests after the current action than the synthesizer queues (3.4): the row shows
  // the rejection with its reason (from the reply, or from the ACTION_REJECTED event).
  await page.selectOption(`${row} select.timing`, 'AFTER_CURRENT');
  // Six clicks in one go (a slow page must not let the queue drain between them).
  await page.evaluate((r) => { const b = document.querySelector(`${r} button.request`); for (let k = 0; k < 6; k++) b.click(); }, row);
  try {
    await page.waitForFunction((r) => /^rejected: ./.test(document.querySelector(`${r} .reply`).textContent), row, { timeout: 15000 });
  } catch (err) {
    console.error(JSON.stringify({ text: await page.textContent(`${row} .reply`), replies: await page.evaluate(() => window.kinedyn.state.replies.filter((r) => r.op === 'act')),
      events: await page.evaluate(() => window.kinedyn.state.events.filter((e) => e.kind.startsWith('ACTION'))) }));
    throw err;
  }
  step('rejected', {
    text: await page.textContent(`${row} .reply`),
    replies: await page.evaluate(() => window.kinedyn.state.replies.filter((r) => r.op === 'act').map((r) => [r.accepted, r.reason])),
  });
  // The target (input) motion ghost: the overlay toggle, then the same frame rendered with and
  // without the ghost's meshes; the pixels that differ are the ghost's.
  await page.check('#overlay-ghost');
  await page.waitForTimeout(400);
  step('ghost', await page.evaluate((i) => {
    const k = window.kinedyn;
    const c = document.getElementById('view');
    const grab = () => {
      k.scene.render();
      const g = document.createElement('canvas');
      g.width = c.width; g.height = c.height;
      const ctx = g.getContext('2d');
      ctx.drawImage(c, 0, 0);
      return ctx.getImageData(0, 0, g.width, g.height).data;
    };
    const meshes = [...k.scene.ghosts.values()].flatMap((b) => b.meshes);
    const drawn = meshes.reduce((n, m) => n + m.count, 0);
    const on = grab();
    for (const m of meshes) m.visible = false;
    const off = grab();
    for (const m of meshes) m.visible = true;
    let changed = 0;
    for (let o = 0; o < on.length; o += 4) {
      if (Math.abs(on[o] - off[o]) + Math.abs(on[o + 1] - off[o + 1]) + Math.abs(on[o + 2] - off[o + 2]) > 24) changed++;
    }
    const fig = k.scene.characters.get(i);
    return { instances: drawn, changed, has_target: !!(fig && fig.target), overlay: k.scene.overlays.ghost };
  }, id));
  await page.uncheck('#overlay-ghost');
  await page.waitForTimeout(600);
  step('page', await page.evaluate(() => {
    const s = window.kinedyn.state;
    const mean = (a) => a.reduce((x, y) => x + y, 0) / Math.max(1, a.length);
    return { frames: s.frames, rendered: s.rendered, fps: s.fps, arrival_ms: mean(s.arrivalMs), display_ms: mean(s.displayMs),
      starved: window.kinedyn.buffer.starved, events: s.events.map((e) => e.kind), stats: s.stats,
      captions: [...document.querySelectorAll('#captions div')].map((d) => d.textContent) };
  }));
  step('errors', errors);
  await page.close();
} finally {
  await browser.close();
}
console.log(JSON.stringify(out));
