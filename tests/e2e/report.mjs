// Browser checks of "Download report" (www/report.js, www/reportworker.js; the HTML is written by
// src/figures/report.rs in the own-data module): the file downloads, opens with the network off
// and every request other than the file refused, shows Figs. 2–5 and Table 2 with the paper's
// values, prints on A4 and Letter (a page per section, nothing wider than the page), holds the
// Monte Carlo and the validation only once they were run for the setting on screen, and its
// sections and numbers equal `ddpp report`'s for the same setting. e2e.mjs calls
// runReport(browser, url); `node run-report.mjs` runs these checks alone.

import fs from 'node:fs';
import path from 'node:path';
import { execFile } from 'node:child_process';
import { promisify } from 'node:util';
import { ROOT, check, assert, openPage, until } from './lib.mjs';
import { injectAxe, axeViolations, describe } from './a11y.mjs';

const OUT = path.join(ROOT, 'tests', 'e2e', 'out');
/** Native and wasm32 builds may round a few operations differently (libm); the report's numbers agree to this relative difference. */
const TOLERANCE = 1e-6;

/** Runs `ddpp report ARGS --out FILE` (built first if need be); resolves to the file's text. */
async function cliReport(args, file) {
  try {
    await promisify(execFile)('cargo', ['run', '--quiet', '--release', '--bin', 'ddpp', '--', 'report', ...args, '--out', file], { cwd: ROOT, encoding: 'utf8', timeout: 30 * 60 * 1000 });
    return fs.readFileSync(file, 'utf8');
  } catch (e) {
    const detail = typeof e.stderr === 'string' && e.stderr.trim() ? e.stderr.trim().split('\n').slice(-3).join(' / ') : e.message;
    throw new Error(`ddpp report ${args.join(' ')} failed: ${detail}`);
  }
}

/** Clicks "Download report" on the overview tab and saves the file; resolves to its path. */
async function downloadReport(page, name) {
  await page.click('#tab-overview');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#report-download')]);
  assert(download.suggestedFilename() === 'ddpp-report.html', `downloaded as ${download.suggestedFilename()}`);
  const file = path.join(OUT, name);
  await download.saveAs(file);
  return file;
}

/** Opens a saved report in a fresh context with the network off; resolves to {page, context, requests} (every URL asked for). */
async function openOffline(browser, file, opts = {}) {
  const context = await browser.newContext({ offline: true, viewport: opts.viewport ?? { width: 1200, height: 900 } });
  await context.setOffline(true);
  const requests = [];
  await context.route('**/*', (route) => {
    const u = route.request().url();
    if (u === `file://${file}`) return route.continue();
    requests.push(u);
    return route.abort();
  });
  const page = await context.newPage();
  page.on('request', (r) => { if (!r.url().startsWith('file:')) requests.push(r.url()); });
  await page.goto(`file://${file}`);
  return { page, context, requests };
}

/** The sections and every cell's value of a report open in `page`: {sections, values: {"table|col|metric": value}}. */
function reportNumbers(page) {
  return page.evaluate(() => {
    const values = {};
    for (const td of document.querySelectorAll('td[data-value][data-col][data-metric]')) {
      values[`${td.closest('table').id}|${td.dataset.col}|${td.dataset.metric}`] = Number(td.dataset.value);
    }
    return { sections: [...document.querySelectorAll('section')].map((s) => s.id), values };
  });
}

/** The same from an HTML text, parsed by the browser (nothing of it runs or loads). */
async function numbersOf(browser, html) {
  const context = await browser.newContext({ offline: true, javaScriptEnabled: true });
  await context.route('**/*', (route) => route.abort());
  const page = await context.newPage();
  const out = await page.evaluate((text) => {
    const doc = new DOMParser().parseFromString(text, 'text/html');
    const values = {};
    for (const td of doc.querySelectorAll('td[data-value][data-col][data-metric]')) values[`${td.closest('table').id}|${td.dataset.col}|${td.dataset.metric}`] = Number(td.dataset.value);
    return { sections: [...doc.querySelectorAll('section')].map((s) => s.id), values };
  }, html);
  await context.close();
  return out;
}

/** Asserts two reports' numbers are the same sections and cells, the values within TOLERANCE; returns how many were compared. */
function assertSameNumbers(got, want) {
  assert(JSON.stringify(got.sections) === JSON.stringify(want.sections), `sections ${got.sections} in the page's report, ${want.sections} in ddpp report's`);
  const a = Object.keys(got.values).sort();
  const b = Object.keys(want.values).sort();
  assert(JSON.stringify(a) === JSON.stringify(b), `cells only in one: ${a.filter((k) => !b.includes(k)).concat(b.filter((k) => !a.includes(k))).slice(0, 5).join(', ')}`);
  for (const k of a) {
    const [x, y] = [got.values[k], want.values[k]];
    const same = x === y || (Number.isNaN(x) && Number.isNaN(y)) || Math.abs(x - y) <= TOLERANCE * Math.max(Math.abs(x), Math.abs(y));
    assert(same, `${k}: page ${x}, ddpp report ${y}`);
  }
  return a.length;
}

/** The number of pages of a PDF. */
function pdfPages(buffer) {
  return (buffer.toString('latin1').match(/\/Type\s*\/Page(?![a-z])/g) ?? []).length;
}

/** Prints a saved report on A4 and on Letter: asserts that nothing is wider than an A4 page's text and that each format gives at least a page per section. */
async function assertPrintable(browser, file, sections) {
  // 210 mm − 2 × 12 mm of margin at 96 px per inch (Letter's text is wider).
  const { page: r, context } = await openOffline(browser, file, { viewport: { width: 703, height: 990 } });
  await r.emulateMedia({ media: 'print' });
  const wide = await r.evaluate(() => [...document.querySelectorAll('table, figure, pre, p, ul')].filter((e) => e.getBoundingClientRect().right > document.documentElement.clientWidth + 1).map((e) => e.id || e.tagName));
  assert(wide.length === 0, `wider than an A4 page's text: ${wide.join(', ')}`);
  for (const format of ['A4', 'Letter']) {
    const pages = pdfPages(await r.pdf({ format, margin: { top: '12mm', bottom: '12mm', left: '12mm', right: '12mm' } }));
    assert(pages >= sections, `${format}: ${pages} pages for ${sections} sections`);
  }
  await context.close();
}

/** All checks of the report on one browser; `url` is the server's URL of www/. */
export async function runReport(browser, url) {
  fs.mkdirSync(OUT, { recursive: true });
  const problems = [];
  let page;
  let plain = null;

  await check('report: "Download report" saves one HTML file before any study ran: the setting, Table 2, the figures and the diagnostics only', async () => {
    page = await openPage(browser, url, problems);
    plain = await downloadReport(page, 'report-default.html');
    const html = fs.readFileSync(plain, 'utf8');
    assert(html.startsWith('<!DOCTYPE html>'), 'not an HTML file');
    assert(!/\bsrc=|<link|url\(|@import|<script/i.test(html), 'the file references another resource');
    assert(!/https?:\/\//.test(html.replace(/<a class="link" id="setting-link" href="[^"]*">[^<]*<\/a>/, '')), 'an address outside the setting\'s link');
    await until(page, () => /Report downloaded/.test(document.getElementById('status').textContent));
  });
  if (!plain) return;

  await check('report: opened offline with every request refused, it shows Figs. 2–5, Table 2 with the paper\'s values and a link to the page', async () => {
    const { page: r, context, requests } = await openOffline(browser, plain);
    const got = await r.evaluate(() => ({
      sections: [...document.querySelectorAll('section')].map((s) => s.id),
      figures: [...document.querySelectorAll('#figures figure svg')].map((s) => { const b = s.getBoundingClientRect(); return [b.width, b.height, s.querySelectorAll('polyline, path, circle, line').length]; }),
      paperD: document.querySelector('#table2-paper td[data-col="d"][data-metric="dlAd1"]')?.textContent,
      paperCells: document.querySelectorAll('#table2-paper td').length,
      runPaper: document.querySelector('#table2-run td[data-col="paper"][data-metric="dG1"]')?.textContent,
      tlspf: document.querySelector('#table2-run td[data-col="TLS+PF"][data-metric="dlAd1"]')?.textContent,
      link: document.querySelector('#setting-link')?.getAttribute('href'),
    }));
    assert(JSON.stringify(got.sections) === JSON.stringify(['setting', 'table2', 'figures', 'diagnostics']), `sections ${got.sections}`);
    assert(got.figures.length === 4 && got.figures.every(([w, h, n]) => w > 300 && h > 100 && n > 10), `figures ${JSON.stringify(got.figures)}`);
    // Shwe & Yamamoto (2017), Table 2, column (d): δλ(Ad1) 0.0466, ΔG1 29.324.
    assert(got.paperD === '0.0466' && got.runPaper === '29.324' && got.paperCells === 60, `paper (d) ${got.paperD}, ${got.runPaper}; ${got.paperCells} cells`);
    assert(Number.isFinite(Number(got.tlspf)), `TLS+PF δλ(Ad1) shows "${got.tlspf}"`);
    assert(new URL(got.link).origin === new URL(url).origin && new URL(got.link).hash === '#preset=d', `link ${got.link}`);
    assert(requests.length === 0, `requests: ${requests.join(', ')}`);
    await context.close();
  });

  await check('report: printed on A4 and on Letter, each section starts a page and nothing is wider than the page', async () => {
    await assertPrintable(browser, plain, 4);
  });

  await check('report: after a Monte Carlo and the robot tab\'s validation, the page\'s report has their sections, equals ddpp report --montecarlo 12 --validate number for number, and passes axe-core\'s WCAG 2.1 AA rules', async () => {
    const want = numbersOf(browser, await cliReport(['--montecarlo', '12', '--validate'], path.join(OUT, 'report-cli.html')));
    await page.click('#tab-studies');
    await page.fill('#mc-seeds', '12');
    await page.click('#mc-run');
    await until(page, () => /done/.test(document.getElementById('mc-status').textContent));
    await page.click('#tab-plant');
    await until(page, () => window.ddpp.plant.state.fresh === true);
    const file = await downloadReport(page, 'report-studies.html');
    const { page: r, context } = await openOffline(browser, file);
    const got = await reportNumbers(r);
    const n = assertSameNumbers(got, await want);
    assert(n > 200, `only ${n} numbers compared`);
    assert(await r.evaluate(() => document.querySelectorAll('#montecarlo svg, #validation svg').length) === 2, 'no Monte Carlo or validation figure');
    // The handout is held to the page's standard: axe-core's WCAG 2.1 AA rules find nothing.
    await injectAxe(r);
    const violations = await axeViolations(r);
    assert(violations.length === 0, `axe-core on the report: ${describe(violations)}`);
    await context.close();
    await assertPrintable(browser, file, 6);
  });

  await check('report: a Monte Carlo and a validation of an earlier setting are left out of the report of the setting on screen', async () => {
    await page.click('#tab-overview');
    await page.fill('#pf-order', '7');
    await until(page, () => /M = 7/.test(document.querySelector('#metrics th[data-col="TLS+PF"]')?.textContent ?? ''));
    const file = await downloadReport(page, 'report-m7.html');
    const html = fs.readFileSync(file, 'utf8');
    assert(!html.includes('<section id="montecarlo">'), 'the stale Monte Carlo is in the report');
    assert(!html.includes('<section id="validation">'), 'the stale validation is in the report');
    assert(html.includes('TLS+PF (M = 7)'), 'the report is not of the setting on screen');
  });

  await check('report: no console errors or page errors', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
  await page?.close();
}
