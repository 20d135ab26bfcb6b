// Decoding the server's quantized garments as the page does (src/wire.js): node --test.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { dequantizeBox, octDecode } from '../src/wire.js';

// The encoder of frames.proto (GarmentFrame.quantized_normals), written from its comment.
function octEncode([x, y, z]) {
  const l1 = Math.abs(x) + Math.abs(y) + Math.abs(z);
  let u = x / l1, v = y / l1;
  if (z < 0) [u, v] = [(1 - Math.abs(v)) * (u < 0 ? -1 : 1), (1 - Math.abs(u)) * (v < 0 ? -1 : 1)];
  return [Math.round(u * 127), Math.round(v * 127)];
}

test('octahedral normals decode within 1 degree', () => {
  let worst = 0;
  const uv = [], exact = [];
  for (let i = 0; i < 5000; i++) {
    // Deterministic spread over the sphere (a spiral).
    const z = 1 - (2 * (i + 0.5)) / 5000, r = Math.sqrt(1 - z * z), a = i * 2.399963;
    const n = [r * Math.cos(a), r * Math.sin(a), z];
    exact.push(n);
    uv.push(...octEncode(n));
  }
  const out = octDecode(new Int8Array(uv));
  for (let i = 0; i < exact.length; i++) {
    const d = exact[i][0] * out[3 * i] + exact[i][1] * out[3 * i + 1] + exact[i][2] * out[3 * i + 2];
    worst = Math.max(worst, (Math.acos(Math.min(1, d)) * 180) / Math.PI);
  }
  assert.ok(worst < 1, `worst ${worst}°`);
  assert.deepEqual([...octDecode(new Int8Array([0, 0, 127, 127]))].map((x) => Math.round(x * 1e6) / 1e6), [0, 0, 1, 0, 0, -1]);
});

test('box-quantized positions decode to min + extent · q / 65535', () => {
  const box = [-1, 0, 2, 1, 0.5, 2]; // z of zero extent
  const out = dequantizeBox(new Uint16Array([0, 0, 0, 65535, 65535, 65535, 32768, 13107, 7]), box);
  const want = [-1, 0, 2, 1, 0.5, 2, -1 + (2 * 32768) / 65535, (0.5 * 13107) / 65535, 2];
  for (let i = 0; i < want.length; i++) assert.ok(Math.abs(out[i] - want[i]) < 1e-6, `${i}: ${out[i]} vs ${want[i]}`);
});
