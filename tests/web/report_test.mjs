// Loads a run's report.html in Debian's headless Chromium (playwright-core) and clicks through it as a user
// would, checking what is drawn against the run's own files (rooms.json, navgraph.json, summary.json):
// the default plan view (ceilings cut away; walls, rooms and the graph over the floor points), the legend
// (each swatch before its label), the summary with units and diagnostic counts, the rooms table (click a row:
// the room is framed and highlighted; click a room: its row is selected), measure, route, the 3D view,
// storeys one at a time or stacked, the file links and the point budget. Saves a screenshot of the first view.
// usage: node report_test.mjs RUN_DIR EXPECTED_ROOMS SCREENSHOT.png [MAX_POINTS]
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../web/package.json'));
const { chromium } = require('playwright-core');

const [runDir, expectedRooms, shot, maxPointsArg] = process.argv.slice(2);
if (!runDir || !expectedRooms || !shot) {
  console.error('usage: node report_test.mjs RUN_DIR EXPECTED_ROOMS SCREENSHOT.png [MAX_POINTS]');
  process.exit(2);
}
const maxPoints = Number(maxPointsArg || 2000000);
const readJson = (name) => JSON.parse(fs.readFileSync(path.join(runDir, name), 'utf8'));
const roomsJson = readJson('rooms.json'), navJson = readJson('navgraph.json'), summaryJson = readJson('summary.json');
const fail = (msg) => {
  console.error(`FAIL: ${msg}`);
  process.exitCode = 1;
};
const check = (ok, msg) => { if (!ok) fail(msg); };
const near = (a, b, tol) => Math.abs(a - b) <= tol;
const num = (s) => Number(String(s).replace(/,/g, ''));

async function load(page) {
  const t0 = Date.now();
  await page.goto(pathToFileURL(path.resolve(runDir, 'report.html')).href);
  await page.waitForFunction(() => window.indoormap && window.indoormap.ready, null, { timeout: 60000 });
  const s = await page.evaluate(() => ({ readyMs: window.indoormap.readyMs, rooms: window.indoormap.rooms, drawn: window.indoormap.data.points.count }));
  console.log(`interactive after ${(s.readyMs / 1000).toFixed(2)} s (page) / ${((Date.now() - t0) / 1000).toFixed(2)} s (wall); ${s.drawn} points drawn; ` +
    `report ${(fs.statSync(path.join(runDir, 'report.html')).size / 1048576).toFixed(1)} MB`);
  check(s.rooms === Number(expectedRooms), `expected ${expectedRooms} rooms, the page has ${s.rooms}`);
}

// Default view: the plan, ceilings hidden (and there are ceiling points to hide: the 3D view shows them).
async function checkDefaultView(page) {
  const r = await page.evaluate(() => {
    const im = window.indoormap, d = im.data;
    const cut = Object.fromEntries(d.storeys.map((s) => [s.index, s.plan_cut_z]));
    const st = d.storeys.find((s) => im.storeyVisible(s.index));
    const drawn = im.drawn();
    const above = drawn.filter((p) => p[3] === 65 || p[2] >= cut[st.index] + 1e-3).length;
    const layers = ['walls', 'rooms', 'graph', 'points'].filter((k) => !im.layerVisible(k, st.index));
    im.setView('3d');
    im.setLayer('ceilings', true);
    const ceil3d = im.drawn().filter((p) => p[3] === 65).length;
    im.setLayer('ceilings', false);
    im.setView('plan');
    return { view: im.view(), above, layers, ceil3d, drawn: drawn.length };
  });
  console.log(`default view: ${r.view}, ${r.drawn} points shown, ${r.above} of them ceiling or above; 3D with ceilings: ${r.ceil3d} ceiling points`);
  check(r.view === 'plan', `the default view is '${r.view}', not the plan`);
  check(r.above === 0, `the plan shows ${r.above} ceiling points or points above the ceiling band`);
  check(r.ceil3d > 0, 'no ceiling points in the 3D view with ceilings on (nothing for the plan to hide?)');
  check(r.layers.length === 0, `layers hidden in the default view: ${r.layers}`);
}

// What is on top in the plan: graph nodes show their own colour, walls are dark, room footprints tint the floor.
async function checkPlanPixels(page) {
  const r = await page.evaluate(() => {
    const im = window.indoormap, d = im.data;
    const colour = { junction: [221, 17, 17], door: [204, 34, 204] };
    im.setLayer('labels', false);  // room names are drawn over everything
    const nodes = d.nodes.filter((n) => im.storeyVisible(n.storey) && colour[n.kind]).slice(0, 30);
    const nodeOk = nodes.filter((n) => {
      const px = im.pixel(...im.toScreen([n.p[0], n.p[1], n.p[2] + 0.05]));
      return px.every((v, k) => Math.abs(v - colour[n.kind][k]) < 40);
    }).length;
    const walls = d.walls.filter((w) => im.storeyVisible(w.storey));
    const wallOk = walls.filter((w) => {
      const px = im.pixel(...im.toScreen([(w.a[0] + w.b[0]) / 2, (w.a[1] + w.b[1]) / 2, w.z0]));
      return [32, 32, 48].every((v, k) => Math.abs(px[k] - v) < 30);  // the wall's colour, 0x202030
    }).length;
    const spots = d.rooms.filter((r) => im.storeyVisible(r.storeys[0])).map((r) => im.toScreen(r.centroid));
    const before = spots.map((s) => im.pixel(...s));
    im.setLayer('rooms', false);
    const after = spots.map((s) => im.pixel(...s));
    im.setLayer('rooms', true);
    im.setLayer('labels', true);
    const tinted = before.filter((p, i) => p.some((v, k) => Math.abs(v - after[i][k]) > 12)).length;
    return { nodes: nodes.length, nodeOk, walls: walls.length, wallOk, rooms: spots.length, tinted };
  });
  console.log(`plan pixels: ${r.nodeOk}/${r.nodes} graph nodes in their colour, ${r.wallOk}/${r.walls} wall middles in the walls' colour, ${r.tinted}/${r.rooms} room centroids tinted`);
  check(r.nodes === 0 || r.nodeOk >= 0.8 * r.nodes, 'the graph is not drawn on top in the plan');
  check(r.walls === 0 || r.wallOk >= 0.8 * r.walls, 'the walls are not drawn over the floor points in the plan');
  check(r.rooms === 0 || r.tinted >= 0.6 * r.rooms, 'the room footprints are not drawn over the floor points');
}

async function checkLegend(page) {
  const r = await page.evaluate(() => {
    const items = [...document.querySelectorAll('#legend .legend-item')];
    const boxes = items.map((it) => ({ sw: it.children[0].getBoundingClientRect(), lab: it.children[1].getBoundingClientRect(),
      swIsSwatch: it.children[0].classList.contains('swatch'), text: it.children[1].textContent }));
    // Each swatch's nearest label to its right, on its line, is its own.
    const own = boxes.filter((b, i) => {
      let best = -1, bd = Infinity;
      boxes.forEach((o, j) => {
        const dx = o.lab.left - b.sw.right;
        if (dx >= -1 && Math.abs((o.lab.top + o.lab.bottom) / 2 - (b.sw.top + b.sw.bottom) / 2) < 6 && dx < bd) { bd = dx; best = j; }
      });
      return b.swIsSwatch && best === i && bd < 12;
    }).length;
    return { n: items.length, own, texts: boxes.map((b) => b.text) };
  });
  console.log(`legend: ${r.texts.join(', ')}; ${r.own}/${r.n} swatches right before their own label`);
  check(r.n === 7, `the class legend has ${r.n} entries, not 7`);
  check(r.own === r.n, 'a legend swatch does not sit right before its own label');
}

async function summaryRows(page) {
  return page.evaluate(() => Object.fromEntries([...document.querySelectorAll('#summary tr[data-key]')].map((tr) => [tr.dataset.key, tr.querySelector('td').textContent])));
}

async function checkSummary(page) {
  const s = await summaryRows(page);
  const keys = Object.keys(s);
  console.log(`summary: ${keys.map((k) => `${k} = ${s[k]}`).join('; ')}`);
  const want = ['points', 'scans', 'storeys', 'walls', 'rooms', 'doors', 'graph', 'time'];
  check(want.every((k, i) => keys[i] === k), `summary rows are ${keys.slice(0, 8)}, not ${want}`);
  check(num(s.points.split(' ')[0]) === summaryJson.points, `points '${s.points}' is not summary.json's ${summaryJson.points}`);
  check(num(s.scans) === summaryJson.scans, `scans '${s.scans}' is not ${summaryJson.scans}`);
  const w = /^([\d,]+) · ([\d,.]+) m long$/.exec(s.walls || '');
  check(w && num(w[1]) === summaryJson.walls, `walls '${s.walls}' is not '${summaryJson.walls} · <length> m long'`);
  const area = roomsJson.rooms.reduce((a, r) => a + r.floor_area_m2, 0);
  const rm = /^([\d,]+) · ([\d,.]+) m² floor$/.exec(s.rooms || '');
  check(rm && num(rm[1]) === roomsJson.rooms.length && near(num(rm[2]), area, 0.06), `rooms '${s.rooms}' is not '${roomsJson.rooms.length} · ${area.toFixed(1)} m² floor'`);
  check(num(s.doors) === roomsJson.doors.length, `doors '${s.doors}' is not ${roomsJson.doors.length}`);
  check(s.graph === `${navJson.nodes.length.toLocaleString('en-US')} nodes · ${navJson.links.length.toLocaleString('en-US')} links`, `graph '${s.graph}'`);
  check(/^[\d,.]+ s$/.test(s.time || ''), `time '${s.time}' has no unit`);
}

async function checkDiagnostics(page) {
  const s = await summaryRows(page);
  const d = await page.evaluate(() => window.indoormap.data.diagnostics);
  const doorLinks = navJson.links.filter((l) => l.via === 'door').length;
  const expect = { open_wall_ends: d.open_wall_ends?.length, door_links: doorLinks, faces_only_walls: d.faces_only_walls?.length,
    rooms_only_volume: d.rooms_only_volume?.length, unseen_floor: d.unseen_floor?.length };
  console.log(`diagnostics: ${Object.keys(expect).map((k) => `${k} = ${s[k]}`).join('; ')}`);
  for (const [k, v] of Object.entries(expect)) check(s[k] !== undefined && num(s[k].split(' ')[0]) === v, `summary's ${k} '${s[k]}' is not ${v}`);
  const ids = new Set(roomsJson.rooms.map((r) => r.id));
  check((d.rooms_only_volume || []).every((r) => ids.has(r.room)), 'a room found only by the volume is not in rooms.json');
  const shown = await page.evaluate(() => {
    document.getElementById('diag-toggle').click();
    const im = window.indoormap, st = im.data.storeys.find((x) => im.storeyVisible(x.index)).index;
    const on = im.layerVisible('diagnostics', st);
    document.getElementById('diag-toggle').click();
    return { on, off: im.layerVisible('diagnostics', st) };
  });
  check(shown.on && !shown.off, 'the summary\'s toggle does not show and hide the diagnostics layer');
}

async function checkRoomsTable(page) {
  const rows = await page.$$eval('#rooms-table tbody tr', (trs) => trs.map((tr) => ({ id: Number(tr.dataset.room), cells: [...tr.children].map((td) => td.textContent) })));
  check(rows.length === roomsJson.rooms.length, `the rooms table has ${rows.length} rows, rooms.json ${roomsJson.rooms.length} rooms`);
  for (const r of roomsJson.rooms) {
    const row = rows.find((x) => x.id === r.id);
    check(row && near(num(row.cells[2]), r.floor_area_m2, 0.051) && near(num(row.cells[3]), r.volume_m3, 0.051) && num(row.cells[4]) === r.doors.length,
      `room ${r.id}'s row ${row && row.cells} does not match rooms.json (${r.floor_area_m2} m², ${r.volume_m3} m³, ${r.doors.length} doors)`);
  }
  if (rows.length < 2) return;
  const target = rows[rows.length - 1].id;
  await page.click(`#rooms-table tr[data-room="${target}"]`);
  const r = await page.evaluate((id) => {
    const im = window.indoormap, room = im.data.rooms.find((x) => x.id === id);
    const rings = Object.entries(room.footprints).filter(([st]) => im.storeyVisible(Number(st))).map(([, polys]) => polys).flat().map((p) => p[0]).flat();
    const xs = rings.map((p) => im.toScreen([p[0], p[1], room.centroid[2]]));
    const c = document.querySelector('#view canvas').getBoundingClientRect();
    const minx = Math.min(...xs.map((p) => p[0])), maxx = Math.max(...xs.map((p) => p[0])), miny = Math.min(...xs.map((p) => p[1])), maxy = Math.max(...xs.map((p) => p[1]));
    const other = im.data.rooms.find((x) => x.id !== id).id;
    return { selected: im.selected(), rowSel: document.querySelector(`#rooms-table tr[data-room="${id}"]`).classList.contains('selected'),
      opacity: im.roomOpacity(id), otherOpacity: im.roomOpacity(other), inside: minx >= c.left - 2 && maxx <= c.right + 2 && miny >= c.top - 2 && maxy <= c.bottom + 2,
      fill: Math.max((maxx - minx) / c.width, (maxy - miny) / c.height),
      offCentre: Math.max(Math.abs((minx + maxx) / 2 - (c.left + c.right) / 2) / c.width, Math.abs((miny + maxy) / 2 - (c.top + c.bottom) / 2) / c.height) };
  }, target);
  console.log(`row of room ${target} clicked: selected ${r.selected}, opacity ${r.opacity} vs ${r.otherOpacity}, framed ${r.inside} filling ${(r.fill * 100).toFixed(0)} %, ${(r.offCentre * 100).toFixed(0)} % off centre`);
  check(r.selected === target && r.rowSel, 'clicking a row does not select its room');
  check(r.opacity > r.otherOpacity, 'the selected room is not highlighted');
  check(r.inside && r.fill > 0.3 && r.offCentre < 0.1, 'the selected room is not framed in the view');
  const withPrint = await page.evaluate(() => window.indoormap.data.rooms.filter((x) => Object.keys(x.footprints).length).map((x) => x.id));
  await checkClickRoomInView(page, withPrint.find((id) => id !== target) ?? withPrint[0]);
}

// A point inside the room's footprint (its centroid when inside, else one of its graph nodes inside it), clicked in the view.
async function checkClickRoomInView(page, id) {
  const p = await page.evaluate((rid) => {
    const im = window.indoormap, room = im.data.rooms.find((x) => x.id === rid);
    im.setStorey(room.storeys[0]);
    im.frameAll();
    const inside = (q, ring) => ring.reduce((c, a, i) => {
      const b = ring[(i + 1) % ring.length];
      return (a[1] > q[1]) !== (b[1] > q[1]) && q[0] < ((b[0] - a[0]) * (q[1] - a[1])) / (b[1] - a[1]) + a[0] ? !c : c;
    }, false);
    const st = room.storeys[0];
    const inRoom = (q) => (room.footprints[st] || []).some((poly) => inside(q, poly[0]) && !poly.slice(1).some((h) => inside(q, h)));
    const cands = [room.centroid, ...im.data.nodes.filter((n) => n.room === rid && n.storey === st).map((n) => n.p)];
    const q = cands.find(inRoom);
    return q && im.toScreen(q);
  }, id);
  check(p, `no point inside room ${id}'s footprint to click`);
  if (!p) return;
  await page.click('#tools button[data-tool="select"]');
  await page.mouse.click(p[0], p[1]);
  const sel = await page.evaluate(() => ({ id: window.indoormap.selected(), rows: [...document.querySelectorAll('#rooms-table tr.selected')].map((tr) => Number(tr.dataset.room)) }));
  console.log(`clicked room ${id} in the view: selected ${sel.id}, rows ${sel.rows}`);
  check(sel.id === id && sel.rows.length === 1 && sel.rows[0] === id, 'clicking a room in the view does not select its row');
}

// Two drawn points on flat, level patches (every drawn point within 3 cm in plan lies within 1.5 cm in height):
// a floor point and the highest such point above it, clicked in the plan.
async function measureTargets(page) {
  return page.evaluate(() => {
    const im = window.indoormap, pts = im.drawn(), cell = new Map(), key = (x, y) => `${Math.floor(x / 0.03)},${Math.floor(y / 0.03)}`;
    for (const p of pts) {
      const k = key(p[0], p[1]);
      if (!cell.has(k)) cell.set(k, []);
      cell.get(k).push(p);
    }
    const flat = (p) => {
      for (let dx = -1; dx <= 1; ++dx) for (let dy = -1; dy <= 1; ++dy) {
        for (const q of cell.get(key(p[0] + 0.03 * dx, p[1] + 0.03 * dy)) || [])
          if (Math.hypot(q[0] - p[0], q[1] - p[1]) < 0.03 && Math.abs(q[2] - p[2]) > 0.015) return false;
      }
      return true;
    };
    const c = document.querySelector('#view canvas').getBoundingClientRect();
    const onView = (p) => { const s = im.toScreen(p); return s[0] > c.left + 40 && s[0] < c.right - 40 && s[1] > c.top + 40 && s[1] < c.bottom - 60; };
    const floor = pts.filter((p) => p[3] === 64 && onView(p) && flat(p));
    if (!floor.length) return null;
    const a = floor[Math.floor(floor.length / 3)];
    let b = null;
    for (let i = 0; i < pts.length; i += 7) if (pts[i][2] > a[2] + 0.3 && (!b || pts[i][2] > b[2]) && onView(pts[i]) && flat(pts[i])) b = pts[i];
    return b && { a, b, sa: im.toScreen(a), sb: im.toScreen(b) };
  });
}

async function checkMeasure(page) {
  await page.evaluate(() => { const im = window.indoormap; im.selectRoom(null); im.setStorey(im.data.storeys[0].index); im.frameAll(); });
  const t = await measureTargets(page);
  check(t, 'no two flat points to measure between');
  if (!t) return;
  await page.click('#tools button[data-tool="measure"]');
  await page.mouse.click(t.sa[0], t.sa[1]);
  await page.mouse.click(t.sb[0], t.sb[1]);
  const m = await page.evaluate(() => ({ m: window.indoormap.measured(), info: document.getElementById('tool-info').textContent }));
  const dist = Math.hypot(t.b[0] - t.a[0], t.b[1] - t.a[1], t.b[2] - t.a[2]), dz = t.b[2] - t.a[2];
  console.log(`measure between (${t.a.slice(0, 3).map((v) => v.toFixed(2))}) and (${t.b.slice(0, 3).map((v) => v.toFixed(2))}): '${m.info}', expected ${dist.toFixed(2)} m, dz ${dz.toFixed(2)} m`);
  const shown = /^distance ([\d.]+) m · height difference ([+−])([\d.]+) m/.exec(m.info);
  check(shown, `measure shows '${m.info}'`);
  if (!shown) return;
  check(near(Number(shown[1]), dist, 0.04), `measured ${shown[1]} m between points ${dist.toFixed(3)} m apart`);
  check(near((shown[2] === '−' ? -1 : 1) * Number(shown[3]), dz, 0.04), `measured a height difference of ${shown[2]}${shown[3]} m, not ${dz.toFixed(3)} m`);
}

async function checkRoute(page) {
  const r = await page.evaluate(() => {
    window.indoormap.frameAll();
    const n = window.indoormap.data.nodes.filter((x) => x.room > 0 && window.indoormap.storeyVisible(x.storey));
    let best = null, bd = -1;
    for (const a of n) for (const b of n) {
      const d = (a.p[0] - b.p[0]) ** 2 + (a.p[1] - b.p[1]) ** 2;
      if (a.room !== b.room && d > bd) { bd = d; best = [a, b]; }
    }
    return best && best.map((x) => window.indoormap.toScreen(x.p));
  });
  if (Number(expectedRooms) < 2) return;
  check(r, 'no two rooms to route between');
  if (!r) return;
  await page.click('#tools button[data-tool="route"]');
  await page.mouse.click(r[0][0], r[0][1]);
  await page.mouse.click(r[1][0], r[1][1]);
  const info = await page.textContent('#tool-info');
  const drawn = await page.evaluate(() => window.indoormap.routeDrawn());
  console.log(`route clicked between two rooms: '${info}'`);
  check(drawn && /^route: [\d.]+ m over \d+ nodes$/.test(info), `the route tool shows '${info}'`);
}

async function checkViewsAndStoreys(page) {
  await page.click('#view-mode button[data-mode="3d"]');
  const v3 = await page.evaluate(() => window.indoormap.view());
  await page.click('#view-mode button[data-mode="plan"]');
  const v2 = await page.evaluate(() => window.indoormap.view());
  check(v3 === '3d' && v2 === 'plan', `the view buttons give '${v3}' and '${v2}'`);
  const r = await page.evaluate(() => {
    const im = window.indoormap, st = im.data.storeys.map((s) => s.index);
    if (st.length < 2) return null;
    im.setStorey(st[1]);
    const one = st.map((s) => im.layerVisible('points', s));
    document.getElementById('storey-select').value = 'all';
    document.getElementById('storey-select').dispatchEvent(new Event('change'));
    const all = st.map((s) => im.layerVisible('points', s));
    im.setStorey(st[0]);
    return { one, all };
  });
  if (r) {
    console.log(`storeys: one at a time ${r.one}, stacked ${r.all}`);
    check(r.one.filter(Boolean).length === 1 && r.one[1], 'choosing a storey does not show it alone');
    check(r.all.every(Boolean), '"all, stacked" does not show every storey');
  }
}

async function checkFiles(page) {
  const links = await page.$$eval('#files a', (as) => as.map((a) => ({ href: decodeURIComponent(a.getAttribute('href')), what: a.parentElement.querySelector('.what')?.textContent || '' })));
  const present = fs.readdirSync(runDir).filter((f) => f !== 'report.html' && fs.statSync(path.join(runDir, f)).isFile()).sort();
  const linked = links.map((l) => l.href).sort();
  console.log(`files: ${linked.length} linked (${linked.join(' ')})`);
  check(JSON.stringify(present) === JSON.stringify(linked), `the run folder holds ${present}, the page links ${linked}`);
  for (const l of links) check(/opens in/.test(l.what), `${l.href} does not say what opens it`);
}

// At most the budget, and evenly: over the 0.5 m cells the drawn points occupy, the fullest few (99th
// percentile) hold at most EVEN_RATIO times the median (a fixed stride keeps the dense floor under a scanner dense).
const EVEN_RATIO = 4;
async function checkBudget(page) {
  const r = await page.evaluate(() => {
    const im = window.indoormap;
    im.setStorey('all');
    im.setView('3d');
    im.setLayer('ceilings', true);
    const cells = new Map();
    for (const p of im.drawn()) {
      const k = `${Math.floor(p[0] / 0.5)},${Math.floor(p[1] / 0.5)},${Math.floor(p[2] / 0.5)}`;
      cells.set(k, (cells.get(k) || 0) + 1);
    }
    im.setLayer('ceilings', false);
    im.setView('plan');
    const c = [...cells.values()].sort((a, b) => a - b);
    return { count: im.data.points.count, total: im.data.points.total, median: c[Math.floor(c.length / 2)], p99: c[Math.floor(c.length * 0.99)] };
  });
  console.log(`budget ${maxPoints}: ${r.count} of ${r.total} points drawn; per 0.5 m cell median ${r.median}, 99th percentile ${r.p99}`);
  check(r.count <= maxPoints, `${r.count} points drawn, more than the budget of ${maxPoints}`);
  check(r.count >= Math.min(r.total, maxPoints) * 0.5, `only ${r.count} of ${r.total} points drawn with a budget of ${maxPoints}`);
  if (r.total > maxPoints) check(r.p99 <= EVEN_RATIO * r.median, `the drawn points are not even: 99th percentile ${r.p99} per cell, median ${r.median}`);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => { if (!/^(file|data|blob):/.test(r.url())) errors.push(`network request: ${r.url()}`); });
  await load(page);
  await page.waitForTimeout(300);
  await page.screenshot({ path: shot });
  for (const step of [checkDefaultView, checkPlanPixels, checkLegend, checkSummary, checkDiagnostics, checkRoomsTable, checkMeasure, checkRoute,
    checkViewsAndStoreys, checkFiles, checkBudget]) await step(page);
  for (const e of errors) fail(`console: ${e}`);
} finally {
  await browser.close();
}
