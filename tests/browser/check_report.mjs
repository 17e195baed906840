// Opens an indoorfuse HTML report in Debian's headless Chromium (playwright-core, no browser
// download) and checks what a reader relies on. Exit 0: every check passed; 1: a check failed
// (each failure printed); 2: usage or the browser could not start.
//
//   node check_report.mjs --html FILE [--log LOG] [--track LABEL=CSV ...] [--labels a,b,...]
//        [--sections N] [--bars N] [--decimated] [--screenshot PNG]
//
// --track: the CSV the page drew as LABEL; its vertex count is computed here from the CSV and
// the log's truth_pos span, independently of the C++ code. --labels: every plan's legend must
// name exactly these. --bars: the number of figure rows expected (bench accuracy pages).
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const args = process.argv.slice(2);
const opt = { tracks: [] };
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  const next = () => {
    if (i + 1 >= args.length) usage(`${a} needs a value`);
    return args[++i];
  };
  if (a === '--html') opt.html = next();
  else if (a === '--log') opt.log = next();
  else if (a === '--track') {
    const v = next(), eq = v.indexOf('=');
    if (eq < 1) usage(`--track wants LABEL=CSV, got ${v}`);
    opt.tracks.push({ label: v.slice(0, eq), csv: v.slice(eq + 1) });
  } else if (a === '--labels') opt.labels = next().split(',');
  else if (a === '--sections') opt.sections = +next();
  else if (a === '--bars') opt.bars = +next();
  else if (a === '--decimated') opt.decimated = true;
  else if (a === '--screenshot') opt.screenshot = next();
  else usage(`unknown argument ${a}`);
}
if (!opt.html) usage('--html is required');

function usage(msg) {
  console.error(`check_report: ${msg}`);
  process.exit(2);
}

const failures = [];
const fail = (m) => failures.push(m);

// Statuses that are position estimates (core/include/indoorfuse/base/status.hpp).
const POSITION = new Set(['ok', 'dead_reckoning', 'outside_bounds', 'degenerate']);

function truthSpan(logPath) {
  let t0 = Infinity, t1 = -Infinity;
  for (const line of fs.readFileSync(logPath, 'utf8').split('\n')) {
    const f = line.split(',');
    if (f[1] === 'truth_pos') {
      const t = +f[0];
      t0 = Math.min(t0, t);
      t1 = Math.max(t1, t);
    }
  }
  return isFinite(t0) ? [t0, t1] : null;
}

function expectedVertices(csvPath, span) {
  const lines = fs.readFileSync(csvPath, 'utf8').split('\n').filter((l) => l.trim() !== '');
  const head = lines[0].split(',');
  const ti = head.indexOf('t_s'), si = head.indexOf('status');
  let n = 0;
  for (const line of lines.slice(1)) {
    const f = line.split(',');
    const t = +f[ti];
    if (si >= 0 && !POSITION.has(f[si])) continue;
    if (span && (t < span[0] || t > span[1])) continue;
    n++;
  }
  return n;
}

const bytes = fs.statSync(opt.html).size;
if (bytes > 5 * 1024 * 1024) fail(`the page is ${bytes} bytes (limit 5 MB)`);
const html = fs.readFileSync(opt.html, 'utf8');
if (/<(script|link|img|iframe)[^>]+(src|href)=["']?(https?:)?\/\//i.test(html)) fail('the page loads something from the network');

let browser;
try {
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-gpu'],
  });
} catch (e) {
  console.error(`check_report: cannot start Chromium: ${e.message}`);
  process.exit(2);
}
try {
  const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  const url = 'file://' + path.resolve(opt.html);
  page.on('console', (m) => { if (m.type() === 'error') fail(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => fail(`page error: ${e.message}`));
  await page.route('**/*', (route) => {
    if (route.request().url() !== url) {
      fail(`the page requested ${route.request().url()}`);
      return route.abort();
    }
    return route.continue();
  });
  await page.goto(url, { waitUntil: 'load' });

  const facts = await page.evaluate(() => {
    const verts = (d) => (d.match(/[ML]\s*-?[\d.]+\s+-?[\d.]+/g) || []).map((s) => s.slice(1).trim().split(/\s+/).map(Number));
    return {
      sections: [...document.querySelectorAll('section.report-section')].map((sec) => {
        const plan = sec.querySelector('svg.plan');
        const planFig = plan ? plan.closest('figure') : null;
        const cdf = sec.querySelector('svg.cdf');
        return {
          title: sec.querySelector('h2').textContent,
          tracks: plan ? [...plan.querySelectorAll('path.track')].map((p) => ({ label: p.dataset.label, vertices: verts(p.getAttribute('d')).length })) : [],
          planLegend: planFig ? [...planFig.querySelectorAll('.legend-item')].map((e) => e.dataset.label) : [],
          decimatedNote: !!sec.querySelector('.decimated'),
          cdf: cdf ? {
            y0: +cdf.dataset.y0, y1: +cdf.dataset.y1,
            lines: [...cdf.querySelectorAll('path.cdf-line')].map((p) => ({ label: p.dataset.label, v: verts(p.getAttribute('d')) })),
            legend: [...cdf.closest('figure').querySelectorAll('.legend-item')].map((e) => e.dataset.label),
          } : null,
          bars: sec.querySelectorAll('g.bar-row').length,
        };
      }),
    };
  });

  if (opt.sections !== undefined && facts.sections.length !== opt.sections) {
    fail(`${facts.sections.length} sections, expected ${opt.sections}`);
  }
  if (facts.sections.length === 0) fail('the page has no section');
  const span = opt.log ? truthSpan(opt.log) : null;
  let bars = 0;
  for (const s of facts.sections) {
    bars += s.bars;
    const labels = s.tracks.map((t) => t.label);
    for (const l of labels) if (!s.planLegend.includes(l)) fail(`${s.title}: the legend does not name track ${l}`);
    if (opt.labels && JSON.stringify(labels) !== JSON.stringify(opt.labels)) {
      fail(`${s.title}: tracks ${JSON.stringify(labels)}, expected ${JSON.stringify(opt.labels)}`);
    }
    for (const want of opt.tracks) {
      const got = s.tracks.filter((t) => t.label === want.label);
      if (got.length !== 1) { fail(`${s.title}: ${got.length} paths labelled ${want.label}, expected 1`); continue; }
      const n = expectedVertices(want.csv, span);
      if (n === 0) fail(`${want.csv}: no point inside the truth's span, nothing to check`);
      if (opt.decimated) {
        if (!(got[0].vertices < n && got[0].vertices >= 2)) fail(`${s.title}: ${want.label} has ${got[0].vertices} vertices, expected a decimated path (< ${n})`);
      } else if (got[0].vertices !== n) {
        fail(`${s.title}: ${want.label} has ${got[0].vertices} vertices; its CSV has ${n} position estimates inside the truth's span`);
      }
    }
    if (opt.decimated && !s.decimatedNote && s.tracks.length) fail(`${s.title}: decimated tracks but the page does not say so`);
    if (!opt.decimated && s.decimatedNote) fail(`${s.title}: the page says it decimated tracks`);
    if (s.cdf) {
      if (s.cdf.lines.length === 0) fail(`${s.title}: a CDF chart without lines`);
      for (const line of s.cdf.lines) {
        if (!s.cdf.legend.includes(line.label)) fail(`${s.title}: the CDF legend does not name ${line.label}`);
        const v = line.v;
        for (let i = 1; i < v.length; i++) {
          if (v[i][0] < v[i - 1][0] - 1e-6 || v[i][1] > v[i - 1][1] + 1e-6) {
            fail(`${s.title}: CDF of ${line.label} is not monotone at vertex ${i}`);
            break;
          }
        }
        if (Math.abs(v[0][1] - s.cdf.y0) > 0.11) fail(`${s.title}: CDF of ${line.label} does not start at 0`);
        if (Math.abs(v[v.length - 1][1] - s.cdf.y1) > 0.11) fail(`${s.title}: CDF of ${line.label} does not end at 1`);
      }
    }
  }
  if (opt.bars !== undefined && bars !== opt.bars) fail(`${bars} figure rows drawn, expected ${opt.bars}`);

  // The script works: the slider moves the first marker, hovering a vertex shows its read-out.
  const sec = page.locator('section.report-section').first();
  if (await sec.locator('svg.plan path.track').count() > 0) {
    const marker = sec.locator('circle.track-marker').first();
    const before = await marker.getAttribute('cx');
    await sec.locator('input.slider').evaluate((el) => { el.value = 300; el.dispatchEvent(new Event('input')); });
    const after = await marker.getAttribute('cx');
    if (before === after) fail('moving the time slider did not move the first track marker');
    if (!/t = [\d.]+ s/.test(await sec.locator('.slider-time').textContent())) fail('the slider shows no time');
    const target = await page.evaluate(() => {
      const plan = document.querySelector('svg.plan');
      const data = JSON.parse(plan.closest('section').querySelector('script.section-data').textContent);
      // A vertex from the middle of a track that lies inside the drawn plan (a track may
      // leave the plan's view: an unfiltered LSQ fix tens of metres away).
      const box = plan.getBoundingClientRect();
      for (const tr of data.tracks) {
        for (let k = 0; k < tr.x.length; k++) {
          const i = (Math.floor(tr.x.length / 2) + k) % tr.x.length;
          const pt = plan.createSVGPoint();
          pt.x = tr.x[i]; pt.y = tr.y[i];
          const s = pt.matrixTransform(plan.getScreenCTM());
          if (s.x > box.left + 5 && s.x < box.right - 5 && s.y > box.top + 5 && s.y < box.bottom - 5) {
            return { x: s.x, y: s.y };
          }
        }
      }
      return null;
    });
    if (!target) fail('no track vertex lies inside the drawn plan');
    if (target) {
      await page.mouse.move(target.x, target.y);
      const tip = sec.locator('.tooltip');
      const text = (await tip.isVisible()) ? await tip.textContent() : '';
      if (!/t = [\d.]+ s/.test(text) || !/(ok|dead_reckoning|outside_bounds|degenerate)/.test(text)) {
        fail(`hovering a track vertex shows no time and status (tooltip: "${text}")`);
      }
    }
  }

  // Not blank: the luminance of the rendered page varies.
  const png = await page.screenshot({ fullPage: false });
  if (opt.screenshot) fs.writeFileSync(opt.screenshot, png);
  const variance = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let s = 0, s2 = 0, n = 0;
    for (let i = 0; i < d.length; i += 16) {
      const y = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      s += y; s2 += y * y; n++;
    }
    const m = s / n;
    return s2 / n - m * m;
  }, png.toString('base64'));
  if (!(variance > 50)) fail(`the screenshot looks blank (luminance variance ${variance.toFixed(1)})`);
  console.log(`check_report: ${opt.html}: ${facts.sections.length} sections, ${bytes} bytes, screenshot variance ${variance.toFixed(0)}`);
} finally {
  await browser.close();
}
for (const f of failures) console.error(`check_report: FAIL: ${f}`);
process.exit(failures.length ? 1 : 0);
