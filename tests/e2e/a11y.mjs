// Accessibility held by a standard (issue 15, item 5): axe-core's WCAG 2.0/2.1 A and AA rules,
// run on every results tab at 1400 px and 390 px wide, in the default view and in projector
// mode, must find no violation. Part of e2e.mjs (same server and count); alone: node run-a11y.mjs.

import fs from 'node:fs';
import { createRequire } from 'node:module';
import { check, assert, openPage, settle, until } from './lib.mjs';

const require = createRequire(import.meta.url);
/** axe-core's browser build, injected as a script element's text (the page's CSP allows it: see injectAxe). */
const AXE_SOURCE = fs.readFileSync(require.resolve('axe-core/axe.min.js'), 'utf8');

/** The rule sets of WCAG 2.1 level AA (axe-core's tags: A and AA of 2.0 and 2.1). */
export const WCAG_AA = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa'];

/** The results tabs, by their tab button id. */
const TABS = ['tab-overview', 'tab-signals', 'tab-model', 'tab-studies', 'tab-plant', 'tab-owndata'];

/**
 * Makes axe-core available in `page`. The page's CSP allows only 'self' scripts, so a script
 * element with the source as its text would be refused; Playwright's `evaluate` runs in the
 * page through the DevTools protocol, which the CSP does not govern, so the source is
 * evaluated there. Checks that `axe.run` then exists.
 */
export async function injectAxe(page) {
  await page.evaluate((src) => {
    // Indirect eval: the source defines window.axe in the page's global scope.
    (0, eval)(src);
  }, AXE_SOURCE);
  assert(await page.evaluate(() => typeof window.axe?.run === 'function'), 'axe-core did not load in the page');
}

/** Runs axe-core's WCAG AA rules on the document; resolves to [{id, impact, help, nodes: [selector…]}]. */
export async function axeViolations(page) {
  return page.evaluate(async (tags) => {
    const r = await window.axe.run(document, { runOnly: { type: 'tag', values: tags }, resultTypes: ['violations'] });
    return r.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.map((n) => n.target.join(' ')) }));
  }, WCAG_AA);
}

/** One line per violation, with up to 4 of its nodes. */
export function describe(violations) {
  return violations.map((v) => `${v.id} (${v.impact}, ${v.nodes.length} nodes: ${v.nodes.slice(0, 4).join(', ')}): ${v.help}`).join('; ');
}

/** Selects tab `id` and waits until its panel is shown and the page has drawn it. */
async function showTab(page, id) {
  await page.click(`#${id}`);
  await until(page, (t) => {
    const tab = document.getElementById(t);
    return tab.getAttribute('aria-selected') === 'true' && !document.getElementById(tab.getAttribute('aria-controls')).hidden;
  }, id);
  await settle(page);
}

/** Opens the page at `width` (projector mode on when `projector`) and checks every tab with axe-core. */
async function checkEveryTab(browser, url, problems, width, height, projector) {
  const page = await openPage(browser, url, problems, { width, height });
  try {
    if (projector) {
      await page.click('#projector');
      await until(page, () => document.documentElement.classList.contains('projector'));
    }
    await injectAxe(page);
    const found = [];
    for (const tab of TABS) {
      await showTab(page, tab);
      const v = await axeViolations(page);
      if (v.length) found.push(`${tab}: ${describe(v)}`);
    }
    assert(found.length === 0, found.join(' | '));
  } finally {
    await page.close();
  }
}

/** The steps of the built-in lesson: one on each tab it uses, with a cell and a curve highlighted. */
const LESSON_STEPS = [1, 2, 7, 9];

/**
 * Opens the built-in lesson at each of LESSON_STEPS (at `width`, with the larger type when
 * `large`) and checks the lesson view with axe-core: the lesson bar, its caption and buttons,
 * and the panels and highlight the step shows.
 */
async function checkLessonSteps(browser, url, problems, width, height, large) {
  const page = await openPage(browser, `${url}#lesson=paper&step=${LESSON_STEPS[0]}`, problems, { width, height });
  try {
    await injectAxe(page);
    const found = [];
    for (const n of LESSON_STEPS) {
      if (n !== LESSON_STEPS[0]) await page.evaluate((k) => { location.hash = `lesson=paper&step=${k}`; }, n);
      await until(page, (k) => window.ddpp?.lesson?.current?.step === k && document.getElementById('lesson-count')?.textContent.startsWith(`${k} /`) && window.ddpp.renderCount > 0, n);
      if (large && n === LESSON_STEPS[0]) {
        await page.click('#lesson-large');
        await until(page, () => document.getElementById('lesson-large').getAttribute('aria-pressed') === 'true');
      }
      // A step with a Monte Carlo is read once the study is done (its table is rebuilt until then).
      if (await page.evaluate(() => document.getElementById('panel-studies')?.hidden === false)) {
        await until(page, () => !document.getElementById('mc-run').disabled && window.ddpp.studies.studies.montecarlo.outcome?.status === 'done');
      }
      await settle(page);
      const v = await axeViolations(page);
      if (v.length) found.push(`step ${n}: ${describe(v)}`);
    }
    assert(found.length === 0, found.join(' | '));
  } finally {
    await page.close();
  }
}

/** The accessibility checks. */
export async function runA11y(browser, url) {
  const problems = [];
  await check('axe-core finds a violation the page does not have when one is planted (the rule set runs)', async () => {
    const page = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      await injectAxe(page);
      // An image without alternative text and an unlabelled input: WCAG 1.1.1 and 4.1.2.
      await page.evaluate(() => {
        const img = document.createElement('img');
        img.id = 'planted-img';
        img.src = 'data:,';
        const input = document.createElement('input');
        input.id = 'planted-input';
        document.querySelector('#card-metrics').append(img, input);
      });
      const ids = (await axeViolations(page)).map((v) => v.id);
      assert(ids.includes('image-alt') && ids.includes('label'), `planted faults not found: ${ids.join(', ')}`);
    } finally {
      await page.close();
    }
  });
  for (const [width, height] of [[1400, 900], [390, 844]]) {
    await check(`axe-core WCAG 2.1 AA: no violation on any tab at ${width} px`, () => checkEveryTab(browser, url, problems, width, height, false));
  }
  await check('axe-core WCAG 2.1 AA: no violation on any tab at 1280 px in projector mode', () => checkEveryTab(browser, url, problems, 1280, 720, true));
  await check(`axe-core WCAG 2.1 AA: no violation in the lesson view (steps ${LESSON_STEPS.join(', ')}) at 1280 × 720 with the larger type`, () => checkLessonSteps(browser, url, problems, 1280, 720, true));
  await check(`axe-core WCAG 2.1 AA: no violation in the lesson view (steps ${LESSON_STEPS.join(', ')}) at 390 px`, () => checkLessonSteps(browser, url, problems, 390, 844, false));
  await check('no console errors or page errors during the accessibility checks', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}
