// tofslam live map: applies the view protocol (docs/view_protocol.md, version 1) to a three.js
// scene. Voxels are instanced boxes (one colour per instance); the world is z-up.
'use strict';

const PROTOCOL = 1;
const KEY_OFFSET = 32768;
const UNCOLORED = [255, 0, 255];  // marker for voxels without a measured colour
const $ = (id) => document.getElementById(id);

// ---------- scene ----------
const canvas = $('scene');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1d2026);
const camera = new THREE.PerspectiveCamera(60, 1, 0.05, 500);
camera.up.set(0, 0, 1);
camera.position.set(-6, -8, 8);
const controls = new THREE.OrbitControls(camera, canvas);
controls.screenSpacePanning = true;
scene.add(new THREE.HemisphereLight(0xffffff, 0x555555, 0.75));
const sun = new THREE.DirectionalLight(0xffffff, 0.55);
sun.position.set(3, 2, 10);
scene.add(sun);
const grid = new THREE.GridHelper(40, 40, 0x555555, 0x33373d);
grid.rotation.x = Math.PI / 2;  // the x-y plane (z up)
scene.add(grid);

// ---------- voxels ----------
// keys -> instance index; instances are packed (a freed voxel's slot takes the last one).
const vox = {
  res: 0.05, count: 0, capacity: 0, mesh: null,
  keyToIndex: new Map(), indexKey: [], rgb: null, flags: null, center: null,
  colorMode: 'true', dirty: false, zmin: 0, zmax: 2,
};
const tmpMatrix = new THREE.Matrix4();

function allocate(capacity) {
  const old = vox;
  const geometry = new THREE.BoxBufferGeometry(1, 1, 1);
  const colors = new Float32Array(capacity * 3);
  geometry.setAttribute('color', new THREE.InstancedBufferAttribute(colors, 3));
  const material = new THREE.MeshLambertMaterial({ vertexColors: THREE.VertexColors });
  const mesh = new THREE.InstancedMesh(geometry, material, capacity);
  mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  mesh.frustumCulled = false;
  const rgb = new Uint8Array(capacity * 3), flags = new Uint8Array(capacity);
  const center = new Float32Array(capacity * 3);
  if (old.mesh) {
    rgb.set(old.rgb.subarray(0, old.count * 3));
    flags.set(old.flags.subarray(0, old.count));
    center.set(old.center.subarray(0, old.count * 3));
    mesh.instanceMatrix.array.set(old.mesh.instanceMatrix.array.subarray(0, old.count * 16));
    scene.remove(old.mesh);
    old.mesh.geometry.dispose();
    old.mesh.material.dispose();
  }
  vox.mesh = mesh; vox.rgb = rgb; vox.flags = flags; vox.center = center; vox.capacity = capacity;
  mesh.count = vox.count;
  scene.add(mesh);
  recolorAll();
}

function clearVoxels(res) {
  vox.res = res; vox.count = 0; vox.keyToIndex.clear(); vox.indexKey = [];
  if (vox.mesh) vox.mesh.count = 0;
  vox.dirty = true;
}

function heightColor(z) {  // blue -> green -> yellow over the map's height range
  const t = Math.min(1, Math.max(0, (z - vox.zmin) / Math.max(1e-6, vox.zmax - vox.zmin)));
  return t < 0.5 ? [0.1, 0.3 + 1.2 * t, 0.9 - 1.2 * t] : [0.2 + 1.6 * (t - 0.5), 0.9, 0.3 - 0.4 * (t - 0.5)];
}

function writeColor(i) {
  const c = vox.mesh.geometry.attributes.color.array;
  const colored = vox.flags[i] & 1;
  let r, g, b;
  if (vox.colorMode === 'height') {
    [r, g, b] = heightColor(vox.center[i * 3 + 2]);
    if (!colored) { r *= 0.45; g *= 0.45; b *= 0.45; }
  } else if (colored) {
    r = vox.rgb[i * 3] / 255; g = vox.rgb[i * 3 + 1] / 255; b = vox.rgb[i * 3 + 2] / 255;
  } else {
    [r, g, b] = UNCOLORED.map((v) => v / 255);
  }
  c[i * 3] = r; c[i * 3 + 1] = g; c[i * 3 + 2] = b;
}

function recolorAll() {
  if (!vox.mesh) return;
  for (let i = 0; i < vox.count; ++i) writeColor(i);
  vox.dirty = true;
}

function setVoxel(kx, ky, kz, r, g, b, flags) {
  const key = kx + ky * 65536 + kz * 4294967296;  // exact in a double (48 bits)
  let i = vox.keyToIndex.get(key);
  if (i === undefined) {
    if (vox.count >= vox.capacity) allocate(Math.max(4096, vox.capacity * 2));
    i = vox.count++;
    vox.keyToIndex.set(key, i);
    vox.indexKey[i] = key;
    const s = vox.res;
    const x = (kx - KEY_OFFSET + 0.5) * s, y = (ky - KEY_OFFSET + 0.5) * s, z = (kz - KEY_OFFSET + 0.5) * s;
    vox.center[i * 3] = x; vox.center[i * 3 + 1] = y; vox.center[i * 3 + 2] = z;
    tmpMatrix.makeScale(s * 0.98, s * 0.98, s * 0.98).setPosition(x, y, z);
    vox.mesh.setMatrixAt(i, tmpMatrix);
  }
  vox.rgb[i * 3] = r; vox.rgb[i * 3 + 1] = g; vox.rgb[i * 3 + 2] = b; vox.flags[i] = flags;
  writeColor(i);
  vox.dirty = true;
}

function freeVoxel(kx, ky, kz) {
  const key = kx + ky * 65536 + kz * 4294967296;
  const i = vox.keyToIndex.get(key);
  if (i === undefined) return;
  const last = --vox.count;
  vox.keyToIndex.delete(key);
  if (i !== last) {  // move the last instance into the hole
    const lastKey = vox.indexKey[last];
    vox.keyToIndex.set(lastKey, i);
    vox.indexKey[i] = lastKey;
    const m = vox.mesh.instanceMatrix.array;
    m.copyWithin(i * 16, last * 16, last * 16 + 16);
    vox.rgb.copyWithin(i * 3, last * 3, last * 3 + 3);
    vox.center.copyWithin(i * 3, last * 3, last * 3 + 3);
    vox.flags[i] = vox.flags[last];
    writeColor(i);
  }
  vox.indexKey.length = vox.count;
  vox.dirty = true;
}

function flushVoxels() {
  if (!vox.dirty || !vox.mesh) return;
  vox.mesh.count = vox.count;
  vox.mesh.instanceMatrix.needsUpdate = true;
  vox.mesh.geometry.attributes.color.needsUpdate = true;
  vox.dirty = false;
  document.body.dataset.voxels = String(vox.count);
  $('voxel-count').textContent = String(vox.count);
}

// ---------- robot, trajectory, tags ----------
const robot = new THREE.Group();
robot.add(new THREE.Mesh(new THREE.BoxBufferGeometry(0.45, 0.35, 0.2),
  new THREE.MeshLambertMaterial({ color: 0xe05a2b })));
robot.children[0].position.z = 0.1;
const nose = new THREE.Mesh(new THREE.ConeBufferGeometry(0.08, 0.2, 12),
  new THREE.MeshLambertMaterial({ color: 0xffd23f }));
nose.rotation.z = -Math.PI / 2;
nose.position.set(0.3, 0, 0.1);
robot.add(nose);
robot.visible = false;
scene.add(robot);
let frustum = null;

function buildFrustum(info) {
  if (!info.camera || !info.T_base_cam) return;
  const k = info.camera, d = 0.8;  // drawn 0.8 m deep
  const corners = [[0, 0], [k.width_px, 0], [k.width_px, k.height_px], [0, k.height_px]]
    .map(([u, v]) => new THREE.Vector3((u - k.cx_px) / k.fx_px * d, (v - k.cy_px) / k.fy_px * d, d));
  const o = new THREE.Vector3(0, 0, 0), pts = [];
  for (let i = 0; i < 4; ++i) pts.push(o, corners[i], corners[i], corners[(i + 1) % 4]);
  const g = new THREE.BufferGeometry().setFromPoints(pts);
  if (frustum) robot.remove(frustum);
  frustum = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: 0xffffff }));
  const p = info.T_base_cam.p, q = info.T_base_cam.q;
  frustum.position.set(p[0], p[1], p[2]);
  frustum.quaternion.set(q[0], q[1], q[2], q[3]);
  robot.add(frustum);
}

let trajectoryPts = [];
const trajectoryLine = new THREE.Line(new THREE.BufferGeometry(),
  new THREE.LineBasicMaterial({ color: 0xff3030 }));
trajectoryLine.frustumCulled = false;
scene.add(trajectoryLine);

function applyTrajectory(m) {
  trajectoryPts.length = Math.min(trajectoryPts.length, m.from);
  for (const k of m.keyframes) trajectoryPts.push(new THREE.Vector3(k[1], k[2], k[3] + 0.02));
  trajectoryLine.geometry.dispose();
  trajectoryLine.geometry = new THREE.BufferGeometry().setFromPoints(trajectoryPts);
  document.body.dataset.keyframes = String(trajectoryPts.length);
}

const tagGroup = new THREE.Group();
scene.add(tagGroup);
function applyTags(m) {
  tagGroup.children.slice().forEach((c) => { tagGroup.remove(c); c.geometry.dispose(); });
  const lines = [];
  let unseen = 0;
  for (const t of m.tags) {
    const seen = t.last_seen !== null;
    const mesh = new THREE.Mesh(new THREE.PlaneBufferGeometry(t.size_m, t.size_m),
      new THREE.MeshBasicMaterial({ color: seen ? 0x30ff60 : 0x8090a0, side: THREE.DoubleSide }));
    mesh.position.set(t.p[0], t.p[1], t.p[2]);
    mesh.quaternion.set(t.q[0], t.q[1], t.q[2], t.q[3]);
    tagGroup.add(mesh);
    if (seen) lines.push(`tag ${t.id}${t.known ? '' : ' (not in the map)'}: last seen ${t.last_seen.toFixed(1)} s`);
    else ++unseen;
  }
  if (unseen) lines.push(`${unseen} known tag${unseen > 1 ? 's' : ''} not seen yet`);
  $('tags').textContent = lines.join('\n');
  $('tags').style.whiteSpace = 'pre';
}

let lastPose = null;
function applyPose(m) {
  lastPose = m;
  robot.visible = true;
  robot.position.set(m.p[0], m.p[1], m.p[2]);
  robot.quaternion.set(m.q[0], m.q[1], m.q[2], m.q[3]);
  const txt = `${m.p[0].toFixed(2)} ${m.p[1].toFixed(2)} ${m.p[2].toFixed(2)}`;
  $('pose').textContent = txt;
  document.body.dataset.pose = txt;
  document.body.dataset.poseStamp = String(m.stamp);
}

// ---------- binary messages ----------
function applyBinary(buf) {
  const dv = new DataView(buf);
  const type = dv.getUint8(0), version = dv.getUint8(1);
  if (version !== PROTOCOL) { console.warn('protocol version', version); return; }
  if (type === 1 || type === 2) document.body.dataset.mapSeq = String(dv.getUint32(4, true));
  if (type === 1) {  // snapshot
    clearVoxels(dv.getFloat32(16, true));
    const n = dv.getUint32(20, true);
    if (vox.capacity < n) allocate(Math.max(4096, n * 1.25 | 0));
    let zmin = Infinity, zmax = -Infinity;
    for (let i = 0, o = 24; i < n; ++i, o += 10) {
      const kz = dv.getUint16(o + 4, true);
      setVoxel(dv.getUint16(o, true), dv.getUint16(o + 2, true), kz,
        dv.getUint8(o + 6), dv.getUint8(o + 7), dv.getUint8(o + 8), dv.getUint8(o + 9));
      const z = (kz - KEY_OFFSET + 0.5) * vox.res;
      zmin = Math.min(zmin, z); zmax = Math.max(zmax, z);
    }
    if (n > 0) { vox.zmin = zmin; vox.zmax = zmax; if (vox.colorMode === 'height') recolorAll(); }
    document.body.dataset.snapshots = String(Number(document.body.dataset.snapshots) + 1);
  } else if (type === 2) {  // delta
    const nset = dv.getUint32(16, true), nfree = dv.getUint32(20, true);
    let o = 24;
    for (let i = 0; i < nset; ++i, o += 10) {
      if (vox.capacity === 0) allocate(4096);
      setVoxel(dv.getUint16(o, true), dv.getUint16(o + 2, true), dv.getUint16(o + 4, true),
        dv.getUint8(o + 6), dv.getUint8(o + 7), dv.getUint8(o + 8), dv.getUint8(o + 9));
    }
    for (let i = 0; i < nfree; ++i, o += 6) {
      freeVoxel(dv.getUint16(o, true), dv.getUint16(o + 2, true), dv.getUint16(o + 4, true));
    }
    const lag = Date.now() / 1000 - dv.getFloat64(8, true);
    document.body.dataset.deltaLagMs = (lag * 1000).toFixed(1);
  } else if (type === 3) {  // image
    const stamp = dv.getFloat64(16, true), w = dv.getUint16(24, true), h = dv.getUint16(26, true);
    const url = URL.createObjectURL(new Blob([buf.slice(28)], { type: 'image/jpeg' }));
    const img = $('camera');
    if (img.dataset.url) URL.revokeObjectURL(img.dataset.url);
    img.src = url; img.dataset.url = url; img.style.visibility = 'visible';
    $('camera-info').textContent = `camera ${w}x${h}, t = ${stamp.toFixed(2)} s`;
  }
}

// ---------- text messages ----------
function applyText(m) {
  switch (m.type) {
    case 'hello':
      if (m.protocol !== PROTOCOL) console.warn('server protocol', m.protocol);
      $('run').textContent = `${m.server}: ${m.run || ''}`;
      buildFrustum(m);
      break;
    case 'pose': applyPose(m); break;
    case 'trajectory': applyTrajectory(m); break;
    case 'tags': applyTags(m); break;
    case 'status':
      $('status').textContent = `${m.frames_per_s.toFixed(1)} frames/s, latency ${m.latency_ms.toFixed(0)} ms, ` +
        `dropped ${m.dropped}, rejections ${m.rejections}, closures ${m.loop_closures}, ` +
        `keyframes ${m.keyframes}, clients ${m.clients}`;
      break;
    case 'end':
      document.body.dataset.end = '1';
      document.body.dataset.endVoxels = String(m.voxels);
      $('conn').textContent = 'run finished (final map)';
      break;
  }
}

// ---------- connection (automatic reconnect, full resync each time) ----------
let retryMs = 500;
function connect() {
  const ws = new WebSocket(`${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`);
  ws.binaryType = 'arraybuffer';
  ws.onopen = () => {
    retryMs = 500;
    $('conn').textContent = 'live'; $('conn').className = 'good';
    document.body.dataset.connected = '1';
  };
  ws.onmessage = (e) => {
    if (typeof e.data === 'string') applyText(JSON.parse(e.data));
    else applyBinary(e.data);
  };
  ws.onclose = () => {
    document.body.dataset.connected = '0';
    if (document.body.dataset.end !== '1') {
      $('conn').textContent = 'reconnecting'; $('conn').className = 'bad';
    }
    setTimeout(connect, retryMs);
    retryMs = Math.min(5000, retryMs * 2);
  };
}

// ---------- views ----------
let viewMode = 'orbit';
function setMode(group, mode) {
  document.querySelectorAll(`[id^="${group}-"]`).forEach((b) => b.classList.toggle('on', b.id === `${group}-${mode}`));
}
$('view-orbit').onclick = () => { viewMode = 'orbit'; setMode('view', 'orbit'); };
$('view-follow').onclick = () => { viewMode = 'follow'; setMode('view', 'follow'); };
$('view-top').onclick = () => {
  viewMode = 'top'; setMode('view', 'top');
  const c = mapCenter();
  controls.target.copy(c);
  camera.position.set(c.x, c.y - 0.01, c.z + Math.max(8, mapExtent() * 1.2));
};
$('color-true').onclick = () => { vox.colorMode = 'true'; setMode('color', 'true'); recolorAll(); };
$('color-height').onclick = () => { vox.colorMode = 'height'; setMode('color', 'height'); recolorAll(); };

function mapCenter() {
  if (vox.count === 0) return new THREE.Vector3();
  return mapBox().getCenter(new THREE.Vector3());
}
function mapBox() {
  const box = new THREE.Box3();
  for (let i = 0; i < vox.count; i += Math.max(1, vox.count / 5000 | 0)) {
    box.expandByPoint(new THREE.Vector3(vox.center[i * 3], vox.center[i * 3 + 1], vox.center[i * 3 + 2]));
  }
  return box;
}
function mapExtent() {  // half the larger horizontal side of the map's box
  if (vox.count === 0) return 4;
  const s = mapBox().getSize(new THREE.Vector3());
  return 0.5 * Math.max(s.x, s.y);
}

// Until the operator moves the camera, the orbit view keeps the whole map in sight.
let userMoved = false, lastFramingMs = -1e9;
controls.addEventListener('start', () => { userMoved = true; });
function frame(nowMs) {
  flushVoxels();
  if (!userMoved && viewMode === 'orbit' && vox.count > 0 && nowMs - lastFramingMs > 3000) {
    lastFramingMs = nowMs;
    // Fit the map's bounding sphere into the vertical field of view, seen from the south-west.
    const box = mapBox(), c = box.getCenter(new THREE.Vector3());
    const radius = Math.max(2, 0.5 * box.getSize(new THREE.Vector3()).length());
    const fov = camera.fov * Math.PI / 180 * Math.min(1, camera.aspect);
    const dir = new THREE.Vector3(-0.3, -0.8, 0.9).normalize();
    controls.target.copy(c);
    camera.position.copy(c).addScaledVector(dir, 0.85 * radius / Math.sin(fov / 2));
    grid.position.set(Math.round(c.x), Math.round(c.y), 0);
  }
  if (viewMode === 'follow' && lastPose) {
    const p = robot.position;
    const back = new THREE.Vector3(-2.5, 0, 1.6).applyQuaternion(robot.quaternion);
    back.z = 1.6;
    camera.position.lerp(p.clone().add(back), 0.1);
    controls.target.lerp(p, 0.2);
  }
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== w || canvas.height !== h) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
  controls.update();
  renderer.render(scene, camera);
  requestAnimationFrame(frame);
}

allocate(4096);
connect();
requestAnimationFrame(frame);
