// bodymap run replay: three.js scene of the demonstrator and the imitator, frame by frame.
// The scene data is the JSON in <script id="scene-data">; arrays are base64 little-endian.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const D = JSON.parse(document.getElementById("scene-data").textContent);

function f32(b64) {
  const bin = atob(b64);
  const u8 = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u8[i] = bin.charCodeAt(i);
  return new Float32Array(u8.buffer);
}
function u32(b64) {
  const bin = atob(b64);
  const u8 = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u8[i] = bin.charCodeAt(i);
  return new Uint32Array(u8.buffer);
}
function u16(b64) {
  const bin = atob(b64);
  const u8 = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u8[i] = bin.charCodeAt(i);
  return new Uint16Array(u8.buffer);
}
function u8s(b64) {
  const bin = atob(b64);
  const u8 = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u8[i] = bin.charCodeAt(i);
  return u8;
}

const K = D.frames;
const view = document.getElementById("view");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f5f7);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 200);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a8a, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(3, -2, 5);
scene.add(sun);

// ground: a grid in the xy plane (z up), 0.5 m cells
const [cx, cy, ext] = D.bounds;
const gridSize = Math.max(2, Math.ceil(ext * 2 + 1));
const grid = new THREE.GridHelper(gridSize, gridSize * 2, 0xb0b4ba, 0xd8dbe0);
grid.rotation.x = Math.PI / 2;
grid.position.set(Math.round(cx), Math.round(cy), 0);
scene.add(grid);

// --- segments (the demonstrator; a paper-body imitator): unit cylinders stretched per frame
const UP = new THREE.Vector3(0, 1, 0);
const tmpA = new THREE.Vector3(), tmpB = new THREE.Vector3(), tmpD = new THREE.Vector3();
function segmentSet(spec, color) {
  const radius = spec.radius;
  const base = f32(spec.base), tip = f32(spec.tip), n = spec.names.length;
  const group = new THREE.Group();
  const mat = new THREE.MeshStandardMaterial({ color, roughness: 0.6 });
  const geo = new THREE.CylinderGeometry(radius, radius, 1, 10);
  const jointGeo = new THREE.SphereGeometry(radius * 1.25, 10, 8);
  const sticks = [], joints = [];
  for (let i = 0; i < n; i++) {
    const m = new THREE.Mesh(geo, mat);
    group.add(m); sticks.push(m);
    const j = new THREE.Mesh(jointGeo, mat);
    group.add(j); joints.push(j);
  }
  scene.add(group);
  return {
    n, base, tip, group,
    set(k) {
      for (let i = 0; i < n; i++) {
        const o = (k * n + i) * 3;
        tmpA.set(base[o], base[o + 1], base[o + 2]);
        tmpB.set(tip[o], tip[o + 1], tip[o + 2]);
        tmpD.subVectors(tmpB, tmpA);
        const len = tmpD.length();
        const s = sticks[i];
        s.visible = len > 1e-6;
        if (s.visible) {
          s.position.addVectors(tmpA, tmpB).multiplyScalar(0.5);
          s.quaternion.setFromUnitVectors(UP, tmpD.divideScalar(len));
          s.scale.set(1, len, 1);
        }
        joints[i].position.copy(tmpB);
      }
    },
    point(k, i) {
      const o = (k * n + i) * 3;
      return new THREE.Vector3(tip[o], tip[o + 1], tip[o + 2]);
    },
  };
}

const demo = D.demonstrator ? segmentSet(D.demonstrator, 0xd9822b) : null;

// --- the imitator: link groups with their meshes, posed per frame
let imitator = null;
if (D.imitator.kind === "mesh") {
  const names = D.imitator.links, L = names.length, poses = f32(D.imitator.poses);
  const parents = D.imitator.parents;
  const groups = names.map(() => new THREE.Group());
  const withMesh = new Set();
  for (const m of D.imitator.meshes) {
    const geo = new THREE.BufferGeometry();
    geo.setAttribute("position", new THREE.BufferAttribute(f32(m.vertices), 3));
    geo.setIndex(new THREE.BufferAttribute(m.wide ? u32(m.faces) : u16(m.faces), 1));
    geo.computeVertexNormals();
    const [r, g, b, a] = m.rgba;
    const mat = new THREE.MeshStandardMaterial({
      color: new THREE.Color(r, g, b), roughness: 0.55, metalness: 0.05, flatShading: true,
      transparent: a < 1, opacity: a,
    });
    const i = names.indexOf(m.link);
    if (i >= 0) { groups[i].add(new THREE.Mesh(geo, mat)); withMesh.add(i); }
  }
  groups.forEach((g) => scene.add(g));
  // links without a mesh: a line from the parent's origin
  const bare = [];
  for (let i = 0; i < L; i++) if (!withMesh.has(i) && parents[i] >= 0) bare.push(i);
  const lineGeo = new THREE.BufferGeometry();
  const linePos = new Float32Array(bare.length * 6);
  lineGeo.setAttribute("position", new THREE.BufferAttribute(linePos, 3));
  const lines = new THREE.LineSegments(lineGeo, new THREE.LineBasicMaterial({ color: 0x33415c }));
  scene.add(lines);
  imitator = {
    set(k) {
      for (let i = 0; i < L; i++) {
        const o = (k * L + i) * 7;
        groups[i].position.set(poses[o], poses[o + 1], poses[o + 2]);
        groups[i].quaternion.set(poses[o + 3], poses[o + 4], poses[o + 5], poses[o + 6]);
      }
      bare.forEach((i, j) => {
        const o = (k * L + i) * 7, p = (k * L + parents[i]) * 7;
        linePos.set([poses[p], poses[p + 1], poses[p + 2], poses[o], poses[o + 1], poses[o + 2]], j * 6);
      });
      lineGeo.attributes.position.needsUpdate = true;
    },
    root(k) { const o = k * L * 7; return [poses[o], poses[o + 1], poses[o + 2]]; },
    points(k) {
      const out = [];
      for (let i = 0; i < L; i++) { const o = (k * L + i) * 7; out.push(poses[o], poses[o + 1], poses[o + 2]); }
      return out;
    },
    link(k, i) { const o = (k * L + i) * 7; return new THREE.Vector3(poses[o], poses[o + 1], poses[o + 2]); },
  };
} else {
  const segs = segmentSet(D.imitator, 0x3d6fb6);
  imitator = {
    set: (k) => segs.set(k),
    root(k) { const o = k * segs.n * 3; return [segs.tip[o], segs.tip[o + 1], segs.tip[o + 2]]; },
    points(k) { return Array.from(segs.tip.subarray(k * segs.n * 3, (k + 1) * segs.n * 3)); },
  };
}

// --- contact labels of the demonstrator's feet, and ground marks of the robot's feet
const marks = new THREE.Group();
scene.add(marks);
const ringGeo = new THREE.RingGeometry(0.035, 0.06, 24);
const onMat = new THREE.MeshBasicMaterial({ color: 0xc0392b, side: THREE.DoubleSide });
const robotMarkMat = new THREE.MeshBasicMaterial({ color: 0x1f5fa8, side: THREE.DoubleSide });
const contacts = D.contacts ? {
  flags: u8s(D.contacts.flags), segs: D.contacts.segments, F: D.contacts.segments.length,
  rings: D.contacts.segments.map(() => { const m = new THREE.Mesh(ringGeo, onMat); marks.add(m); return m; }),
} : null;
const feet = (D.imitator.feet || []).map((i) => {
  const m = new THREE.Mesh(ringGeo, robotMarkMat); marks.add(m); return { i, m };
});
const effects = D.effects ? (() => {
  const tgt = f32(D.effects.target), pos = f32(D.effects.position), P = D.effects.names.length;
  const g1 = new THREE.SphereGeometry(0.025, 12, 8);
  const tm = new THREE.MeshBasicMaterial({ color: 0xe67e22, wireframe: true });
  const pm = new THREE.MeshBasicMaterial({ color: 0x16a085 });
  const t = [], p = [];
  for (let i = 0; i < P; i++) {
    t.push(new THREE.Mesh(g1, tm)); p.push(new THREE.Mesh(g1, pm));
    scene.add(t[i]); scene.add(p[i]);
  }
  return {
    set(k) {
      for (let i = 0; i < P; i++) {
        const o = (k * P + i) * 3;
        t[i].position.set(tgt[o], tgt[o + 1], tgt[o + 2]);
        p[i].position.set(pos[o], pos[o + 1], pos[o + 2]);
      }
    },
  };
})() : null;

// --- the plots under the scene: one canvas per series, a cursor at the frame
const plots = [];
const plotBox = document.getElementById("plots");
for (const s of D.series) {
  const wrap = document.createElement("div");
  wrap.className = "plot";
  const c = document.createElement("canvas");
  c.width = 460; c.height = 110;
  wrap.appendChild(c);
  plotBox.appendChild(wrap);
  const y = f32(s.values);
  plots.push({ c, y, label: s.label });
}
function drawPlot(p, k) {
  const ctx = p.c.getContext("2d"), W = p.c.width, H = p.c.height, m = 34;
  ctx.clearRect(0, 0, W, H);
  let lo = Infinity, hi = -Infinity;
  for (const v of p.y) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!Number.isFinite(lo)) { lo = 0; hi = 1; }
  if (hi - lo < 1e-12) { hi = lo + 1; }
  const X = (i) => m + (W - m - 6) * (K > 1 ? i / (K - 1) : 0);
  const Y = (v) => H - 16 - (H - 30) * (v - lo) / (hi - lo);
  ctx.strokeStyle = "#ccc"; ctx.strokeRect(m, 14, W - m - 6, H - 30);
  if (D.demonstration_frame !== null) {
    ctx.strokeStyle = "#999"; ctx.setLineDash([4, 3]);
    ctx.beginPath(); ctx.moveTo(X(D.demonstration_frame), 14); ctx.lineTo(X(D.demonstration_frame), H - 16); ctx.stroke();
    ctx.setLineDash([]);
  }
  if (D.fall_frame !== null) {
    ctx.fillStyle = "rgba(192,57,43,0.12)";
    ctx.fillRect(X(D.fall_frame), 14, W - 6 - X(D.fall_frame), H - 30);
  }
  ctx.strokeStyle = "#222"; ctx.lineWidth = 1.3; ctx.beginPath();
  let started = false;
  p.y.forEach((v, i) => {
    if (!Number.isFinite(v)) { started = false; return; }
    if (started) ctx.lineTo(X(i), Y(v)); else { ctx.moveTo(X(i), Y(v)); started = true; }
  });
  ctx.stroke();
  ctx.strokeStyle = "#c0392b"; ctx.beginPath(); ctx.moveTo(X(k), 14); ctx.lineTo(X(k), H - 16); ctx.stroke();
  ctx.fillStyle = "#222"; ctx.font = "11px sans-serif";
  ctx.fillText(`${p.label}: ${Number.isFinite(p.y[k]) ? p.y[k].toPrecision(4) : "-"}`, m, 11);
  ctx.fillStyle = "#666";
  ctx.fillText(hi.toPrecision(3), 2, 22); ctx.fillText(lo.toPrecision(3), 2, H - 16);
}

// --- the frame, the controls
const slider = document.getElementById("frame");
const label = document.getElementById("frame-label");
const playBtn = document.getElementById("play");
const speedSel = document.getElementById("speed");
const followBox = document.getElementById("follow");
const state = document.getElementById("view-state");
slider.max = String(K - 1);
let frame = 0, playing = false, last = null, acc = 0;
const lastTarget = new THREE.Vector3();

function setFrame(k) {
  frame = Math.max(0, Math.min(K - 1, Math.round(k)));
  slider.value = String(frame);
  if (demo) demo.set(frame);
  imitator.set(frame);
  if (effects) effects.set(frame);
  if (contacts) {
    contacts.rings.forEach((r, j) => {
      const p = demo.point(frame, contacts.segs[j]);
      r.position.set(p.x, p.y, 0.002);
      r.visible = contacts.flags[frame * contacts.F + j] === 1;
    });
  }
  feet.forEach(({ i, m }) => {
    const p = imitator.link(frame, i);
    m.position.set(p.x, p.y, 0.003);
    m.visible = p.z < D.foot_mark_height;
  });
  const t = D.times[frame];
  const fell = D.fall_frame !== null && frame >= D.fall_frame;
  label.textContent = `frame ${frame} / ${K - 1}   t = ${t.toFixed(3)} s${fell ? "   (fallen)" : ""}`;
  if (followBox.checked) {
    const r = imitator.root(frame);
    const target = new THREE.Vector3(r[0], r[1], Math.max(r[2], 0.3));
    camera.position.add(target.clone().sub(lastTarget));
    controls.target.copy(target);
    lastTarget.copy(target);
  }
  plots.forEach((p) => drawPlot(p, frame));
  state.textContent = JSON.stringify({ frame, root: imitator.root(frame), links: imitator.points(frame),
    errors: window.__viewErrors.length });
  render();
}
function render() { controls.update(); renderer.render(scene, camera); }
function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  render();
}
function loop(ts) {
  if (playing) {
    if (last !== null) {
      acc += (ts - last) / 1000 * Number(speedSel.value);
      const steps = Math.floor(acc / D.dt);
      if (steps > 0) { acc -= steps * D.dt; setFrame(frame + steps >= K ? 0 : frame + steps); }
    }
    last = ts;
    requestAnimationFrame(loop);
  }
}
function play(on) {
  playing = on; last = null; acc = 0;
  playBtn.textContent = on ? "pause" : "play";
  if (on) requestAnimationFrame(loop);
}
slider.addEventListener("input", () => { play(false); setFrame(Number(slider.value)); });
playBtn.addEventListener("click", () => play(!playing));
controls.addEventListener("change", () => renderer.render(scene, camera));
window.addEventListener("resize", resize);
window.addEventListener("keydown", (e) => {
  if (e.key === " ") { e.preventDefault(); play(!playing); }
  if (e.key === "ArrowRight") { play(false); setFrame(frame + 1); }
  if (e.key === "ArrowLeft") { play(false); setFrame(frame - 1); }
});

// camera: in front of the pair (+x), to the robot's right and above, all of it in view
controls.target.set(cx, cy, D.height * 0.45);
lastTarget.copy(controls.target);
{
  const R = Math.hypot(ext, D.height / 2), dist = 1.15 * R / Math.sin((camera.fov / 2) * Math.PI / 180);
  const az = -35 * Math.PI / 180, el = 16 * Math.PI / 180;
  camera.position.set(cx + dist * Math.cos(el) * Math.cos(az), cy + dist * Math.cos(el) * Math.sin(az),
    D.height * 0.45 + dist * Math.sin(el));
}

// #frame=N opens the page at frame N (paused), as if the slider had been moved there
const hash = new URLSearchParams(location.hash.slice(1));
resize();
setFrame(0);
if (hash.has("frame")) {
  slider.value = hash.get("frame");
  slider.dispatchEvent(new Event("input"));
} else if (K > 1) play(true);
window.bodymapView = { setFrame, get frame() { return frame; }, root: (k) => imitator.root(k ?? frame) };
