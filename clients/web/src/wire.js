// Decoding the relay's messages (clients/python/kinedyn/viewer/wire.py describes the layout):
// a binary message is a uint32 header length, a JSON header padded to 4 bytes, then a blob of
// little-endian float32 / uint32 arrays the header points into by byte offset.

const decoder = new TextDecoder();

export function decodeFrame(buffer) {
  const view = new DataView(buffer);
  const h = view.getUint32(0, true);
  const header = JSON.parse(decoder.decode(new Uint8Array(buffer, 4, h)));
  const base = 4 + h;
  const f32 = (offset, count) => new Float32Array(buffer, base + offset, count);
  for (const c of header.chars || []) c.segments = null; // filled by the caller, which knows S
  header.f32 = f32;
  header.base = base;
  header.u32 = (offset, count) => new Uint32Array(buffer, base + offset, count);
  return header;
}

// A garment's vertices as float32 arrays, from the full floats ("pos", "nrm") or the server's
// quantized encoding (frames.proto, GarmentFrame, CLOTH_ENCODING_QUANTIZED): "qpos" n × 3
// uint16 steps in "box" [min x, y, z, max x, y, z], "qnrm" n × 2 int8 octahedral normals.
export function garmentVertices(buffer, base, g) {
  if (g.qpos === undefined) {
    return {
      positions: new Float32Array(buffer, base + g.pos, 3 * g.n).slice(),
      normals: new Float32Array(buffer, base + g.nrm, 3 * g.n).slice(),
    };
  }
  return {
    positions: dequantizeBox(new Uint16Array(buffer, base + g.qpos, 3 * g.n), g.box),
    normals: octDecode(new Int8Array(buffer, base + g.qnrm, 2 * g.n)),
  };
}

// uint16 x, y, z per vertex → metres: p = min + (max − min) · q / 65535.
export function dequantizeBox(q, box, out = new Float32Array(q.length)) {
  const s = [0, 1, 2].map((k) => (box[k + 3] - box[k]) / 65535);
  for (let i = 0; i < q.length; i += 3) {
    out[i] = box[0] + q[i] * s[0];
    out[i + 1] = box[1] + q[i + 1] * s[1];
    out[i + 2] = box[2] + q[i + 2] * s[2];
  }
  return out;
}

// int8 (u, v) octahedral pairs → unit normals (x, y, z).
export function octDecode(uv, out = new Float32Array((uv.length / 2) * 3)) {
  for (let i = 0, o = 0; i < uv.length; i += 2, o += 3) {
    let u = uv[i] / 127, v = uv[i + 1] / 127;
    const z = 1 - Math.abs(u) - Math.abs(v);
    if (z < 0) {
      const fu = (1 - Math.abs(v)) * (u < 0 ? -1 : 1);
      const fv = (1 - Math.abs(u)) * (v < 0 ? -1 : 1);
      u = fu;
      v = fv;
    }
    const len = Math.hypot(u, v, z) || 1;
    out[o] = u / len;
    out[o + 1] = v / len;
    out[o + 2] = z / len;
  }
  return out;
}
