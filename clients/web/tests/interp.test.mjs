// Snapshot interpolation (src/interp.js) with node's test runner: node --test tests/
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SnapshotBuffer, blendSegments, DELAY_S } from '../src/interp.js';

const frame = (tick) => ({ time: tick / 30, tick });

test('renders a fixed delay behind the newest frame, between the two around it', () => {
  const b = new SnapshotBuffer();
  for (let k = 1; k <= 10; k++) b.push(frame(k), 100 + k / 30); // on time: offset = -100 s
  const s = b.sample(100 + 10 / 30 + 0.01);
  assert.ok(Math.abs(s.t - (10 / 30 + 0.01 - DELAY_S)) < 1e-9);
  assert.equal(s.a.tick, 7);
  assert.equal(s.b.tick, 8);
  assert.ok(s.alpha >= 0 && s.alpha < 1);
});

test('a late frame neither moves the clock back nor makes the render time jump', () => {
  const b = new SnapshotBuffer();
  for (let k = 1; k <= 10; k++) b.push(frame(k), 100 + k / 30);
  b.push(frame(11), 100 + 11 / 30 + 0.08); // 80 ms late
  const times = [];
  for (let i = 0; i < 20; i++) times.push(b.sample(100 + 10 / 30 + i / 120).t);
  for (let i = 1; i < times.length; i++) assert.ok(Math.abs(times[i] - times[i - 1] - 1 / 120) < 1e-9);
});

test('when frames stop, the last pose holds and the late renders are counted', () => {
  const b = new SnapshotBuffer();
  for (let k = 1; k <= 5; k++) b.push(frame(k), 100 + k / 30);
  const s = b.sample(101);
  assert.equal(s.a.tick, 5);
  assert.equal(s.b.tick, 5);
  assert.equal(s.alpha, 0);
  assert.equal(b.starved, 1);
});

test('repeated or out-of-order frames are ignored', () => {
  const b = new SnapshotBuffer();
  b.push(frame(3), 1);
  b.push(frame(2), 1.01);
  b.push(frame(3), 1.02);
  assert.equal(b.frames.length, 1);
});

test('segment blends: positions lerped, rotations along the short arc and unit length', () => {
  const a = new Float32Array([0, 0, 0, 0, 0, 0, 1]);
  const half = Math.SQRT1_2;
  const b = new Float32Array([2, 0, 0, 0, -half, 0, -half]); // 90° about y, given with w < 0
  const out = blendSegments(a, b, 0.5, new Float32Array(7));
  assert.ok(Math.abs(out[0] - 1) < 1e-6);
  assert.ok(Math.abs(Math.hypot(out[3], out[4], out[5], out[6]) - 1) < 1e-6);
  assert.ok(out[6] > 0.9 && out[4] > 0.35); // 45° about +y, not the long way round
});
