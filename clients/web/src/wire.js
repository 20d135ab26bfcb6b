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
  for (const c of header.chars) c.segments = null; // filled by the caller, which knows S
  header.f32 = f32;
  header.u32 = (offset, count) => new Uint32Array(buffer, base + offset, count);
  return header;
}
