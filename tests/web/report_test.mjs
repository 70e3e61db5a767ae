// Loads a report.html in Debian's headless Chromium (playwright-core) and checks what a user sees:
// no console error, the expected number of rooms listed, and a scripted route between two rooms drawn.
// usage: node report_test.mjs REPORT.html EXPECTED_ROOMS SCREENSHOT.png
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../web/package.json'));
const { chromium } = require('playwright-core');

const [report, expectedRooms, shot] = process.argv.slice(2);
if (!report || !expectedRooms || !shot) {
  console.error('usage: node report_test.mjs REPORT.html EXPECTED_ROOMS SCREENSHOT.png');
  process.exit(2);
}
const fail = (msg) => {
  console.error(`FAIL: ${msg}`);
  process.exitCode = 1;
};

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
  page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:') && !r.url().startsWith('blob:')) errors.push(`network request: ${r.url()}`); });
  const t0 = Date.now();
  await page.goto(pathToFileURL(path.resolve(report)).href);
  await page.waitForFunction(() => window.indoormap && window.indoormap.ready, null, { timeout: 60000 });
  const loadS = (Date.now() - t0) / 1000;
  const state = await page.evaluate(() => ({ rooms: window.indoormap.rooms, listed: document.querySelectorAll('#rooms li').length,
    nodes: window.indoormap.nodes, links: window.indoormap.links }));
  console.log(`loaded in ${loadS.toFixed(2)} s: ${state.rooms} rooms (${state.listed} listed), ${state.nodes} nodes, ${state.links} links`);
  if (state.rooms !== Number(expectedRooms) || state.listed !== Number(expectedRooms)) fail(`expected ${expectedRooms} rooms, page shows ${state.rooms} (${state.listed} listed)`);
  // A route between the two graph nodes farthest apart in different rooms, requested as a user's clicks would.
  const r = await page.evaluate(() => {
    const n = window.indoormap.data.nodes.filter((x) => x.room > 0);
    let best = null, bd = -1;
    for (const a of n) for (const b of n) {
      if (a.room === b.room) continue;
      const d = (a.p[0] - b.p[0]) ** 2 + (a.p[1] - b.p[1]) ** 2;
      if (d > bd) { bd = d; best = [a, b]; }
    }
    if (!best) return null;
    const res = window.indoormap.route(best[0].p, best[1].p);
    return res && { length: res.length, nodes: res.nodes.length, drawn: window.indoormap.routeDrawn(), from: best[0].room, to: best[1].room };
  });
  if (Number(expectedRooms) >= 2) {
    if (!r) fail('no route between two rooms');
    else {
      console.log(`route from room ${r.from} to room ${r.to}: ${r.length.toFixed(2)} m over ${r.nodes} nodes`);
      if (!r.drawn || !(r.length > 0)) fail('the route was not drawn');
      const info = await page.textContent('#route-info');
      if (!info.startsWith('route:')) fail(`route panel says '${info}'`);
    }
  }
  // Let a few frames render, then keep the picture.
  await page.waitForTimeout(500);
  await page.screenshot({ path: shot });
  for (const e of errors) fail(`console: ${e}`);
} finally {
  await browser.close();
}
