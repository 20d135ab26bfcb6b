// Measures the page in headless Chromium: frames shown per second, relay → page and relay →
// screen latency, late renders.  node tests/measure.mjs URL SECONDS [SCREENSHOT.png]
// (tools/viewer_measure.py runs it against a world of characters in skirts.)
import { chromium } from 'playwright-core';

const [url, seconds = '10', shot] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-quic',
    '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  await page.goto(process.env.WINDOW ? `${url}?window=${process.env.WINDOW}` : url);
  await page.waitForFunction(() => window.kinedyn && window.kinedyn.state.frames > 10, null, { timeout: 20000 });
  if (process.env.CAMERA) {
    // e.g. CAMERA=6,5,9 to see a whole grid of characters
    await page.evaluate((p) => {
      const s = window.kinedyn.scene;
      s.camera.position.set(...p);
      s.controls.target.set(0, 0.7, 0);
      s.controls.update();
    }, process.env.CAMERA.split(',').map(Number));
  }
  if (process.env.GHOST === '1') await page.check('#overlay-ghost');
  if (process.env.NO_CLOTH === '1') await page.uncheck('#overlay-cloth');
  await page.waitForTimeout(1000);
  const start = await page.evaluate(() => ({ relayed: window.kinedyn.state.stats ? window.kinedyn.state.stats.relay.frames_relayed : 0,
    r: window.kinedyn.state.rendered, f: window.kinedyn.state.frames,
    s: window.kinedyn.buffer.starved, t: performance.now(), b: window.kinedyn.state.bytes }));
  await page.waitForTimeout(Number(seconds) * 1000);
  const end = await page.evaluate(() => {
    const s = window.kinedyn.state;
    const sorted = (a) => [...a].sort((x, y) => x - y);
    const q = (a, p) => { const v = sorted(a); return v[Math.min(v.length - 1, Math.floor(p * v.length))]; };
    return { relayed: s.stats ? s.stats.relay.frames_relayed : 0, lost: s.stats ? s.stats.relay.frames_lost_upstream : 0,
      render_ms: q(s.renderMs, 0.5), handle_ms: q(s.handleMs, 0.5),
      r: s.rendered, f: s.frames, s: window.kinedyn.buffer.starved, t: performance.now(), b: s.bytes,
      arrival_p50: q(s.arrivalMs, 0.5), arrival_p99: q(s.arrivalMs, 0.99),
      display_p50: q(s.displayMs, 0.5), display_p99: q(s.displayMs, 0.99),
      server_p50: q(s.serverMs, 0.5), server_p99: q(s.serverMs, 0.99),
      characters: window.kinedyn.scene.characters.size, garments: window.kinedyn.scene.garments.size,
      triangles: [...window.kinedyn.scene.garments.values()].reduce((n, g) => n + (g.geometry.index ? g.geometry.index.count / 3 : 0), 0) };
  });
  const dt = (end.t - start.t) / 1000;
  if (shot && process.env.SHOT_PUSH) {
    // A character of the viewer's own (warm colours) pushed in the chest: stress arrows, arm
    // control and a tipping support polygon for the picture.
    // In front of the grid of tools/viewer_measure.py (SHOT_AT=x,y,z elsewhere).
    const at = (process.env.SHOT_AT || '0.8,0,3.2').split(',').map(Number);
    const r = await page.evaluate((p) => window.kinedyn.send({ op: 'spawn', position: p, garment: 'skirt' }), at);
    await page.waitForTimeout(2500);
    if (process.env.SHOT_ACTION) {
      // An action under way, so that the ghost (the target motion) leads the pushed figure.
      await page.evaluate((a) => window.kinedyn.send({ op: 'act', character: a.id, action: a.action, transition: 'BLEND', timing: 'IMMEDIATE' }),
        { id: r.character, action: process.env.SHOT_ACTION });
      await page.waitForTimeout(Number(process.env.SHOT_ACTION_MS || 500));
    }
    const impulse = (process.env.SHOT_IMPULSE || '0,0,-40').split(',').map(Number);
    const push = await page.evaluate((a) => window.kinedyn.send({ op: 'push', character: a.id, segment: 'chest', impulse: a.impulse, point: [0, 0.1, 0.1] }),
      { id: r.character, impulse });
    if (!r.ok || !push.ok) throw new Error(`spawn ${JSON.stringify(r)}, push ${JSON.stringify(push)}`);
    try {
      await page.waitForFunction((id) => window.kinedyn.state.events.some((e) => e.kind === 'IMPULSE_RECEIVED' && e.character === id), r.character);
    } catch (err) {
      console.error(JSON.stringify({ r, push, events: await page.evaluate(() => window.kinedyn.state.events.slice(-20)), frames: await page.evaluate(() => window.kinedyn.state.frames) }));
      throw err;
    }
    // The frames lag the events (which come as text first): wait until the screen shows the
    // push's tick plus SHOT_PUSH ms of simulation.
    const tick = push.tick + Math.round((Number(process.env.SHOT_PUSH) / 1000) * 30);
    await page.waitForFunction((t) => (window.kinedyn.state.shownTick || 0) >= t, tick, { timeout: 30000 });
  }
  if (shot) await page.screenshot({ path: shot });
  console.log(JSON.stringify({
    seconds: dt, fps: (end.r - start.r) / dt, frames_per_s: (end.f - start.f) / dt,
    relayed_per_s: (end.relayed - start.relayed) / dt, lost_upstream: end.lost,
    render_ms_p50: end.render_ms, frame_handling_ms_p50: end.handle_ms,
    late_renders: end.s - start.s, kib_per_s: (end.b - start.b) / 1024 / dt,
    arrival_ms: { p50: end.arrival_p50, p99: end.arrival_p99 }, display_ms: { p50: end.display_p50, p99: end.display_p99 },
    server_to_screen_ms: { p50: end.server_p50, p99: end.server_p99 },
    characters: end.characters, garments: end.garments, garment_triangles: end.triangles,
  }));
} finally {
  await browser.close();
}
