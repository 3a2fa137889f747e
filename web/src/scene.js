// The scene view: one robot's latest scene cloud in 3-D (three.js), its
// tracked objects as oriented boxes with labels, selection by click, and
// planned grasps drawn as grippers.
//
// Point buffers are allocated once for the server's display limit (60,000
// points, docs/api.md "GET /v1/robots/{robot}/scene") and refilled in place
// for each frame, so a new frame costs a copy and one buffer upload, never
// an allocation of GPU memory. Every update is timed (fetch, decode,
// geometry, render) into `stats` (docs/web.md "Update cost").
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DObject, CSS2DRenderer } from 'three/addons/renderers/CSS2DRenderer.js';
import { decodeFloats } from './api.js';

const MAX_POINTS = 60000;

// A compact "turbo"-like ramp for depth shading: t in 0..1 -> r, g, b 0..1.
function ramp(t, out, i) {
  const r = Math.min(1, Math.max(0, 1.5 - Math.abs(4 * t - 3)));
  const g = Math.min(1, Math.max(0, 1.5 - Math.abs(4 * t - 2)));
  const b = Math.min(1, Math.max(0, 1.5 - Math.abs(4 * t - 1)));
  out[i] = r;
  out[i + 1] = g;
  out[i + 2] = b;
}

// "Unknown" answers name the nearest category after a question mark.
function categoryText(o) {
  if (o.category == null) return 'unknown';
  const nearest = o.known === false && o.nearest ? ` (${o.nearest}?)` : '';
  return `${o.category}${nearest}`;
}

function labelText(o) {
  const cat = o.category == null ? 'unknown'
    : `${categoryText(o)} ${o.confidence == null ? '' : o.confidence.toFixed(2)}`;
  const aff = o.affordance == null ? '' : ` · ${o.affordance}`;
  return `#${o.track_id} ${cat}${aff}`;
}

// A parallel-jaw gripper in its own frame G: palm at the origin, fingers
// along +z (the approach axis, docs/api.md "Poses"), jaws opening along y.
function makeGripper(color, opacity) {
  const g = new THREE.Group();
  const mat = new THREE.MeshBasicMaterial({ color, transparent: opacity < 1, opacity });
  const part = (sx, sy, sz, x, y, z) => {
    const m = new THREE.Mesh(new THREE.BoxGeometry(sx, sy, sz), mat);
    m.position.set(x, y, z);
    g.add(m);
  };
  part(0.012, 0.09, 0.012, 0, 0, 0);           // palm
  part(0.012, 0.008, 0.05, 0, 0.041, 0.025);   // finger
  part(0.012, 0.008, 0.05, 0, -0.041, 0.025);  // finger
  part(0.01, 0.01, 0.07, 0, 0, -0.035);        // wrist
  g.add(new THREE.AxesHelper(0.03));
  return g;
}

export class SceneView {
  constructor(container, { onSelect }) {
    this.container = container;
    this.onSelect = onSelect;
    // Depth by default: generated and many real depth-camera scenes have no colour.
    this.shading = 'depth';
    this.objects = new Map(); // track_id -> { wire, group, label }
    this.selected = null;
    this.stats = [];
    this.hasScene = false;

    const w = container.clientWidth || 800;
    const h = container.clientHeight || 600;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setSize(w, h);
    this.renderer.setClearColor(0x15181d);
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    this.labels.setSize(w, h);
    this.labels.domElement.className = 'labels';
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    // The cloud is in the sensor's optical frame (z forward, y down): look
    // from the sensor along +z with -y up.
    this.camera = new THREE.PerspectiveCamera(55, w / h, 0.01, 50);
    this.camera.up.set(0, -1, 0);
    this.camera.position.set(0, 0, 0);
    this.controls = new OrbitControls(this.camera, this.labels.domElement);
    this.controls.enableDamping = true;
    this.controls.target.set(0, 0, 1);
    this.controls.update();

    const positions = new Float32Array(MAX_POINTS * 3);
    const colors = new Float32Array(MAX_POINTS * 3);
    this.rgb = new Float32Array(MAX_POINTS * 3);
    this.geometry = new THREE.BufferGeometry();
    this.positionAttr = new THREE.BufferAttribute(positions, 3).setUsage(THREE.DynamicDrawUsage);
    this.colorAttr = new THREE.BufferAttribute(colors, 3).setUsage(THREE.DynamicDrawUsage);
    this.geometry.setAttribute('position', this.positionAttr);
    this.geometry.setAttribute('color', this.colorAttr);
    this.geometry.setDrawRange(0, 0);
    this.points = new THREE.Points(this.geometry,
      new THREE.PointsMaterial({ size: 0.004, vertexColors: true, sizeAttenuation: true }));
    this.points.frustumCulled = false;
    this.scene.add(this.points);

    this.boxes = new THREE.Group();
    this.scene.add(this.boxes);
    this.grippers = new THREE.Group();
    this.scene.add(this.grippers);

    this.raycaster = new THREE.Raycaster();
    this.labels.domElement.addEventListener('pointerdown', (e) => { this.down = [e.clientX, e.clientY]; });
    this.labels.domElement.addEventListener('pointerup', (e) => this.pick(e));
    new ResizeObserver(() => this.resize()).observe(container);
    // Draw only when something changed (the camera moved, or new data): an
    // idle console costs nothing, which matters on CPU-rendered WebGL.
    this.dirty = true;
    this.controls.addEventListener('change', () => { this.dirty = true; });
    const loop = () => {
      this.controls.update();
      if (this.dirty) this.render();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  resize() {
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    if (!w || !h) return;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.renderer.setSize(w, h);
    this.labels.setSize(w, h);
    this.dirty = true;
  }

  render() {
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
  }

  // A scene answer of GET /v1/robots/{robot}/scene; `fetchMs` is what the
  // request and JSON parse cost. Returns the timing of this update.
  setScene(answer, fetchMs) {
    const t0 = performance.now();
    const f = decodeFloats(answer.data);
    const n = Math.min(answer.count, MAX_POINTS, Math.floor(f.length / 6));
    const t1 = performance.now();
    const pos = this.positionAttr.array;
    const rgb = this.rgb;
    for (let i = 0, j = 0; i < n; ++i, j += 6) {
      const k = i * 3;
      pos[k] = f[j];
      pos[k + 1] = f[j + 1];
      pos[k + 2] = f[j + 2];
      rgb[k] = f[j + 3] / 255;
      rgb[k + 1] = f[j + 4] / 255;
      rgb[k + 2] = f[j + 5] / 255;
    }
    this.count = n;
    this.shade();
    this.positionAttr.clearUpdateRanges();
    this.positionAttr.addUpdateRange(0, n * 3);
    this.positionAttr.needsUpdate = true;
    this.geometry.setDrawRange(0, n);
    if (!this.hasScene && n > 0) this.frameCamera();
    this.hasScene = n > 0;
    const t2 = performance.now();
    this.render();
    // Wait for the GPU, so that the figure includes the buffer upload.
    this.renderer.getContext().finish();
    const t3 = performance.now();
    const s = { frame: answer.frame, points: n, fetch: fetchMs, decode: t1 - t0,
                geometry: t2 - t1, render: t3 - t2, total: fetchMs + (t3 - t0) };
    this.stats.push(s);
    if (this.stats.length > 1000) this.stats.shift();
    return s;
  }

  setShading(mode) {
    this.shading = mode;
    this.shade();
  }

  // Colours from the cloud, or depth (distance from the sensor) on a ramp
  // between the 2nd and 98th percentile of this frame.
  shade() {
    const n = this.count || 0;
    const col = this.colorAttr.array;
    if (this.shading === 'color') {
      col.set(this.rgb.subarray(0, n * 3));
    } else {
      const pos = this.positionAttr.array;
      const d = new Float32Array(n);
      for (let i = 0; i < n; ++i) {
        const k = i * 3;
        d[i] = Math.hypot(pos[k], pos[k + 1], pos[k + 2]);
      }
      const sorted = Float32Array.from(d).sort();
      const lo = sorted[Math.floor(n * 0.02)] ?? 0;
      const hi = sorted[Math.floor(n * 0.98)] ?? 1;
      const span = Math.max(hi - lo, 1e-6);
      for (let i = 0; i < n; ++i) ramp(Math.min(1, Math.max(0, (d[i] - lo) / span)), col, i * 3);
    }
    this.colorAttr.clearUpdateRanges();
    this.colorAttr.addUpdateRange(0, n * 3);
    this.colorAttr.needsUpdate = true;
    this.dirty = true;
  }

  // Look at the cloud's middle from the sensor, once, at the first scene.
  frameCamera() {
    const pos = this.positionAttr.array;
    const c = new THREE.Vector3();
    for (let i = 0; i < this.count; ++i) c.x += pos[i * 3], c.y += pos[i * 3 + 1], c.z += pos[i * 3 + 2];
    c.divideScalar(Math.max(this.count, 1));
    this.controls.target.copy(c);
    this.camera.position.set(0, 0, 0);
    this.controls.update();
  }

  // The tracked objects of GET /v1/robots/{robot}/objects.
  setObjects(list) {
    const seen = new Set();
    for (const o of list) {
      seen.add(o.track_id);
      let e = this.objects.get(o.track_id);
      if (!e) {
        const group = new THREE.Group();
        const edges = new THREE.LineSegments(
          new THREE.EdgesGeometry(new THREE.BoxGeometry(1, 1, 1)),
          new THREE.LineBasicMaterial({ color: 0x4fc3f7 }));
        const fill = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1),
          new THREE.MeshBasicMaterial({ color: 0x4fc3f7, transparent: true, opacity: 0.07,
                                        depthWrite: false }));
        fill.userData.trackId = o.track_id;
        group.add(edges, fill);
        const div = document.createElement('div');
        div.className = 'obj-label';
        div.dataset.trackId = String(o.track_id);
        div.addEventListener('pointerup', (ev) => { ev.stopPropagation(); this.select(o.track_id); });
        div.addEventListener('pointerdown', (ev) => ev.stopPropagation());
        const label = new CSS2DObject(div);
        this.scene.add(label);
        this.boxes.add(group);
        e = { group, edges, fill, label, div };
        this.objects.set(o.track_id, e);
      }
      e.wire = o;
      const b = o.box;
      e.group.position.set(b.center[0], b.center[1], b.center[2]);
      e.group.quaternion.set(b.orientation[0], b.orientation[1], b.orientation[2], b.orientation[3]);
      e.group.scale.set(Math.max(b.dimensions[0], 1e-3), Math.max(b.dimensions[1], 1e-3),
                        Math.max(b.dimensions[2], 1e-3));
      // The label just above the box's highest point in the view (-y is up).
      const half = 0.5 * Math.max(b.dimensions[0], b.dimensions[1], b.dimensions[2]);
      e.label.position.set(b.center[0], b.center[1] - half - 0.02, b.center[2]);
      e.div.textContent = labelText(o);
      e.div.classList.toggle('missed', o.missed > 0);
    }
    for (const [id, e] of this.objects) {
      if (seen.has(id)) continue;
      this.boxes.remove(e.group);
      this.scene.remove(e.label);
      e.div.remove();
      this.objects.delete(id);
      if (this.selected === id) this.select(null);
    }
    this.highlight();
  }

  select(trackId) {
    this.selected = trackId;
    this.highlight();
    this.clearGrasps();
    this.onSelect(trackId == null ? null : this.objects.get(trackId)?.wire ?? null);
  }

  highlight() {
    for (const [id, e] of this.objects) {
      const on = id === this.selected;
      e.edges.material.color.set(on ? 0xffb300 : 0x4fc3f7);
      e.fill.material.color.set(on ? 0xffb300 : 0x4fc3f7);
      e.fill.material.opacity = on ? 0.18 : 0.07;
      e.div.classList.toggle('selected', on);
    }
    this.dirty = true;
  }

  pick(e) {
    if (!this.down || Math.hypot(e.clientX - this.down[0], e.clientY - this.down[1]) > 4) return;
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1,
                                  -((e.clientY - r.top) / r.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const fills = [...this.objects.values()].map((o) => o.fill);
    const hit = this.raycaster.intersectObjects(fills, false)[0];
    if (hit) this.select(hit.object.userData.trackId);
  }

  clearGrasps() {
    for (const g of [...this.grippers.children]) this.grippers.remove(g);
    this.dirty = true;
  }

  // A plan answer (docs/api.md "POST /v1/grasps/plan"): the grasp solid,
  // the alternatives faint.
  showGrasps(plan) {
    this.clearGrasps();
    if (!plan || !plan.found || !plan.grasp) return;
    const add = (g, color, opacity) => {
      const m = makeGripper(color, opacity);
      const p = g.pose.position;
      const q = g.pose.orientation;
      m.position.set(p[0], p[1], p[2]);
      m.quaternion.set(q[0], q[1], q[2], q[3]);
      this.grippers.add(m);
    };
    for (const a of plan.alternatives || []) add(a, 0x9e9e9e, 0.35);
    add(plan.grasp, 0x66bb6a, 1);
    this.dirty = true;
  }
}
