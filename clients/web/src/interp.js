// Snapshot interpolation: frames are kept with their simulation time and drawn a small fixed
// delay behind the newest one, blended between the two that bracket the render time, so a frame
// that arrives late never makes the figure stutter (it holds the last pose at worst).

export const DELAY_S = 0.1; // three ticks at 30 Hz

export class SnapshotBuffer {
  constructor() {
    this.frames = []; // ascending by time
    this.offsets = []; // recent (sim time - arrival time), s
    this.offset = null;
    this.starved = 0; // renders past the newest frame
  }

  push(frame, arrivalS) {
    const last = this.frames[this.frames.length - 1];
    if (last && frame.time <= last.time) return; // a repeat or out of order: ignore
    this.frames.push(frame);
    // The clock offset: the largest (time - arrival) seen lately is the least delayed frame.
    this.offsets.push(frame.time - arrivalS);
    if (this.offsets.length > 60) this.offsets.shift();
    this.offset = Math.max(...this.offsets);
    while (this.frames.length > 2 && this.frames[1].time < frame.time - 2.0) this.frames.shift();
  }

  // The two frames around the render time and the blend factor: {a, b, alpha}, or null.
  sample(nowS) {
    const n = this.frames.length;
    if (n === 0) return null;
    const t = nowS + this.offset - DELAY_S;
    if (t >= this.frames[n - 1].time) {
      if (n > 1 && t > this.frames[n - 1].time + 1e-3) this.starved++;
      return { a: this.frames[n - 1], b: this.frames[n - 1], alpha: 0, t };
    }
    if (t <= this.frames[0].time) return { a: this.frames[0], b: this.frames[0], alpha: 0, t };
    let i = n - 2;
    while (i > 0 && this.frames[i].time > t) i--;
    const a = this.frames[i], b = this.frames[i + 1];
    return { a, b, alpha: (t - a.time) / (b.time - a.time), t };
  }
}

// Segment transforms x y z qx qy qz qw: positions lerped, quaternions slerped (nlerp on the
// short arc is enough between frames 1/30 s apart).
export function blendSegments(a, b, alpha, out) {
  for (let s = 0; s < out.length; s += 7) {
    for (let k = 0; k < 3; k++) out[s + k] = a[s + k] + (b[s + k] - a[s + k]) * alpha;
    let dot = 0;
    for (let k = 3; k < 7; k++) dot += a[s + k] * b[s + k];
    const sign = dot < 0 ? -1 : 1;
    let len = 0;
    for (let k = 3; k < 7; k++) {
      const v = a[s + k] + (sign * b[s + k] - a[s + k]) * alpha;
      out[s + k] = v;
      len += v * v;
    }
    len = Math.sqrt(len) || 1;
    for (let k = 3; k < 7; k++) out[s + k] /= len;
  }
  return out;
}

export function lerpArray(a, b, alpha, out) {
  if (a.length !== b.length) {
    out.set(b);
    return out;
  }
  for (let i = 0; i < out.length; i++) out[i] = a[i] + (b[i] - a[i]) * alpha;
  return out;
}
