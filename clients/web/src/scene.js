// The 3D scene: segment capsules per character, skirt meshes, and the control overlays drawn
// as the dissertation's Figures 2.7–2.9 draw them (stress arrows at the joints, the controls
// acting, ZMP, MMP and the support polygon on the ground).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const UP = new THREE.Vector3(0, 1, 0);
// Capsule tessellation: ~80 triangles per segment, so 20 characters stay near 30k triangles
// (software rasterizers are triangle-bound; ?detail=high for smoother capsules).
const HIGH = new URLSearchParams(window.location.search).get('detail') === 'high';
const CAP_SEGMENTS = HIGH ? 4 : 2;
const RADIAL_SEGMENTS = HIGH ? 16 : 8;
// Segments each control moves (2.5.3): passive control and the arms act on the arms, the back
// control on abdomen and chest, the pelvis control on the pelvis.
const CONTROL_SEGMENTS = {
  passive: ['r_upper_arm', 'r_forearm', 'r_hand', 'l_upper_arm', 'l_forearm', 'l_hand'],
  arms: ['r_upper_arm', 'r_forearm', 'l_upper_arm', 'l_forearm'],
  back: ['abdomen', 'chest'],
  pelvis: ['pelvis'],
};
export const CONTROL_COLOURS = { passive: 0xffd000, arms: 0x3070ff, back: 0x3070ff, pelvis: 0x20c040 };

// Stress ratio → colour: green at 0, yellow at 0.5, red at 1 and over.
export function stressColour(ratio, out = new THREE.Color()) {
  const r = Math.max(0, Math.min(1, ratio));
  return out.setHSL((1 - r) * 0.33, 1, 0.5);
}

const HOLD_S = 0.6;

function hasStress(v) {
  if (!v) return false;
  for (let o = 4; o < v.length; o += 4) if (Math.hypot(v[o], v[o + 1], v[o + 2]) >= 1) return true;
  return false;
}

export class Scene {
  constructor(canvas) {
    // No MSAA and cheap materials: the page must stay smooth on software rasterizers
    // (headless Chromium's SwiftShader) as well as on GPUs; ?aa=1 turns antialiasing on.
    const params = new URLSearchParams(window.location.search);
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: params.get('aa') === '1' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1d2230);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 200);
    this.camera.position.set(3.5, 2.4, 4.5);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 0.9, 0);
    this.controls.update();
    this.scene.add(new THREE.HemisphereLight(0xdde8ff, 0x303030, 1.4));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(4, 8, 3);
    this.scene.add(sun);
    this.scene.add(new THREE.GridHelper(20, 40, 0x8090a0, 0x3a4250));
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(20, 20), new THREE.MeshBasicMaterial({ color: 0x2a303c }));
    ground.rotation.x = -Math.PI / 2;
    ground.position.y = -0.002;
    this.scene.add(ground);
    this.characters = new Map(); // id → Figure
    this.garments = new Map(); // "id/name" → Garment
    this.overlays = { stress: true, controls: true, balance: true, captions: true, ghost: false, cloth: true };
    this.models = {};
    this.bodies = new Map(); // model name → BodyBatch (one instanced mesh per segment)
    this.ghosts = new Map(); // model name → BodyBatch of the target motion (translucent)
    this.arrows = new ArrowBatch(this.scene);
    this.balance = new BalanceBatch(this.scene);
    this.raycaster = new THREE.Raycaster();
  }

  resize(width, height) {
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  figure(id, modelName, owned) {
    let f = this.characters.get(id);
    if (!f) {
      f = new Figure(id, modelName, this.models[modelName]);
      this.characters.set(id, f);
    }
    f.owned = owned;
    return f;
  }

  removeMissing(ids) {
    for (const id of this.characters.keys()) if (!ids.has(id)) this.characters.delete(id);
    for (const [key, g] of this.garments) {
      if (!ids.has(g.characterId)) {
        this.scene.remove(g.mesh);
        g.mesh.geometry.dispose();
        this.garments.delete(key);
      }
    }
  }

  garment(characterId, name) {
    const key = `${characterId}/${name}`;
    let g = this.garments.get(key);
    if (!g) {
      g = new Garment(characterId);
      this.garments.set(key, g);
      this.scene.add(g.mesh);
    }
    return g;
  }

  // Everything drawn from the figures' current poses and diagnostics (once per render).
  update(diagnostics) {
    const current = diagnostics;
    diagnostics = this.held(diagnostics);
    const byModel = new Map();
    for (const f of this.characters.values()) {
      if (!f.transforms) continue;
      if (!byModel.has(f.modelName)) byModel.set(f.modelName, []);
      byModel.get(f.modelName).push(f);
    }
    for (const [name, batch] of this.bodies) if (!byModel.has(name)) batch.draw([], diagnostics, this.overlays);
    for (const [name, figures] of byModel) {
      let batch = this.bodies.get(name);
      if (!batch) this.bodies.set(name, (batch = new BodyBatch(this.scene, this.models[name])));
      batch.draw(figures, diagnostics, this.overlays);
    }
    // The target (input) motion as a ghost: the same capsules, a little larger, translucent.
    for (const [name, batch] of this.ghosts) if (!this.overlays.ghost || !byModel.has(name)) batch.draw([], diagnostics, this.overlays);
    if (this.overlays.ghost) {
      for (const [name, figures] of byModel) {
        const withTarget = figures.filter((f) => f.target);
        let batch = this.ghosts.get(name);
        if (!batch) this.ghosts.set(name, (batch = new BodyBatch(this.scene, this.models[name], true)));
        batch.draw(withTarget, diagnostics, this.overlays);
      }
    }
    this.arrows.draw(this.overlays.stress ? [...this.characters.values()] : [], diagnostics);
    this.balance.draw(this.overlays.balance ? [...this.characters.values()] : [], current);
  }

  // Controls and stress often act for a few ticks only (a push, 0.2 s): what acted is kept on
  // screen for HOLD_S after it stopped, so a person (or a screenshot) sees it.
  held(diagnostics) {
    const now = performance.now() / 1000;
    const out = new Map();
    for (const [id, d] of diagnostics) {
      const f = this.characters.get(id);
      const active = d.passive || d.arms || d.back || d.pelvis || hasStress(d.stressVectors);
      if (f && active) f.held = { d, until: now + HOLD_S };
      // The relay's hold covers frames this page never got (flow control drops stale ones).
      else if (f && d.held) f.held = { d: { ...d.held, stressVectors: d.held.stressVectors }, until: now + HOLD_S };
      if (f && !active && f.held && now < f.held.until) {
        const h = f.held.d;
        out.set(id, { ...d, passive: h.passive, arms: h.arms, back: h.back, pelvis: h.pelvis, stressVectors: h.stressVectors });
      } else {
        out.set(id, d);
      }
    }
    return out;
  }

  // The segment under a canvas point: {figure, segment, point (world)} or null.
  pick(ndcX, ndcY) {
    this.raycaster.setFromCamera(new THREE.Vector2(ndcX, ndcY), this.camera);
    const meshes = [];
    for (const b of this.bodies.values()) {
      for (const m of b.meshes) {
        if (m.count === 0) continue;
        m.computeBoundingSphere();
        meshes.push(m);
      }
    }
    const hit = this.raycaster.intersectObjects(meshes, false)[0];
    if (!hit) return null;
    const figure = hit.object.userData.batch.slots[hit.instanceId];
    return figure ? { figure, segment: hit.object.userData.segment, point: hit.point.clone() } : null;
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}

// A character: its displayed pose (segment world transforms x y z qx qy qz qw) and colour.
export class Figure {
  constructor(id, modelName, model) {
    this.id = id;
    this.modelName = modelName;
    this.model = model;
    this.hue = (id * 0.137) % 1;
    this.owned = false;
    this.transforms = null;
    this.target = null; // the target motion's segment transforms (same layout), or null
  }

  place(transforms) {
    this.transforms = transforms;
  }

  placeTarget(transforms) {
    this.target = transforms;
  }

  matrix(segment, out = new THREE.Matrix4(), t = this.transforms) {
    const o = 7 * segment;
    return out.compose(
      _p.set(t[o], t[o + 1], t[o + 2]),
      _q.set(t[o + 3], t[o + 4], t[o + 5], t[o + 6]),
      _s,
    );
  }

  // World point → segment frame (for an impulse's point of application).
  toSegment(segment, worldPoint) {
    return worldPoint.clone().applyMatrix4(this.matrix(segment).invert());
  }

  // The middle of a segment's capsule, world.
  segmentWorld(segment) {
    const seg = this.model.segments[segment];
    const mid = new THREE.Vector3(...seg.p0).add(new THREE.Vector3(...seg.p1)).multiplyScalar(0.5);
    return mid.applyMatrix4(this.matrix(segment));
  }

  colour(out) {
    // Owned characters warm and saturated, spectated ones cool and grey.
    return this.owned ? out.setHSL(0.02 + this.hue * 0.12, 0.75, 0.55) : out.setHSL(0.55 + this.hue * 0.1, 0.15, 0.62);
  }
}

const _p = new THREE.Vector3(), _q = new THREE.Quaternion(), _s = new THREE.Vector3(1, 1, 1);
const _m = new THREE.Matrix4(), _c = new THREE.Color();

function grow(capacity, needed) {
  let c = capacity;
  while (c < needed) c *= 2;
  return c;
}

// One instanced mesh per segment of a model: a draw call per segment for every character.
// A ghost batch draws the figures' target motion instead: capsules GHOST_INFLATE larger (so the
// shell shows over the body where they coincide), translucent, not written to the depth buffer.
const GHOST_INFLATE = 0.015; // m
const GHOST_COLOUR = 0x00e5ff;
class BodyBatch {
  constructor(scene, model, ghost = false) {
    this.scene = scene;
    this.model = model;
    this.ghost = ghost;
    this.names = model.segments.map((s) => s.name);
    this.geometries = model.segments.map((seg) => {
      const p0 = new THREE.Vector3(...seg.p0), p1 = new THREE.Vector3(...seg.p1);
      const axis = p1.clone().sub(p0);
      const length = axis.length();
      const radius = seg.radius + (ghost ? GHOST_INFLATE : 0);
      const g = length > 1e-6
        ? new THREE.CapsuleGeometry(radius, length, CAP_SEGMENTS, RADIAL_SEGMENTS)
        : new THREE.SphereGeometry(radius, RADIAL_SEGMENTS, 2 * CAP_SEGMENTS);
      const place = new THREE.Matrix4().compose(
        p0.clone().add(p1).multiplyScalar(0.5),
        length > 1e-6 ? new THREE.Quaternion().setFromUnitVectors(UP, axis.normalize()) : new THREE.Quaternion(),
        new THREE.Vector3(1, 1, 1),
      );
      return g.applyMatrix4(place);
    });
    this.material = ghost
      ? new THREE.MeshLambertMaterial({ transparent: true, opacity: 0.35, depthWrite: false })
      : new THREE.MeshLambertMaterial();
    this.capacity = 0;
    this.meshes = [];
    this.slots = [];
  }

  ensure(n) {
    if (n <= this.capacity) return;
    for (const m of this.meshes) {
      this.scene.remove(m);
      m.dispose();
    }
    this.capacity = grow(Math.max(8, this.capacity), n);
    this.meshes = this.geometries.map((g, i) => {
      const m = new THREE.InstancedMesh(g, this.material, this.capacity);
      m.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      m.setColorAt(0, _c.set(0xffffff));
      m.frustumCulled = false;
      if (this.ghost) m.renderOrder = 1; // after the opaque bodies
      m.userData = { batch: this, segment: i };
      this.scene.add(m);
      return m;
    });
  }

  draw(figures, diagnostics, overlays) {
    this.ensure(figures.length);
    this.slots = figures;
    const base = new THREE.Color();
    figures.forEach((f, k) => {
      if (this.ghost) {
        this.meshes.forEach((m, i) => {
          m.setMatrixAt(k, f.matrix(i, _m, f.target));
          m.setColorAt(k, _c.set(GHOST_COLOUR));
        });
        return;
      }
      f.colour(base);
      const d = overlays.controls ? diagnostics.get(f.id) : null;
      const acting = {};
      if (d) for (const c of ['passive', 'arms', 'back', 'pelvis']) if (d[c]) for (const s of CONTROL_SEGMENTS[c]) acting[s] = c;
      this.meshes.forEach((m, i) => {
        m.setMatrixAt(k, f.matrix(i, _m));
        const c = acting[this.names[i]];
        m.setColorAt(k, c ? _c.set(CONTROL_COLOURS[c]) : base);
      });
    });
    for (const m of this.meshes) {
      m.count = figures.length;
      m.instanceMatrix.needsUpdate = true;
      if (m.instanceColor) m.instanceColor.needsUpdate = true;
    }
  }
}

// Stress arrows at the joints (Fig. 2.7): the direction of the joint's stress torque, length
// with its size, colour with the stress ratio; a shaft and a head, instanced.
class ArrowBatch {
  constructor(scene) {
    this.scene = scene;
    this.shaftGeometry = new THREE.CylinderGeometry(0.008, 0.008, 1, 6).translate(0, 0.5, 0);
    this.headGeometry = new THREE.ConeGeometry(0.022, 0.05, 8).translate(0, -0.025, 0);
    this.material = new THREE.MeshBasicMaterial();
    this.capacity = 0;
  }

  ensure(n) {
    if (n <= this.capacity) return;
    if (this.shaft) {
      this.scene.remove(this.shaft, this.head);
      this.shaft.dispose();
      this.head.dispose();
    }
    this.capacity = grow(Math.max(64, this.capacity), n);
    this.shaft = new THREE.InstancedMesh(this.shaftGeometry, this.material, this.capacity);
    this.head = new THREE.InstancedMesh(this.headGeometry, this.material, this.capacity);
    for (const m of [this.shaft, this.head]) {
      m.setColorAt(0, _c.set(0xffffff));
      m.frustumCulled = false;
      this.scene.add(m);
    }
  }

  draw(figures, diagnostics) {
    let n = 0;
    const items = [];
    for (const f of figures) {
      const d = diagnostics.get(f.id);
      const stress = d && d.stressVectors;
      if (!stress || !f.transforms) continue;
      for (let i = 1; i < f.model.segments.length; i++) {
        const o = 4 * i;
        const size = Math.hypot(stress[o], stress[o + 1], stress[o + 2]);
        if (size < 1) continue;
        items.push([f, i, size, stress[o] / size, stress[o + 1] / size, stress[o + 2] / size, stress[o + 3]]);
      }
    }
    this.ensure(Math.max(1, items.length));
    const dir = new THREE.Vector3(), pos = new THREE.Vector3(), q = new THREE.Quaternion();
    for (const [f, i, size, x, y, z, ratio] of items) {
      const t = f.transforms, o = 7 * i;
      pos.set(t[o], t[o + 1], t[o + 2]);
      dir.set(x, y, z);
      q.setFromUnitVectors(UP, dir);
      const length = Math.min(0.05 + size * 0.002, 0.45);
      this.shaft.setMatrixAt(n, _m.compose(pos, q, _p.set(1, length, 1)));
      this.head.setMatrixAt(n, _m.compose(pos.addScaledVector(dir, length + 0.05), q, _s));
      stressColour(ratio, _c);
      this.shaft.setColorAt(n, _c);
      this.head.setColorAt(n, _c);
      n++;
    }
    for (const m of [this.shaft, this.head]) {
      m.count = n;
      m.instanceMatrix.needsUpdate = true;
      if (m.instanceColor) m.instanceColor.needsUpdate = true;
    }
  }
}

// ZMP (magenta), MMP (cyan) and the centre of mass (white) as instanced dots; the support
// polygons (green while the ZMP is inside, red while the figure tips) and the centre of mass's
// plumb lines as one set of line segments.
class BalanceBatch {
  constructor(scene) {
    this.scene = scene;
    this.dotGeometry = new THREE.SphereGeometry(1, 10, 6);
    this.dotMaterial = new THREE.MeshBasicMaterial();
    this.capacity = 0;
    this.lineCapacity = 0;
  }

  ensure(dots, vertices) {
    if (dots > this.capacity) {
      if (this.dots) {
        this.scene.remove(this.dots);
        this.dots.dispose();
      }
      this.capacity = grow(Math.max(32, this.capacity), dots);
      this.dots = new THREE.InstancedMesh(this.dotGeometry, this.dotMaterial, this.capacity);
      this.dots.setColorAt(0, _c.set(0xffffff));
      this.dots.frustumCulled = false;
      this.scene.add(this.dots);
    }
    if (vertices > this.lineCapacity) {
      if (this.lines) {
        this.scene.remove(this.lines);
        this.lines.geometry.dispose();
      }
      this.lineCapacity = grow(Math.max(256, this.lineCapacity), vertices);
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * this.lineCapacity), 3).setUsage(THREE.DynamicDrawUsage));
      g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * this.lineCapacity), 3).setUsage(THREE.DynamicDrawUsage));
      this.lines = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: true }));
      this.lines.frustumCulled = false;
      this.scene.add(this.lines);
    }
  }

  draw(figures, diagnostics) {
    const ds = figures.map((f) => diagnostics.get(f.id)).filter((d) => d);
    const vertices = ds.reduce((n, d) => n + 2 * d.poly.length + 2, 0);
    this.ensure(Math.max(1, 3 * ds.length), Math.max(2, vertices));
    let n = 0, v = 0;
    const pos = this.lines.geometry.attributes.position, col = this.lines.geometry.attributes.color;
    const dot = (p, colour, r) => {
      if (!p) return;
      this.dots.setMatrixAt(n, _m.compose(_p.set(p[0], p[1] + 0.004, p[2]), _q.identity(), new THREE.Vector3(r, r, r)));
      this.dots.setColorAt(n++, _c.set(colour));
    };
    const line = (a, b, colour) => {
      _c.set(colour);
      pos.setXYZ(v, ...a);
      col.setXYZ(v++, _c.r, _c.g, _c.b);
      pos.setXYZ(v, ...b);
      col.setXYZ(v++, _c.r, _c.g, _c.b);
    };
    for (const d of ds) {
      dot(d.zmp, 0xff30ff, 0.03);
      dot(d.mmp, 0x30ffff, 0.022);
      dot(d.com, 0xffffff, 0.025);
      const colour = d.inside === false ? 0xff4040 : 0x40ff60;
      for (let i = 0; i < d.poly.length; i++) {
        const a = d.poly[i], b = d.poly[(i + 1) % d.poly.length];
        line([a[0], 0.003, a[1]], [b[0], 0.003, b[1]], colour);
      }
      if (d.com) line(d.com, [d.com[0], 0.003, d.com[2]], 0xb0b0b0);
    }
    this.dots.count = n;
    this.dots.instanceMatrix.needsUpdate = true;
    if (this.dots.instanceColor) this.dots.instanceColor.needsUpdate = true;
    pos.needsUpdate = true;
    col.needsUpdate = true;
    this.lines.geometry.setDrawRange(0, v);
  }
}

export class Garment {
  constructor(characterId) {
    this.characterId = characterId;
    this.geometry = new THREE.BufferGeometry();
    this.mesh = new THREE.Mesh(
      this.geometry,
      new THREE.MeshLambertMaterial({ color: 0xc03060, side: THREE.DoubleSide }),
    );
    this.mesh.frustumCulled = false;
    this.n = 0;
    this.topo = -1;
  }

  setTriangles(indices, topo) {
    this.geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(indices), 1));
    this.topo = topo;
  }

  setSurface(positions, normals) {
    const n = positions.length / 3;
    if (n !== this.n) {
      this.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(positions.length), 3));
      this.geometry.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(normals.length), 3));
      this.geometry.attributes.position.setUsage(THREE.DynamicDrawUsage);
      this.geometry.attributes.normal.setUsage(THREE.DynamicDrawUsage);
      this.n = n;
    }
    this.geometry.attributes.position.array.set(positions);
    this.geometry.attributes.normal.array.set(normals);
    this.geometry.attributes.position.needsUpdate = true;
    this.geometry.attributes.normal.needsUpdate = true;
    this.mesh.visible = this.geometry.index !== null && this.mesh.visible;
  }
}
