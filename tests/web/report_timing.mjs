// Time to interactive of a report.html in headless Chromium: from navigation start to the first frame drawn
// with the page's controls wired (window.indoormap.ready), as the page measures it, and by the wall clock.
// usage: node report_timing.mjs REPORT.html [RUNS]     (prints size, points drawn and the times of each run)
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../web/package.json'));
const { chromium } = require('playwright-core');
const [report, runs = '3'] = process.argv.slice(2);
if (!report) {
  console.error('usage: node report_timing.mjs REPORT.html [RUNS]');
  process.exit(2);
}
console.log(`${report}: ${(fs.statSync(report).size / 1048576).toFixed(1)} MB`);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-first-run'],
});
try {
  for (let k = 0; k < Number(runs); ++k) {
    const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    const t0 = Date.now();
    await page.goto(pathToFileURL(path.resolve(report)).href, { timeout: 120000 });
    await page.waitForFunction(() => window.indoormap && window.indoormap.ready, null, { timeout: 120000, polling: 50 });
    const wall = (Date.now() - t0) / 1000;
    const s = await page.evaluate(() => ({ ms: window.indoormap.readyMs, drawn: window.indoormap.data.points.count, total: window.indoormap.data.points.total,
      steps: window.indoormap.timings().map(([k, v]) => `${k} ${v}`).join(', ') }));
    // The page answers: a click on the 3D button switches the view at once.
    const t1 = Date.now();
    await page.click('#view-mode button[data-mode="3d"]');
    await page.waitForFunction(() => window.indoormap.view() === '3d');
    console.log(`run ${k + 1}: interactive after ${(s.ms / 1000).toFixed(2)} s (page), ${wall.toFixed(2)} s (wall); ` +
      `${s.drawn} of ${s.total} points drawn; view switched in ${((Date.now() - t1) / 1000).toFixed(2)} s (ms: ${s.steps})${errors.length ? `; errors: ${errors}` : ''}`);
    await page.close();
  }
} finally {
  await browser.close();
}
