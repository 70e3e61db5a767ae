// The report.html viewer: reads the building from the page's JSON block (written by indoormap) and shows it as a
// plan from above (ceilings cut away; walls, rooms and the graph drawn over the floor) or in 3D, with a summary,
// a rooms table, route and measure tools, a diagnostics layer and links to the run's files (docs/outputs.md).
// Bundled with three.js into one script at build time (web/package.json), so the page needs no network.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const CLASS_COLOURS = {
  1: [0.6, 0.6, 0.6], 64: [0.75, 0.7, 0.55], 65: [0.7, 0.8, 0.95], 66: [0.25, 0.25, 0.3],
  67: [0.85, 0.2, 0.85], 68: [0.95, 0.55, 0.15], 69: [0.2, 0.7, 0.3],
};
const CLASS_NAMES = { 1: 'unclassified', 64: 'floor', 65: 'ceiling', 66: 'wall', 67: 'door', 68: 'object', 69: 'stair' };
const CEILING = 65;
const LAYERS = ['points', 'ceilings', 'walls', 'rooms', 'doors', 'graph', 'labels', 'diagnostics'];
const LAYER_LABELS = { ceilings: 'ceilings and above (3D view)', diagnostics: 'diagnostics (uncertain places)' };
// Draw order in the plan: floor points, then room footprints, walls, doors, diagnostics, the graph, the route, room names.
const ORDER = { points: 0, ceilings: 0, rooms: 1, walls: 2, doors: 3, diagnostics: 4, graph: 5, route: 6, markers: 7, labels: 8 };
const DIAG = {
  open_wall_ends: { label: 'Wall ends left open', colour: 0xe01010, what: 'wall ends meeting no other wall: the walls leave a face open there' },
  unseen_floor: { label: 'Floor no ray reached', colour: 0xff9900, what: 'room floor taken as free by the rooms stage, though no scan saw it' },
  door_links: { label: 'Links through closed doors', colour: 0xff00aa, what: 'graph links added through a door the walkable area does not pass' },
  faces_only_walls: { label: 'Rooms only by walls', colour: 0x0077ff, what: 'closed wall faces no room of the volume agrees with' },
  rooms_only_volume: { label: 'Rooms only by volume', colour: 0x8800cc, what: 'rooms of the volume that no closed wall face agrees with' },
};

const S = {};  // the page's state, filled by main()

// ---------- helpers ----------
function decode(b64, Type) {
  if (Uint8Array.fromBase64) return new Type(Uint8Array.fromBase64(b64).buffer);
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

function el(tag, attrs = {}, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

function swatch(colour) {
  const sw = el('span', { class: 'swatch' });
  sw.style.background = `#${new THREE.Color(colour).getHexString()}`;
  return sw;
}

// A legend entry: the colour first, its label right after it, kept together on one line.
function legendItem(colour, text) {
  const item = el('span', { class: 'legend-item' });
  item.append(swatch(colour), el('span', { class: 'legend-label' }, text));
  return item;
}

const fmtInt = (n) => Math.round(n).toLocaleString('en-US');
const fmt1 = (v) => v.toLocaleString('en-US', { minimumFractionDigits: 1, maximumFractionDigits: 1 });
const fmt2 = (v) => v.toFixed(2);

function roomColour(id) {
  if (id <= 0) return new THREE.Color(0.7, 0.7, 0.7);
  const c = new THREE.Color();
  c.setHSL(((id * 0.618034) % 1 + 1) % 1, 0.65, 0.5);
  return c;
}

function textSprite(text, scale) {
  const lines = text.split('\n');
  const c = document.createElement('canvas');
  const ctx = c.getContext('2d');
  const fs = 40;
  ctx.font = `bold ${fs}px sans-serif`;
  c.width = Math.ceil(Math.max(...lines.map((l) => ctx.measureText(l).width)) + 16);
  c.height = lines.length * (fs + 6) + 10;
  ctx.font = `bold ${fs}px sans-serif`;
  ctx.fillStyle = 'rgba(255,255,255,0.8)';
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = '#111';
  lines.forEach((l, i) => ctx.fillText(l, 8, fs + i * (fs + 6)));
  const tex = new THREE.CanvasTexture(c);
  tex.colorSpace = THREE.SRGBColorSpace;
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false, transparent: true }));
  s.scale.set((scale * c.width) / c.height, scale, 1);
  return s;
}

// Materials of everything drawn over the points: in the plan they ignore depth and are drawn in ORDER.
function overlayMat(Type, params, layer) {
  const m = new Type({ transparent: true, depthWrite: false, ...params });
  m.userData.layer = layer;
  S.overlayMats.push(m);
  return m;
}

function add(obj, storey, layer) {
  obj.renderOrder = ORDER[layer];
  S.groups[storey][layer].add(obj);
  return obj;
}

// ---------- shortest path (Dijkstra with a binary heap) ----------
function heapPush(heap, item) {
  heap.push(item);
  for (let i = heap.length - 1; i > 0;) {
    const p = (i - 1) >> 1;
    if (heap[p][0] <= heap[i][0]) break;
    [heap[p], heap[i]] = [heap[i], heap[p]];
    i = p;
  }
}

function heapPop(heap) {
  const top = heap[0];
  const last = heap.pop();
  if (!heap.length) return top;
  heap[0] = last;
  for (let i = 0; ;) {
    const l = 2 * i + 1, r = l + 1;
    let m = i;
    if (l < heap.length && heap[l][0] < heap[m][0]) m = l;
    if (r < heap.length && heap[r][0] < heap[m][0]) m = r;
    if (m === i) break;
    [heap[m], heap[i]] = [heap[i], heap[m]];
    i = m;
  }
  return top;
}

function routeFromTree(graph, s, t, prev, via) {
  const pts = [], nodes = [];
  for (let v = t; v !== s; v = prev[v]) {
    nodes.push(v);
    const l = graph.links[via[v]];
    const pl = l.a === v ? l.pl.slice() : l.pl.slice().reverse();
    for (let k = pl.length - 1; k >= 1; --k) pts.push(pl[k]);
  }
  nodes.push(s);
  pts.push(graph.nodes[s].p);
  return { nodes: nodes.reverse().map((i) => graph.nodes[i].id), points: pts.reverse() };
}

function shortestPath(graph, s, t) {
  const n = graph.nodes.length;
  const dist = new Float64Array(n).fill(Infinity);
  const prev = new Int32Array(n).fill(-1), via = new Int32Array(n).fill(-1);
  const heap = [[0, s]];
  dist[s] = 0;
  while (heap.length) {
    const [d, u] = heapPop(heap);
    if (d > dist[u]) continue;
    if (u === t) break;
    for (const li of graph.adj[u]) {
      const l = graph.links[li];
      const v = l.a === u ? l.b : l.a;
      if (d + l.len < dist[v]) {
        dist[v] = d + l.len;
        prev[v] = u;
        via[v] = li;
        heapPush(heap, [dist[v], v]);
      }
    }
  }
  if (!isFinite(dist[t])) return null;
  return { length: dist[t], ...routeFromTree(graph, s, t, prev, via) };
}

// ---------- scene ----------
function setupScene() {
  S.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  S.renderer.setPixelRatio(window.devicePixelRatio);
  S.view = document.getElementById('view');
  S.view.prepend(S.renderer.domElement);
  S.scene = new THREE.Scene();
  S.scene.background = new THREE.Color(0xf4f4f0);
  S.scene.add(new THREE.AmbientLight(0xffffff, 1.0));
  S.groups = {};
  for (const s of S.data.storeys) {
    S.groups[s.index] = {};
    for (const k of LAYERS) {
      const g = new THREE.Group();
      g.name = `${k}_${s.index}`;
      S.scene.add(g);
      S.groups[s.index][k] = g;
    }
  }
  S.markers = new THREE.Group();
  S.scene.add(S.markers);
}

// Which cloud a point goes to: the plan hides the ceiling class and all above the storey's ceiling band.
// Coordinates relative to the page's origin from their 16-bit steps over the drawn points' extent.
function dequantise(q, offset, step) {
  const out = new Float32Array(q.length);
  for (let i = 0; i < q.length; i += 3) {
    out[i] = offset[0] + q[i] * step[0];
    out[i + 1] = offset[1] + q[i + 1] * step[1];
    out[i + 2] = offset[2] + q[i + 2] * step[2];
  }
  return out;
}

// Cloud of each point: 2 · storey + 1 for the ceiling class and all from the storey's ceiling band up (the plan
// hides those), 2 · storey for the rest.
function cloudKeys() {
  const { xyz, cls, st } = S.pts, n = st.length, keys = new Uint16Array(n);
  const cut = new Float64Array(256).fill(Infinity);
  for (const s of S.data.storeys) cut[s.index] = s.plan_cut_z - S.origin.z;
  for (let i = 0; i < n; ++i) keys[i] = 2 * st[i] + (cls[i] === CEILING || xyz[3 * i + 2] >= cut[st[i]] ? 1 : 0);
  return keys;
}

function makeClouds() {
  const d = S.data.points;
  S.pts = { xyz: dequantise(decode(d.xyz, Uint16Array), d.xyz_offset, d.xyz_step), room: decode(d.room, Uint16Array),
    cls: decode(d.cls, Uint8Array), st: decode(d.storey, Uint8Array) };
  const keys = cloudKeys(), counts = new Int32Array(512);
  for (let i = 0; i < keys.length; ++i) ++counts[keys[i]];
  const idx = [], fill = new Int32Array(512);
  counts.forEach((c, key) => { if (c) idx[key] = new Int32Array(c); });
  for (let i = 0; i < keys.length; ++i) idx[keys[i]][fill[keys[i]]++] = i;
  S.clouds = [];
  idx.forEach((ids, key) => {
    const storey = key >> 1;
    if (ids && S.groups[storey]) S.clouds.push(makeCloud(ids, storey, key & 1 ? 'ceilings' : 'points'));
  });
}

function makeCloud(ids, storey, layer) {
  const pos = new Float32Array(ids.length * 3), xyz = S.pts.xyz;
  for (let k = 0; k < ids.length; ++k) {
    const i = 3 * ids[k];
    pos[3 * k] = xyz[i];
    pos[3 * k + 1] = xyz[i + 1];
    pos[3 * k + 2] = xyz[i + 2];
  }
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geo.setAttribute('color', new THREE.BufferAttribute(new Uint8Array(ids.length * 3), 3, true));
  geo.computeBoundingSphere();
  const cloud = new THREE.Points(geo, new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true }));
  cloud.userData = { idx: ids, storey, layer };
  add(cloud, storey, layer);
  return cloud;
}

const bytes = (rgb) => rgb.map((v) => Math.round(v * 255));

// The colour of every point as a table lookup: by class code, room id or one of 64 height steps.
function colourTable(mode) {
  const { cls, room, xyz } = S.pts;
  if (mode === 'class') {
    const table = Array.from({ length: 256 }, (_, c) => bytes(CLASS_COLOURS[c] || CLASS_COLOURS[1]));
    return (i) => table[cls[i]];
  }
  if (mode === 'room') {
    const table = new Map();
    return (i) => {
      let c = table.get(room[i]);
      if (!c) table.set(room[i], (c = bytes(roomColour(room[i]).toArray())));
      return c;
    };
  }
  const steps = Array.from({ length: 64 }, (_, k) => bytes(new THREE.Color().setHSL(0.66 * (1 - k / 63), 0.8, 0.5).toArray()));
  const z0 = S.zmin - S.origin.z, span = Math.max(0.1, S.zmax - S.zmin);
  return (i) => steps[Math.round(Math.min(1, Math.max(0, (xyz[3 * i + 2] - z0) / span)) * 63)];
}

function colourPoints(mode) {
  S.colourMode = mode;
  const colour = colourTable(mode);
  for (const cloud of S.clouds) {
    const col = cloud.geometry.getAttribute('color'), arr = col.array, ids = cloud.userData.idx;
    for (let k = 0; k < ids.length; ++k) {
      const c = colour(ids[k]);
      arr[3 * k] = c[0];
      arr[3 * k + 1] = c[1];
      arr[3 * k + 2] = c[2];
    }
    col.needsUpdate = true;
  }
  drawLegend(mode);
  requestRender();
}

function makeWalls() {
  const side = overlayMat(THREE.MeshBasicMaterial, { color: 0x333344, opacity: 0.35, side: THREE.DoubleSide }, 'walls');
  const top = overlayMat(THREE.MeshBasicMaterial, { color: 0x202030, opacity: 0.95, side: THREE.DoubleSide }, 'walls');
  for (const w of S.data.walls) {
    if (!S.groups[w.storey]) continue;
    const a = S.P([w.a[0], w.a[1], w.z0]), b = S.P([w.b[0], w.b[1], w.z0]), h = w.z1 - w.z0;
    const up = (v) => v.clone().setZ(v.z + h);
    add(new THREE.Mesh(new THREE.BufferGeometry().setFromPoints([a, b, up(b), a, up(b), up(a)]), side), w.storey, 'walls');
    // The wall's footprint, as thick as the wall (8 cm at least): what the plan shows.
    const n = new THREE.Vector3(a.y - b.y, b.x - a.x, 0).normalize().multiplyScalar(Math.max(0.08, w.thickness || 0) / 2);
    const q = [a.clone().add(n), b.clone().add(n), b.clone().sub(n), a.clone().sub(n)].map((v) => v.setZ(v.z + 0.03));
    add(new THREE.Mesh(new THREE.BufferGeometry().setFromPoints([q[0], q[1], q[2], q[0], q[2], q[3]]), top), w.storey, 'walls');
  }
}

function ringShape(rings) {
  const v2 = (p) => new THREE.Vector2(p[0] - S.origin.x, p[1] - S.origin.y);
  const shape = new THREE.Shape(rings[0].map(v2));
  for (const h of rings.slice(1)) shape.holes.push(new THREE.Path(h.map(v2)));
  return shape;
}

function ringLine(ring, z, mat) {
  const pts = ring.map((p) => S.P([p[0], p[1], z]));
  return new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(pts), mat);
}

function makeRooms() {
  S.roomMeshes = new Map();
  for (const r of S.data.rooms) {
    S.roomMeshes.set(r.id, []);
    const mat = overlayMat(THREE.MeshBasicMaterial, { color: roomColour(r.id), opacity: 0.35, side: THREE.DoubleSide }, 'rooms');
    for (const [si, polys] of Object.entries(r.footprints)) {
      if (!S.groups[si]) continue;
      const z = S.storeyByIndex.get(Number(si)).floor_z;
      for (const poly of polys) {
        const m = new THREE.Mesh(new THREE.ShapeGeometry(ringShape(poly)), mat);
        m.position.z = z - S.origin.z + 0.02;
        m.userData = { room: r.id, storey: Number(si), rings: poly };
        S.roomMeshes.get(r.id).push(add(m, si, 'rooms'));
      }
      const lab = textSprite(`${r.name}\n${fmt1(r.area)} m²`, 0.5);
      lab.position.copy(S.P([r.centroid[0], r.centroid[1], z + 1.2]));
      add(lab, si, 'labels');
    }
  }
}

function storeyOfZ(z) {
  return S.data.storeys.reduce((best, s2) => (z >= s2.floor_z - 0.3 ? s2 : best), S.data.storeys[0]);
}

function makeDoors() {
  const mat = overlayMat(THREE.MeshBasicMaterial, { color: 0xcc22cc, side: THREE.DoubleSide }, 'doors');
  for (const d of S.data.doors) {
    const s = storeyOfZ(d.centre[2]);
    if (!s) continue;
    const m = new THREE.Mesh(new THREE.RingGeometry(d.width * 0.4, d.width / 2, 32), mat);
    m.position.copy(S.P([d.centre[0], d.centre[1], s.floor_z + 0.05]));
    add(m, s.index, 'doors');
  }
}

// The graph in a few draw calls: per storey, one set of line segments per kind of link, one instanced mesh per
// kind of node (drawn over the links' ends).
function makeGraph() {
  const data = S.data;
  S.graph = { nodes: data.nodes, links: data.links, adj: data.nodes.map(() => []) };
  data.links.forEach((l, i) => { S.graph.adj[l.a].push(i); S.graph.adj[l.b].push(i); });
  const colours = { plain: 0x1133dd, door: 0xcc22cc, stair: 0x119944 }, segs = {};
  for (const l of data.links) {
    const st = data.nodes[l.a].storey;
    const kind = l.via === 'stair' ? 'stair' : l.via && l.via !== 'shortcut' && l.via !== 'lattice' ? 'door' : 'plain';
    const list = (segs[`${st}/${kind}`] ||= []);
    for (let k = 1; k < l.pl.length; ++k) list.push(S.P([l.pl[k - 1][0], l.pl[k - 1][1], l.pl[k - 1][2] + 0.05]), S.P([l.pl[k][0], l.pl[k][1], l.pl[k][2] + 0.05]));
  }
  for (const [key, pts] of Object.entries(segs)) {
    const [st, kind] = key.split('/');
    if (S.groups[st]) add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts), overlayMat(THREE.LineBasicMaterial, { color: colours[kind] }, 'graph')), st, 'graph');
  }
  makeNodes();
}

function makeNodes() {
  const colours = { junction: 0xdd1111, door: 0xcc22cc, other: 0x222222 }, byKey = {};
  for (const n of S.data.nodes) (byKey[`${n.storey}/${colours[n.kind] ? n.kind : 'other'}`] ||= []).push(n);
  const geo = new THREE.SphereGeometry(0.06, 8, 6), m4 = new THREE.Matrix4();
  for (const [key, nodes] of Object.entries(byKey)) {
    const [st, kind] = key.split('/');
    if (!S.groups[st]) continue;
    const mesh = new THREE.InstancedMesh(geo, overlayMat(THREE.MeshBasicMaterial, { color: colours[kind] }, 'graph'), nodes.length);
    nodes.forEach((n, i) => mesh.setMatrixAt(i, m4.makeTranslation(S.P([n.p[0], n.p[1], n.p[2] + 0.05]))));
    add(mesh, st, 'graph').renderOrder = ORDER.graph + 0.5;
  }
}

// ---------- diagnostics ----------
function diagnostics() {
  const d = S.data.diagnostics || {};
  const doorLinks = S.data.links.map((l, i) => ({ ...l, index: i })).filter((l) => l.via === 'door');
  return { ...d, door_links: doorLinks };
}

function drawDiagnostics() {
  const d = diagnostics();
  const mat = (k, extra = {}) => overlayMat(k === 'line' ? THREE.LineBasicMaterial : THREE.MeshBasicMaterial, extra, 'diagnostics');
  const floor = (si) => S.storeyByIndex.get(Number(si))?.floor_z ?? 0;
  const endMat = mat('mesh', { color: DIAG.open_wall_ends.colour, side: THREE.DoubleSide });
  for (const e of d.open_wall_ends || []) {
    const m = new THREE.Mesh(new THREE.RingGeometry(0.14, 0.24, 24), endMat);
    m.position.copy(S.P([e.p[0], e.p[1], floor(e.storey) + 0.07]));
    if (S.groups[e.storey]) add(m, e.storey, 'diagnostics');
  }
  drawDiagnosticAreas(d, mat, floor);
  const linkMat = mat('line', { color: DIAG.door_links.colour }), dotMat = mat('mesh', { color: DIAG.door_links.colour });
  for (const l of d.door_links) {
    const st = S.data.nodes[l.a].storey;
    if (!S.groups[st]) continue;
    const pts = l.pl.map((p) => S.P([p[0], p[1], p[2] + 0.08]));
    add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), linkMat), st, 'diagnostics');
    const dot = new THREE.Mesh(new THREE.SphereGeometry(0.15, 12, 8), dotMat);
    dot.position.copy(pts[Math.floor(pts.length / 2)]);
    add(dot, st, 'diagnostics');
  }
}

function drawDiagnosticAreas(d, mat, floor) {
  const unseenMat = mat('mesh', { color: DIAG.unseen_floor.colour, opacity: 0.55, side: THREE.DoubleSide });
  for (const u of d.unseen_floor || []) {
    if (!S.groups[u.storey]) continue;
    for (const poly of u.polys) {
      const m = add(new THREE.Mesh(new THREE.ShapeGeometry(ringShape(poly)), unseenMat), u.storey, 'diagnostics');
      m.position.z = floor(u.storey) - S.origin.z + 0.04;
    }
  }
  const faceMat = mat('line', { color: DIAG.faces_only_walls.colour });
  for (const f of d.faces_only_walls || [])
    if (S.groups[f.storey]) for (const r of f.rings) add(ringLine(r, floor(f.storey) + 0.06, faceMat), f.storey, 'diagnostics');
  const roomMat = mat('line', { color: DIAG.rooms_only_volume.colour });
  for (const ro of d.rooms_only_volume || [])
    for (const m of S.roomMeshes.get(ro.room) || [])
      for (const r of m.userData.rings) add(ringLine(r, floor(m.userData.storey) + 0.06, roomMat), m.userData.storey, 'diagnostics');
}

// ---------- cameras and views ----------
function buildingBox() {
  const box = new THREE.Box3();
  for (const c of S.clouds) if (c.userData.layer === 'points') box.expandByObject(c);
  for (const g of Object.values(S.groups)) box.expandByObject(g.walls);
  if (box.isEmpty()) box.set(new THREE.Vector3(-5, -5, 0), new THREE.Vector3(5, 5, 3));
  return box;
}

function setupCameras() {
  const dom = S.renderer.domElement;
  S.cams = { plan: new THREE.OrthographicCamera(-1, 1, 1, -1, 0.05, 20000), '3d': new THREE.PerspectiveCamera(50, 1, 0.05, 5000) };
  S.cams['3d'].up.set(0, 0, 1);
  S.controls = { plan: new OrbitControls(S.cams.plan, dom), '3d': new OrbitControls(S.cams['3d'], dom) };
  Object.assign(S.controls.plan, { enableRotate: false, screenSpacePanning: true, zoomToCursor: true });
  S.controls.plan.mouseButtons = { LEFT: THREE.MOUSE.PAN, MIDDLE: THREE.MOUSE.DOLLY, RIGHT: THREE.MOUSE.PAN };
  for (const c of Object.values(S.controls)) c.addEventListener('change', requestRender);
  S.planHalf = 5;
}

// Plan: straight down on a box's centre, zoomed to hold it; 3D: from the south, about 40° up.
function frameBox(box) {
  const centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
  const aspect = S.renderer.domElement.clientWidth / Math.max(1, S.renderer.domElement.clientHeight);
  const half = Math.max(size.y / 2, size.x / 2 / aspect, 1) * 1.08;
  const pc = S.cams.plan, ctl = S.controls.plan;
  pc.zoom = S.planHalf / half;
  ctl.target.set(centre.x, centre.y, box.min.z);
  pc.position.set(centre.x, centre.y, box.max.z + 200);
  pc.updateProjectionMatrix();
  ctl.update();
  const span = Math.max(size.x, size.y, 2);
  const c3 = S.cams['3d'], ctl3 = S.controls['3d'];
  ctl3.target.copy(centre);
  c3.position.set(centre.x - span * 0.25, centre.y - span * 0.85, centre.z + span * 0.8);
  ctl3.update();
  requestRender();
}

function setView(mode) {
  S.mode = mode;
  for (const [k, c] of Object.entries(S.controls)) c.enabled = k === mode;
  for (const m of S.overlayMats) m.depthTest = mode !== 'plan' && m.userData.layer !== 'graph';
  for (const b of document.querySelectorAll('#view-mode button')) b.classList.toggle('on', b.dataset.mode === mode);
  document.getElementById('view-help').textContent = mode === 'plan' ? 'plan from above, ceilings cut away · drag: pan · wheel: zoom'
    : '3D · left drag: orbit · right drag: pan · wheel: zoom';
  applyVisibility();
}

function camera() { return S.cams[S.mode]; }

function resize() {
  const w = S.view.clientWidth, h = S.view.clientHeight, aspect = w / Math.max(1, h);
  S.renderer.setSize(w, h, false);
  Object.assign(S.cams.plan, { left: -S.planHalf * aspect, right: S.planHalf * aspect, top: S.planHalf, bottom: -S.planHalf });
  S.cams['3d'].aspect = aspect;
  for (const c of Object.values(S.cams)) c.updateProjectionMatrix();
  requestRender();
}

function render() {
  const t = performance.now();
  S.renderer.render(S.scene, camera());
  if (!window.indoormap.ready) {
    S.timings.push(['first frame', Math.round(performance.now() - t)]);
    window.indoormap.ready = true;
    window.indoormap.readyMs = performance.now();
  }
}

function requestRender() {
  if (S.pending || !S.renderer) return;
  S.pending = true;
  requestAnimationFrame(() => { S.pending = false; render(); });
}

// ---------- visibility: storeys one at a time or stacked, layers ----------
function storeyShown(index) { return S.storeyChoice === 'all' || Number(S.storeyChoice) === index; }

function applyVisibility() {
  for (const s of S.data.storeys)
    for (const k of LAYERS) {
      const layerOn = k === 'ceilings' ? S.mode === '3d' && S.layerOn.ceilings : S.layerOn[k];
      S.groups[s.index][k].visible = storeyShown(s.index) && layerOn;
    }
  requestRender();
}

function setupStoreys() {
  const sel = document.getElementById('storey-select');
  if (S.data.storeys.length > 1) sel.append(el('option', { value: 'all' }, 'all, stacked'));
  for (const s of S.data.storeys) sel.append(el('option', { value: String(s.index) }, `storey ${s.index} (floor ${fmt2(s.floor_z)} m)`));
  S.storeyChoice = S.data.storeys.length ? String(S.data.storeys[0].index) : 'all';
  sel.value = S.storeyChoice;
  sel.addEventListener('change', () => setStorey(sel.value));
}

function setStorey(choice) {
  S.storeyChoice = String(choice);
  document.getElementById('storey-select').value = S.storeyChoice;
  applyVisibility();
}

function setupLayers() {
  S.layerOn = {};
  const div = document.getElementById('layers');
  for (const k of LAYERS) {
    S.layerOn[k] = k !== 'ceilings' && k !== 'diagnostics';
    const cb = el('input', { type: 'checkbox', id: `layer-${k}` });
    cb.checked = S.layerOn[k];
    cb.addEventListener('change', () => setLayer(k, cb.checked));
    div.append(cb, el('label', { for: `layer-${k}` }, ` ${LAYER_LABELS[k] || k}`), el('br'));
  }
}

function setLayer(k, on) {
  S.layerOn[k] = on;
  for (const cb of document.querySelectorAll(`#layer-${k}, .diag-toggle`)) if (cb.id === `layer-${k}` || k === 'diagnostics') cb.checked = on;
  applyVisibility();
}

// ---------- panel ----------
function drawLegend(mode) {
  const legend = document.getElementById('legend');
  legend.textContent = '';
  if (mode === 'class') {
    for (const [code, name] of Object.entries(CLASS_NAMES)) {
      const item = legendItem(new THREE.Color(...CLASS_COLOURS[code]), name);
      item.dataset.class = code;
      item.title = `class code ${code}`;
      legend.append(item);
    }
  } else if (mode === 'room') {
    legend.append(legendItem(roomColour(0), 'no room'), el('span', {}, 'other colours: the rooms in the table'));
  } else {
    legend.append(el('span', {}, `${fmt2(S.zmin)} m`), el('span', { class: 'ramp' }), el('span', {}, `${fmt2(S.zmax)} m`));
  }
}

function summaryRow(table, label, value, key) {
  const tr = el('tr');
  if (key) tr.dataset.key = key;
  tr.append(el('th', {}, label), el('td', {}, value));
  table.appendChild(tr);
  return tr;
}

function drawSummary() {
  const d = S.data, sum = d.summary || {}, t = document.getElementById('summary');
  const wallLen = d.walls.reduce((a, w) => a + w.length, 0), area = d.rooms.reduce((a, r) => a + r.area, 0);
  const total = d.points.total ?? sum.points ?? d.points.count;
  summaryRow(t, 'Points', `${fmtInt(total)} · ${d.points.count === total ? 'all' : fmtInt(d.points.count)} drawn`, 'points');
  if (sum.scans !== undefined) summaryRow(t, 'Scans', fmtInt(sum.scans), 'scans');
  summaryRow(t, 'Storeys', fmtInt(d.storeys.length), 'storeys');
  summaryRow(t, 'Walls', `${fmtInt(d.walls.length)} · ${fmt1(wallLen)} m long`, 'walls');
  summaryRow(t, 'Rooms', `${fmtInt(d.rooms.length)} · ${fmt1(area)} m² floor`, 'rooms');
  summaryRow(t, 'Doors', fmtInt(d.doors.length), 'doors');
  summaryRow(t, 'Navigation graph', `${fmtInt(d.nodes.length)} nodes · ${fmtInt(d.links.length)} links`, 'graph');
  if (sum.seconds_before_report !== undefined) summaryRow(t, 'Run time (before the report)', `${fmt1(sum.seconds_before_report)} s`, 'time');
  drawDiagnosticSummary(t);
}

function diagnosticValue(key, items) {
  if (items === null || items === undefined) return 'not available';
  if (key === 'unseen_floor') return `${fmtInt(items.length)} · ${fmt1(items.reduce((a, u) => a + u.area, 0))} m²`;
  return fmtInt(items.length);
}

function drawDiagnosticSummary(t) {
  const head = el('tr', { class: 'diag-head' });
  const th = el('th', { colspan: '2' });
  const cb = el('input', { type: 'checkbox', class: 'diag-toggle', id: 'diag-toggle' });
  cb.addEventListener('change', () => setLayer('diagnostics', cb.checked));
  th.append(el('br'), cb, el('label', { for: 'diag-toggle' }, ' Where the result is uncertain (show in view)'));
  head.append(th);
  t.appendChild(head);
  const d = diagnostics();
  for (const [key, def] of Object.entries(DIAG)) {
    const tr = summaryRow(t, '', diagnosticValue(key, d[key]), key);
    tr.classList.add('diag');
    tr.firstChild.append(legendItem(def.colour, def.label));
    tr.title = def.what;
  }
}

function drawRoomsTable() {
  const body = document.querySelector('#rooms-table tbody');
  for (const r of S.data.rooms) {
    const tr = el('tr', { 'data-room': String(r.id) });
    const name = el('td');
    name.append(swatch(roomColour(r.id)), r.name);
    tr.append(name, el('td', {}, r.storeys.join(', ')), el('td', {}, fmt1(r.area)), el('td', {}, fmt1(r.volume)), el('td', {}, String(r.doors ?? 0)));
    tr.addEventListener('click', () => selectRoom(r.id, true));
    body.appendChild(tr);
  }
  document.getElementById('room-count').textContent = String(S.data.rooms.length);
}

function fmtBytes(b) {
  if (b === null || b === undefined) return '';
  if (b < 1024) return `${b} B`;
  return b < 1048576 ? `${fmt1(b / 1024)} kB` : `${fmt1(b / 1048576)} MB`;
}

function drawFiles() {
  const ul = document.getElementById('files');
  for (const f of S.data.files || []) {
    const li = el('li');
    li.append(el('a', { href: encodeURIComponent(f.name) }, f.name), ` ${fmtBytes(f.bytes)}`);
    if (f.what) li.append(el('div', { class: 'what' }, `${f.what}${f.opens ? ` — opens in ${f.opens}` : ''}`));
    ul.appendChild(li);
  }
  if (!ul.children.length) ul.append(el('li', {}, 'no file list (the report was written on its own)'));
}

// ---------- rooms: select, highlight, frame ----------
function roomBox(id) {
  const box = new THREE.Box3();
  for (const m of S.roomMeshes.get(id) || []) if (storeyShown(m.userData.storey)) box.expandByObject(m);
  return box;
}

function selectRoom(id, frame) {
  S.selected = id;
  const r = S.data.rooms.find((x) => x.id === id);
  if (r && frame && !r.storeys.some((s) => storeyShown(s))) setStorey(r.storeys[0]);
  for (const [rid, meshes] of S.roomMeshes)
    for (const m of meshes) m.material.opacity = id === null ? 0.35 : rid === id ? 0.7 : 0.12;
  S.highlight?.removeFromParent();
  S.highlight = new THREE.Group();
  const mat = overlayMat(THREE.LineBasicMaterial, { color: 0xffb000, depthTest: S.mode !== 'plan' }, 'rooms');
  for (const m of S.roomMeshes.get(id) || [])
    for (const ring of m.userData.rings) S.highlight.add(ringLine(ring, S.storeyByIndex.get(m.userData.storey).floor_z + 0.05, mat));
  S.highlight.renderOrder = ORDER.walls;
  S.highlight.traverse((o) => { o.renderOrder = ORDER.walls; });
  S.scene.add(S.highlight);
  for (const tr of document.querySelectorAll('#rooms-table tbody tr')) tr.classList.toggle('selected', Number(tr.dataset.room) === id);
  document.querySelector(`#rooms-table tr[data-room="${id}"]`)?.scrollIntoView({ block: 'nearest' });
  if (r) setInfo(`${r.name}: ${fmt1(r.area)} m², ${fmt1(r.volume)} m³, ${r.doors ?? 0} doors, storey ${r.storeys.join(', ')}`);
  if (frame && r) frameRoom(id);
  requestRender();
}

function frameRoom(id) {
  const box = roomBox(id);
  if (box.isEmpty()) return;
  box.expandByScalar(0.8);
  const keep3d = { pos: S.cams['3d'].position.clone(), target: S.controls['3d'].target.clone() };
  frameBox(box);
  if (S.mode === '3d') {
    // 3D: keep the direction looked from, move to the room.
    const dir = keep3d.pos.sub(keep3d.target).normalize();
    const centre = box.getCenter(new THREE.Vector3()), span = box.getSize(new THREE.Vector3()).length();
    S.controls['3d'].target.copy(centre);
    S.cams['3d'].position.copy(centre).addScaledVector(dir, span * 1.3);
    S.controls['3d'].update();
  }
}

// ---------- clicks: select, route, measure ----------
function setInfo(text) { document.getElementById('tool-info').textContent = text; }

function setTool(tool) {
  S.tool = tool;
  S.picks = [];
  S.markers.clear();
  for (const b of document.querySelectorAll('#tools button')) b.classList.toggle('on', b.dataset.tool === tool);
  setInfo({ select: 'click a room in the view, or a row of the table', route: 'click a start and a goal on a floor',
    measure: 'click two points of the cloud' }[tool]);
  requestRender();
}

function rayAt(clientX, clientY) {
  const rect = S.renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  const ray = new THREE.Raycaster();
  camera().updateMatrixWorld();
  ray.setFromCamera(ndc, camera());
  return { ray, rect };
}

function visibleRooms() {
  const t = [];
  for (const s of S.data.storeys) if (storeyShown(s.index)) t.push(...S.groups[s.index].rooms.children);
  return t;
}

// The floor under the cursor: a room footprint, else the lowest visible storey's floor plane.
function floorAt(ray) {
  const hit = ray.intersectObjects(visibleRooms(), false)[0];
  if (hit) return hit.point;
  const s = S.data.storeys.find((s2) => storeyShown(s2.index));
  const p = new THREE.Vector3();
  if (!s || !ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 0, 1), -(s.floor_z - S.origin.z)), p)) return null;
  return p;
}

function worldOf(v) { return [v.x + S.origin.x, v.y + S.origin.y, v.z + S.origin.z]; }

function marker(p, colour) {
  const mk = new THREE.Mesh(new THREE.SphereGeometry(0.08, 12, 8), overlayMat(THREE.MeshBasicMaterial, { color: colour, depthTest: false }, 'markers'));
  mk.position.copy(p);
  mk.renderOrder = ORDER.markers;
  S.markers.add(mk);
}

function onClick(ev) {
  if (S.downAt && Math.hypot(ev.clientX - S.downAt[0], ev.clientY - S.downAt[1]) > 4) return;  // a drag, not a click
  const { ray, rect } = rayAt(ev.clientX, ev.clientY);
  if (S.tool === 'select') {
    const hit = ray.intersectObjects(visibleRooms(), false)[0];
    selectRoom(hit ? hit.object.userData.room : null, false);
  } else if (S.tool === 'route') routeClick(ray);
  else measureClick(ray, rect);
}

function routeClick(ray) {
  const p = floorAt(ray);
  if (!p) return;
  S.picks.push(worldOf(p));
  marker(p, S.picks.length === 1 ? 0x00aa00 : 0xdd0000);
  if (S.picks.length === 2) {
    drawRoute(S.picks[0], S.picks[1]);
    S.picks = [];
    setTimeout(() => { S.markers.clear(); requestRender(); }, 1500);
  } else setInfo('click the goal');
  requestRender();
}

function nearestNode(p) {
  let best = -1, bd = Infinity;
  S.graph.nodes.forEach((n, i) => {
    if (!storeyShown(n.storey)) return;
    const d = (n.p[0] - p[0]) ** 2 + (n.p[1] - p[1]) ** 2 + 4 * (n.p[2] - p[2]) ** 2;
    if (d < bd) { bd = d; best = i; }
  });
  return best;
}

function drawRoute(from, to) {
  S.routeObj?.removeFromParent();
  S.routeObj = null;
  const s = nearestNode(from), t = nearestNode(to);
  if (s < 0 || t < 0) return null;
  const r = shortestPath(S.graph, s, t);
  if (!r) { setInfo('no route between these points'); return null; }
  const pts = r.points.map((p) => S.P([p[0], p[1], p[2] + 0.15]));
  if (pts.length >= 2) {
    const curve = new THREE.CatmullRomCurve3(pts, false, 'catmullrom', 0);
    S.routeObj = new THREE.Mesh(new THREE.TubeGeometry(curve, Math.max(8, pts.length * 2), 0.07, 6, false),
      overlayMat(THREE.MeshBasicMaterial, { color: 0xff2200, depthTest: S.mode !== 'plan' }, 'route'));
    S.routeObj.name = 'route';
    S.routeObj.renderOrder = ORDER.route;
    S.scene.add(S.routeObj);
  }
  setInfo(`route: ${r.length.toFixed(2)} m over ${r.nodes.length} nodes`);
  requestRender();
  return r;
}

// The drawn point nearest the cursor's ray (within 6 pixels), ties to the one nearer the eye.
function pickPoint(ray, rect) {
  const cam = camera();
  const worldPerPx = cam.isOrthographicCamera ? (cam.top - cam.bottom) / cam.zoom / rect.height
    : 2 * Math.tan((cam.fov * Math.PI) / 360) * cam.position.distanceTo(S.controls['3d'].target) / rect.height;
  ray.params.Points.threshold = 6 * worldPerPx;
  const targets = S.clouds.filter((c) => c.parent.visible);
  const hits = ray.intersectObjects(targets, false);
  hits.sort((a, b) => a.distanceToRay - b.distanceToRay || a.distance - b.distance);
  return hits[0] ? hits[0].point.clone() : null;
}

function measureClick(ray, rect) {
  const p = pickPoint(ray, rect);
  if (!p) { setInfo('no point there: click on a point of the cloud'); return; }
  if (S.picks.length === 2) { S.picks = []; S.markers.clear(); }
  S.picks.push(p);
  marker(p, S.picks.length === 1 ? 0x0088ff : 0x0044aa);
  if (S.picks.length === 2) showMeasure(S.picks[0], S.picks[1]);
  else setInfo('click the second point');
  requestRender();
}

function showMeasure(a, b) {
  const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([a, b]), overlayMat(THREE.LineBasicMaterial, { color: 0x0044aa, depthTest: false }, 'markers'));
  line.renderOrder = ORDER.markers;
  S.markers.add(line);
  const dist = a.distanceTo(b), dz = b.z - a.z, horiz = Math.hypot(b.x - a.x, b.y - a.y);
  S.measure = { a: worldOf(a), b: worldOf(b), distance: dist, dz, horizontal: horiz };
  setInfo(`distance ${fmt2(dist)} m · height difference ${dz >= 0 ? '+' : '−'}${fmt2(Math.abs(dz))} m · horizontal ${fmt2(horiz)} m`);
}

// ---------- wiring ----------
function setupPanel() {
  drawSummary();
  setupStoreys();
  setupLayers();
  drawRoomsTable();
  drawFiles();
  document.getElementById('colour').addEventListener('change', (e) => colourPoints(e.target.value));
  for (const b of document.querySelectorAll('#view-mode button')) b.addEventListener('click', () => setView(b.dataset.mode));
  for (const b of document.querySelectorAll('#tools button')) b.addEventListener('click', () => setTool(b.dataset.tool));
  const dom = S.renderer.domElement;
  dom.addEventListener('pointerdown', (ev) => { S.downAt = [ev.clientX, ev.clientY]; });
  dom.addEventListener('click', onClick);
  window.addEventListener('resize', resize);
}

// For scripts and tests: the page's state, and the tools called in world coordinates.
function exposeApi() {
  window.indoormap = {
    ready: false, data: S.data, rooms: S.data.rooms.length, nodes: S.data.nodes.length, links: S.data.links.length,
    route: (from, to) => drawRoute(from, to),
    routeDrawn: () => S.routeObj !== null && S.routeObj !== undefined,
    setColour: (mode) => colourPoints(mode),
    view: () => S.mode, setView, setStorey, setTool, setLayer, selectRoom: (id) => selectRoom(id, true),
    selected: () => S.selected ?? null,
    timings: () => S.timings,
    frameAll: () => frameBox(buildingBox()),
    measured: () => S.measure ?? null,
    toScreen: (p) => toScreen(p),
    drawn: () => drawnPoints(),
    pixel: (x, y) => pixelAt(x, y),
    roomOpacity: (id) => S.roomMeshes.get(id)?.[0]?.material.opacity,
    layerVisible: (layer, storey) => S.groups[storey][layer].visible,
    storeyVisible: (storey) => storeyShown(storey),
  };
}

function toScreen(p) {
  camera().updateMatrixWorld();
  const v = S.P(p).project(camera());
  const rect = S.renderer.domElement.getBoundingClientRect();
  return [rect.left + ((v.x + 1) / 2) * rect.width, rect.top + ((1 - v.y) / 2) * rect.height];
}

// The points drawn now (visible clouds), in world coordinates with their class.
function drawnPoints() {
  const out = [];
  for (const c of S.clouds) {
    if (!c.parent.visible) continue;
    for (const i of c.userData.idx) out.push([S.pts.xyz[3 * i] + S.origin.x, S.pts.xyz[3 * i + 1] + S.origin.y, S.pts.xyz[3 * i + 2] + S.origin.z, S.pts.cls[i]]);
  }
  return out;
}

function pixelAt(clientX, clientY) {
  render();
  const gl = S.renderer.getContext(), rect = S.renderer.domElement.getBoundingClientRect(), dpr = S.renderer.getPixelRatio();
  const px = new Uint8Array(4);
  gl.readPixels(Math.round((clientX - rect.left) * dpr), Math.round((rect.bottom - clientY) * dpr), 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return Array.from(px.slice(0, 3));
}

function main() {
  const t0 = performance.now();
  S.data = JSON.parse(document.getElementById('indoormap-data').textContent);
  S.timings = [['parse', Math.round(performance.now() - t0)]];
  S.overlayMats = [];
  S.origin = new THREE.Vector3(...S.data.origin);
  S.P = (p) => new THREE.Vector3(p[0] - S.origin.x, p[1] - S.origin.y, (p[2] ?? 0) - S.origin.z);
  S.storeyByIndex = new Map(S.data.storeys.map((s) => [s.index, s]));
  const st = S.data.storeys;
  S.zmin = st.length ? st[0].floor_z : 0;
  S.zmax = st.length ? st[st.length - 1].ceiling_z : 3;
  exposeApi();
  const steps = [setupScene, makeClouds, makeWalls, makeRooms, makeDoors, makeGraph, drawDiagnostics, setupCameras, setupPanel,
    () => colourPoints('class'), () => setView('plan'), () => setTool('select'), resize, () => frameBox(buildingBox())];
  for (const f of steps) {
    const t = performance.now();
    f();
    S.timings.push([f.name || 'view', Math.round(performance.now() - t)]);
  }
}

try {
  main();
} catch (e) {
  document.getElementById('error').textContent = `error: ${e.message}`;
  throw e;
}
