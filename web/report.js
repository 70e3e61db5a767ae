// The report.html viewer: reads the building from the page's JSON block (written by indoormap) and shows the
// points, walls, rooms, doors and navigation graph in 3D, with storey toggles and click-two-points routing.
// Bundled with three.js into one script at build time (web/package.json), so the page needs no network.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const CLASS_COLOURS = {
  1: [0.6, 0.6, 0.6], 64: [0.75, 0.7, 0.55], 65: [0.7, 0.8, 0.95], 66: [0.25, 0.25, 0.3],
  67: [0.85, 0.2, 0.85], 68: [0.95, 0.55, 0.15], 69: [0.2, 0.7, 0.3],
};
const CLASS_NAMES = { 1: 'unclassified', 64: 'floor', 65: 'ceiling', 66: 'wall', 67: 'door', 68: 'object', 69: 'stair' };

function roomColour(id) {
  if (id <= 0) return new THREE.Color(0.7, 0.7, 0.7);
  const c = new THREE.Color();
  c.setHSL(((id * 0.618034) % 1 + 1) % 1, 0.65, 0.5);
  return c;
}

function decode(b64, Type) {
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

function label(text, scale) {
  const lines = text.split('\n');
  const c = document.createElement('canvas');
  const ctx = c.getContext('2d');
  const fs = 40;
  ctx.font = `bold ${fs}px sans-serif`;
  const w = Math.max(...lines.map((l) => ctx.measureText(l).width)) + 16;
  c.width = Math.ceil(w);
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
  s.renderOrder = 10;
  return s;
}

// Dijkstra over the navigation graph (a binary heap keeps it fast for thousands of nodes).
function shortestPath(graph, s, t) {
  const n = graph.nodes.length;
  const dist = new Float64Array(n).fill(Infinity);
  const prev = new Int32Array(n).fill(-1);
  const via = new Int32Array(n).fill(-1);
  const heap = [[0, s]];
  dist[s] = 0;
  const push = (item) => {
    heap.push(item);
    let i = heap.length - 1;
    while (i > 0) {
      const p = (i - 1) >> 1;
      if (heap[p][0] <= heap[i][0]) break;
      [heap[p], heap[i]] = [heap[i], heap[p]];
      i = p;
    }
  };
  const pop = () => {
    const top = heap[0];
    const last = heap.pop();
    if (heap.length) {
      heap[0] = last;
      let i = 0;
      for (;;) {
        const l = 2 * i + 1, r = l + 1;
        let m = i;
        if (l < heap.length && heap[l][0] < heap[m][0]) m = l;
        if (r < heap.length && heap[r][0] < heap[m][0]) m = r;
        if (m === i) break;
        [heap[m], heap[i]] = [heap[i], heap[m]];
        i = m;
      }
    }
    return top;
  };
  while (heap.length) {
    const [d, u] = pop();
    if (d > dist[u]) continue;
    if (u === t) break;
    for (const li of graph.adj[u]) {
      const l = graph.links[li];
      const v = l.a === u ? l.b : l.a;
      const nd = d + l.len;
      if (nd < dist[v]) {
        dist[v] = nd;
        prev[v] = u;
        via[v] = li;
        push([nd, v]);
      }
    }
  }
  if (!isFinite(dist[t])) return null;
  const pts = [];
  const nodes = [];
  for (let v = t; v !== s; v = prev[v]) {
    nodes.push(v);
    const l = graph.links[via[v]];
    const pl = l.a === v ? l.pl.slice() : l.pl.slice().reverse();
    for (let k = pl.length - 1; k >= 1; --k) pts.push(pl[k]);
  }
  nodes.push(s);
  pts.push(graph.nodes[s].p);
  return { length: dist[t], nodes: nodes.reverse().map((i) => graph.nodes[i].id), points: pts.reverse() };
}

function main() {
  const data = JSON.parse(document.getElementById('indoormap-data').textContent);
  const origin = new THREE.Vector3(...data.origin);
  const P = (p) => new THREE.Vector3(p[0] - origin.x, p[1] - origin.y, (p[2] ?? 0) - origin.z);

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  const view = document.getElementById('view');
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f0);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 5000);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, renderer.domElement);
  scene.add(new THREE.AmbientLight(0xffffff, 1.0));

  const storeys = data.storeys;
  const groups = {};  // per storey: { points, walls, rooms, doors, graph, labels, ground }
  const layerNames = ['points', 'walls', 'rooms', 'doors', 'graph', 'labels'];
  for (const s of storeys) {
    groups[s.index] = {};
    for (const k of layerNames) {
      const g = new THREE.Group();
      g.name = `${k}_${s.index}`;
      scene.add(g);
      groups[s.index][k] = g;
    }
  }

  // Points: one cloud per storey, coloured by room, class or height.
  const pts = data.points;
  const xyz = decode(pts.xyz, Float32Array), room = decode(pts.room, Int32Array), cls = decode(pts.cls, Uint8Array),
    st = decode(pts.storey, Uint8Array);
  const clouds = [];
  for (const s of storeys) {
    const idx = [];
    for (let i = 0; i < st.length; ++i) if (st[i] === s.index) idx.push(i);
    const pos = new Float32Array(idx.length * 3);
    idx.forEach((i, k) => pos.set(xyz.subarray(3 * i, 3 * i + 3), 3 * k));
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    geo.setAttribute('color', new THREE.BufferAttribute(new Float32Array(idx.length * 3), 3));
    const cloud = new THREE.Points(geo, new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true }));
    cloud.userData.idx = idx;
    groups[s.index].points.add(cloud);
    clouds.push(cloud);
  }
  const zmin = storeys.length ? storeys[0].floor_z : 0, zmax = storeys.length ? storeys[storeys.length - 1].ceiling_z : 3;
  // Colours per room id and per height bin, computed once (a Color per point would stall big clouds).
  const roomRgb = new Map();
  const heightRgb = Array.from({ length: 64 }, (_, k) => new THREE.Color().setHSL(0.66 * (1 - k / 63), 0.8, 0.5).toArray());
  function colourPoints(mode) {
    for (const cloud of clouds) {
      const col = cloud.geometry.getAttribute('color');
      const arr = col.array;
      cloud.userData.idx.forEach((i, k) => {
        let c;
        if (mode === 'room') {
          c = roomRgb.get(room[i]);
          if (!c) roomRgb.set(room[i], (c = roomColour(room[i]).toArray()));
        } else if (mode === 'class') c = CLASS_COLOURS[cls[i]] || CLASS_COLOURS[1];
        else {
          const t = Math.min(1, Math.max(0, (xyz[3 * i + 2] + origin.z - zmin) / Math.max(0.1, zmax - zmin)));
          c = heightRgb[Math.round(t * 63)];
        }
        arr[3 * k] = c[0];
        arr[3 * k + 1] = c[1];
        arr[3 * k + 2] = c[2];
      });
      col.needsUpdate = true;
    }
  }
  colourPoints('room');

  // Walls: vertical quads from the floor to the ceiling.
  const wallMat = new THREE.MeshBasicMaterial({ color: 0x333344, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false });
  const wallEdge = new THREE.LineBasicMaterial({ color: 0x111122 });
  for (const w of data.walls) {
    const g = groups[w.storey];
    if (!g) continue;
    const a = P([w.a[0], w.a[1], w.z0]), b = P([w.b[0], w.b[1], w.z0]);
    const h = w.z1 - w.z0;
    const geo = new THREE.BufferGeometry().setFromPoints([a, b, b.clone().setZ(b.z + h), a, b.clone().setZ(b.z + h), a.clone().setZ(a.z + h)]);
    g.walls.add(new THREE.Mesh(geo, wallMat));
    g.walls.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints([a, b]), wallEdge));
  }

  // Rooms: footprints at the floor, labelled with name and area.
  const roomList = document.getElementById('rooms');
  for (const r of data.rooms) {
    for (const [si, polys] of Object.entries(r.footprints)) {
      const g = groups[si];
      if (!g) continue;
      const z = storeys.find((s) => s.index === Number(si)).floor_z;
      for (const poly of polys) {
        const shape = new THREE.Shape(poly[0].map((p) => new THREE.Vector2(p[0] - origin.x, p[1] - origin.y)));
        for (const h of poly.slice(1)) shape.holes.push(new THREE.Path(h.map((p) => new THREE.Vector2(p[0] - origin.x, p[1] - origin.y))));
        const m = new THREE.Mesh(new THREE.ShapeGeometry(shape),
          new THREE.MeshBasicMaterial({ color: roomColour(r.id), transparent: true, opacity: 0.45, side: THREE.DoubleSide, depthWrite: false }));
        m.position.z = z - origin.z + 0.02;
        m.userData = { room: r.id, storey: Number(si) };
        g.rooms.add(m);
      }
      const lab = label(`${r.name}\n${r.area.toFixed(1)} m²`, 0.6);
      lab.position.copy(P([r.centroid[0], r.centroid[1], z + 1.2]));
      g.labels.add(lab);
    }
    const li = el('li', { 'data-room': r.id });
    const sw = el('span', { class: 'swatch' });
    sw.style.background = `#${roomColour(r.id).getHexString()}`;
    li.append(sw, `${r.name}: ${r.area.toFixed(1)} m², ${r.volume.toFixed(1)} m³`);
    roomList.appendChild(li);
  }
  document.getElementById('room-count').textContent = String(data.rooms.length);

  // Doors.
  for (const d of data.doors) {
    const s = storeys.reduce((best, s2) => (d.centre[2] >= s2.floor_z - 0.3 ? s2 : best), storeys[0]);
    if (!s) continue;
    const m = new THREE.Mesh(new THREE.CylinderGeometry(d.width / 2, d.width / 2, 0.05, 24), new THREE.MeshBasicMaterial({ color: 0xcc22cc }));
    m.rotation.x = Math.PI / 2;
    m.position.copy(P([d.centre[0], d.centre[1], s.floor_z + 0.05]));
    groups[s.index].doors.add(m);
  }

  // Navigation graph.
  const graph = { nodes: data.nodes, links: data.links, adj: data.nodes.map(() => []) };
  data.links.forEach((l, i) => {
    graph.adj[l.a].push(i);
    graph.adj[l.b].push(i);
  });
  const linkMat = new THREE.LineBasicMaterial({ color: 0x1133dd }), doorLinkMat = new THREE.LineBasicMaterial({ color: 0xcc22cc }),
    stairLinkMat = new THREE.LineBasicMaterial({ color: 0x119944 });
  for (const l of data.links) {
    const g = groups[data.nodes[l.a].storey];
    if (!g) continue;
    const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(l.pl.map((p) => P([p[0], p[1], p[2] + 0.05]))),
      l.via === 'stair' ? stairLinkMat : l.via && l.via !== 'shortcut' && l.via !== 'lattice' ? doorLinkMat : linkMat);
    g.graph.add(line);
  }
  const nodeGeo = new THREE.SphereGeometry(0.06, 8, 6);
  const nodeMat = { junction: new THREE.MeshBasicMaterial({ color: 0xdd1111 }), door: new THREE.MeshBasicMaterial({ color: 0xcc22cc }),
    other: new THREE.MeshBasicMaterial({ color: 0x222222 }) };
  for (const n of data.nodes) {
    const g = groups[n.storey];
    if (!g) continue;
    const m = new THREE.Mesh(nodeGeo, nodeMat[n.kind] || nodeMat.other);
    m.position.copy(P([n.p[0], n.p[1], n.p[2] + 0.05]));
    g.graph.add(m);
  }

  // Panel: summary, storeys, layers, colouring.
  const sum = document.getElementById('summary');
  for (const [k, v] of Object.entries(data.summary || {})) {
    const tr = el('tr');
    tr.append(el('th', {}, k), el('td', {}, typeof v === 'number' ? String(Math.round(v * 1000) / 1000) : String(v)));
    sum.appendChild(tr);
  }
  const visible = { storey: {}, layer: {} };
  function applyVisibility() {
    for (const s of storeys)
      for (const k of layerNames) groups[s.index][k].visible = visible.storey[s.index] && visible.layer[k];
  }
  const stDiv = document.getElementById('storeys');
  for (const s of storeys) {
    visible.storey[s.index] = true;
    const cb = el('input', { type: 'checkbox', id: `storey-${s.index}` });
    cb.checked = true;
    cb.addEventListener('change', () => { visible.storey[s.index] = cb.checked; applyVisibility(); });
    const lab = el('label', { for: `storey-${s.index}` }, ` storey ${s.index} (floor ${s.floor_z.toFixed(2)} m)`);
    stDiv.append(cb, lab, el('br'));
  }
  const lyDiv = document.getElementById('layers');
  for (const k of layerNames) {
    visible.layer[k] = true;
    const cb = el('input', { type: 'checkbox', id: `layer-${k}` });
    cb.checked = true;
    cb.addEventListener('change', () => { visible.layer[k] = cb.checked; applyVisibility(); });
    lyDiv.append(cb, el('label', { for: `layer-${k}` }, ` ${k}`), el('br'));
  }
  document.getElementById('colour').addEventListener('change', (e) => colourPoints(e.target.value));
  const legend = document.getElementById('legend');
  for (const [code, name] of Object.entries(CLASS_NAMES)) {
    const sw = el('span', { class: 'swatch' });
    sw.style.background = `#${new THREE.Color(...CLASS_COLOURS[code]).getHexString()}`;
    legend.append(sw, ` ${name} (${code}) `);
  }
  applyVisibility();

  // Camera over the building.
  const box = new THREE.Box3();
  for (const c of clouds) box.expandByObject(c);
  if (box.isEmpty()) box.set(new THREE.Vector3(-5, -5, 0), new THREE.Vector3(5, 5, 3));
  const centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
  const span = Math.max(size.x, size.y, 1);
  camera.position.set(centre.x, centre.y - span * 0.35, centre.z + span * 1.15);
  controls.target.copy(centre);
  controls.update();

  // Routing: click two points on a visible floor; the route between the nearest graph nodes is drawn.
  const routeInfo = document.getElementById('route-info');
  let routeObj = null, picks = [];
  const markers = new THREE.Group();
  scene.add(markers);
  function nearestNode(p) {
    let best = -1, bd = Infinity;
    graph.nodes.forEach((n, i) => {
      if (!visible.storey[n.storey]) return;
      const d = (n.p[0] - p[0]) ** 2 + (n.p[1] - p[1]) ** 2 + 4 * (n.p[2] - p[2]) ** 2;
      if (d < bd) { bd = d; best = i; }
    });
    return best;
  }
  function drawRoute(from, to) {
    if (routeObj) { scene.remove(routeObj); routeObj = null; }
    const s = nearestNode(from), t = nearestNode(to);
    if (s < 0 || t < 0) return null;
    const r = shortestPath(graph, s, t);
    if (!r) { routeInfo.textContent = 'no route between these points'; return null; }
    const pts = r.points.map((p) => P([p[0], p[1], p[2] + 0.15]));
    if (pts.length >= 2) {
      const curve = new THREE.CatmullRomCurve3(pts, false, 'catmullrom', 0);
      routeObj = new THREE.Mesh(new THREE.TubeGeometry(curve, Math.max(8, pts.length * 2), 0.07, 6, false), new THREE.MeshBasicMaterial({ color: 0xff2200 }));
      routeObj.name = 'route';
      scene.add(routeObj);
    }
    routeInfo.textContent = `route: ${r.length.toFixed(2)} m over ${r.nodes.length} nodes`;
    return r;
  }
  const ray = new THREE.Raycaster();
  renderer.domElement.addEventListener('click', (ev) => {
    const rect = renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((ev.clientX - rect.left) / rect.width) * 2 - 1, -((ev.clientY - rect.top) / rect.height) * 2 + 1);
    ray.setFromCamera(ndc, camera);
    // The nearest visible storey floor under the cursor (room footprints first, else the floor plane).
    const targets = [];
    for (const s of storeys) if (visible.storey[s.index]) targets.push(...groups[s.index].rooms.children);
    const hit = ray.intersectObjects(targets, false)[0];
    let p;
    if (hit) p = hit.point;
    else {
      const s = storeys.find((s2) => visible.storey[s2.index]);
      if (!s) return;
      p = new THREE.Vector3();
      if (!ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 0, 1), -(s.floor_z - origin.z)), p)) return;
    }
    const w = [p.x + origin.x, p.y + origin.y, p.z + origin.z];
    picks.push(w);
    const mk = new THREE.Mesh(new THREE.SphereGeometry(0.12, 12, 8), new THREE.MeshBasicMaterial({ color: picks.length === 1 ? 0x00aa00 : 0xdd0000 }));
    mk.position.copy(p);
    markers.add(mk);
    if (picks.length === 2) {
      drawRoute(picks[0], picks[1]);
      picks = [];
      setTimeout(() => markers.clear(), 1500);
    } else routeInfo.textContent = 'click the goal';
  });

  function resize() {
    const w = view.clientWidth, h = view.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
  window.addEventListener('resize', resize);
  resize();
  renderer.setAnimationLoop(() => {
    controls.update();
    renderer.render(scene, camera);
  });

  // For scripts and tests: the page's state and a routing call in world coordinates.
  window.indoormap = {
    ready: true,
    rooms: data.rooms.length,
    nodes: data.nodes.length,
    links: data.links.length,
    data,
    route: (from, to) => drawRoute(from, to),
    routeDrawn: () => routeObj !== null,
    setColour: (mode) => colourPoints(mode),
  };
}

try {
  main();
} catch (e) {
  document.getElementById('route-info').textContent = `error: ${e.message}`;
  throw e;
}
