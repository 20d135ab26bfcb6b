// The 3D scene: segment capsules per character, skirt meshes, and the control overlays drawn
// as the dissertation's Figures 2.7–2.9 draw them (stress arrows at the joints, the controls
// acting, ZMP, MMP and the support polygon on the ground).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const UP = new THREE.Vector3(0, 1, 0);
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

export class Scene {
  constructor(canvas) {
    // No MSAA and an unlit ground: the page must stay smooth on software rasterizers
    // (headless Chromium's SwiftShader) as well as on GPUs.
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
    const grid = new THREE.GridHelper(20, 40, 0x8090a0, 0x3a4250);
    this.scene.add(grid);
    const ground = new THREE.Mesh(
      new THREE.PlaneGeometry(20, 20),
      new THREE.MeshBasicMaterial({ color: 0x2a303c }),
    );
    ground.rotation.x = -Math.PI / 2;
    ground.position.y = -0.002;
    this.scene.add(ground);
    this.characters = new Map(); // id → Figure
    this.garments = new Map(); // "id/name" → Garment
    this.overlays = { stress: true, controls: true, balance: true, captions: true };
    this.models = {};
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
      f = new Figure(id, this.models[modelName], owned);
      this.characters.set(id, f);
      this.scene.add(f.group);
    }
    f.setOwned(owned);
    return f;
  }

  removeMissing(ids) {
    for (const [id, f] of this.characters) {
      if (!ids.has(id)) {
        this.scene.remove(f.group);
        f.dispose();
        this.characters.delete(id);
      }
    }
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

  // The segment under a canvas point: {figure, segment, point (world)} or null.
  pick(ndcX, ndcY) {
    this.raycaster.setFromCamera(new THREE.Vector2(ndcX, ndcY), this.camera);
    const meshes = [];
    for (const f of this.characters.values()) meshes.push(...f.meshes);
    const hit = this.raycaster.intersectObjects(meshes, false)[0];
    if (!hit) return null;
    return { figure: hit.object.userData.figure, segment: hit.object.userData.segment, point: hit.point.clone() };
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}

export class Figure {
  constructor(id, model, owned) {
    this.id = id;
    this.model = model;
    this.group = new THREE.Group();
    this.segments = []; // Object3D per segment, placed from the stream
    this.meshes = [];
    this.hue = (id * 0.137) % 1;
    this.material = new THREE.MeshLambertMaterial();
    this.controlMaterials = {};
    for (const [name, colour] of Object.entries(CONTROL_COLOURS)) {
      this.controlMaterials[name] = new THREE.MeshLambertMaterial({
        color: colour,
        emissive: colour,
        emissiveIntensity: 0.35,
      });
    }
    model.segments.forEach((seg, i) => {
      const node = new THREE.Object3D();
      const p0 = new THREE.Vector3(...seg.p0), p1 = new THREE.Vector3(...seg.p1);
      const axis = p1.clone().sub(p0);
      const length = axis.length();
      const geometry = length > 1e-6
        ? new THREE.CapsuleGeometry(seg.radius, length, 4, 12)
        : new THREE.SphereGeometry(seg.radius, 12, 8);
      const mesh = new THREE.Mesh(geometry, this.material);
      mesh.position.copy(p0).add(p1).multiplyScalar(0.5);
      if (length > 1e-6) mesh.quaternion.setFromUnitVectors(UP, axis.normalize());
      mesh.userData = { figure: this, segment: i };
      node.add(mesh);
      this.group.add(node);
      this.segments.push(node);
      this.meshes.push(mesh);
    });
    this.arrows = model.segments.map(() => {
      const a = new THREE.ArrowHelper(UP, new THREE.Vector3(), 0.2, 0xff0000, 0.06, 0.035);
      a.visible = false;
      this.group.add(a);
      return a;
    });
    this.balance = new BalanceOverlay();
    this.group.add(this.balance.group);
    this.transforms = null; // Float32Array S × 7 of the displayed pose
    this.setOwned(owned);
  }

  setOwned(owned) {
    if (this.owned === owned) return;
    this.owned = owned;
    // Owned characters warm and saturated, spectated ones cool and grey.
    if (owned) this.material.color.setHSL(0.02 + this.hue * 0.12, 0.75, 0.55);
    else this.material.color.setHSL(0.55 + this.hue * 0.1, 0.15, 0.62);
  }

  place(transforms) {
    this.transforms = transforms;
    for (let i = 0; i < this.segments.length; i++) {
      const node = this.segments[i], o = 7 * i;
      node.position.set(transforms[o], transforms[o + 1], transforms[o + 2]);
      node.quaternion.set(transforms[o + 3], transforms[o + 4], transforms[o + 5], transforms[o + 6]);
    }
  }

  // World point → segment frame (for an impulse's point of application).
  toSegment(segment, worldPoint) {
    const node = this.segments[segment];
    node.updateMatrixWorld(true);
    return node.worldToLocal(worldPoint.clone());
  }

  segmentWorld(segment) {
    const node = this.segments[segment];
    node.updateMatrixWorld(true);
    const mesh = this.meshes[segment];
    return mesh.getWorldPosition(new THREE.Vector3());
  }

  showDiagnostics(diag, stress, overlays) {
    const names = this.model.segments.map((s) => s.name);
    // Controls acting: the segments they move take the control's colour.
    const acting = {};
    if (diag && overlays.controls) {
      for (const c of ['passive', 'arms', 'back', 'pelvis']) {
        if (diag[c]) for (const s of CONTROL_SEGMENTS[c]) acting[s] = c;
      }
    }
    this.meshes.forEach((m, i) => {
      const c = acting[names[i]];
      m.material = c ? this.controlMaterials[c] : this.material;
    });
    // Stress arrows at the joints: direction of the stress torque, length with its size,
    // colour with the stress ratio.
    const colour = new THREE.Color();
    this.arrows.forEach((a, i) => {
      if (!stress || !overlays.stress || i === 0) {
        a.visible = false;
        return;
      }
      const o = 4 * i;
      const v = new THREE.Vector3(stress[o], stress[o + 1], stress[o + 2]);
      const size = v.length();
      if (size < 1 || !this.transforms) {
        a.visible = false;
        return;
      }
      a.visible = true;
      a.position.set(this.transforms[7 * i], this.transforms[7 * i + 1], this.transforms[7 * i + 2]);
      a.setDirection(v.divideScalar(size));
      a.setLength(Math.min(0.05 + size * 0.002, 0.45), 0.05, 0.03);
      a.setColor(stressColour(stress[o + 3], colour));
    });
    this.balance.show(diag, overlays.balance);
  }

  dispose() {
    for (const m of this.meshes) m.geometry.dispose();
    this.material.dispose();
  }
}

class BalanceOverlay {
  constructor() {
    this.group = new THREE.Group();
    const dot = (colour, r) => {
      const m = new THREE.Mesh(new THREE.SphereGeometry(r, 12, 8), new THREE.MeshBasicMaterial({ color: colour }));
      m.visible = false;
      this.group.add(m);
      return m;
    };
    this.zmp = dot(0xff30ff, 0.03);
    this.mmp = dot(0x30ffff, 0.022);
    this.com = dot(0xffffff, 0.025);
    this.polygonGeometry = new THREE.BufferGeometry();
    this.polygonGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * 32), 3));
    this.polygonMaterial = new THREE.LineBasicMaterial({ color: 0x40ff60 });
    this.polygon = new THREE.LineLoop(this.polygonGeometry, this.polygonMaterial);
    this.polygon.frustumCulled = false;
    this.group.add(this.polygon);
    const comLine = new THREE.BufferGeometry();
    comLine.setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3));
    this.comLine = new THREE.Line(comLine, new THREE.LineDashedMaterial({ color: 0xffffff, dashSize: 0.04, gapSize: 0.03 }));
    this.comLine.frustumCulled = false;
    this.group.add(this.comLine);
  }

  show(diag, on) {
    const visible = !!(diag && on);
    this.group.visible = visible;
    if (!visible) return;
    const put = (m, p) => {
      m.visible = !!p;
      if (p) m.position.set(p[0], p[1] + 0.004, p[2]);
    };
    put(this.zmp, diag.zmp);
    put(this.mmp, diag.mmp);
    put(this.com, diag.com);
    const c = diag.com;
    const cl = this.comLine.geometry.attributes.position;
    cl.setXYZ(0, c[0], c[1], c[2]);
    cl.setXYZ(1, c[0], 0.003, c[2]);
    cl.needsUpdate = true;
    this.comLine.computeLineDistances();
    const poly = diag.poly.slice(0, 32);
    const attr = this.polygonGeometry.attributes.position;
    poly.forEach(([x, z], i) => attr.setXYZ(i, x, 0.003, z));
    attr.needsUpdate = true;
    this.polygonGeometry.setDrawRange(0, poly.length);
    this.polygon.visible = poly.length > 1;
    // Green while the ZMP is inside the support polygon, red while the figure tips.
    this.polygonMaterial.color.set(diag.inside === false ? 0xff4040 : 0x40ff60);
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
    this.mesh.visible = this.geometry.index !== null;
  }
}
