// Browser checks of the lesson player (www/lessonplayer.js): a link opens a step, the keys a clicker
// sends move between steps and the URL follows, the back button goes back a step, a teacher's
// invalid lesson is refused naming the step and the field, and the example lesson opens.
// Run by e2e.mjs; alone: `node run-lesson.mjs` in tests/e2e.

import fs from 'node:fs';
import path from 'node:path';
import { ROOT, check, assert, openPage, until } from './lib.mjs';

const PAPER = JSON.parse(fs.readFileSync(path.join(ROOT, 'www', 'lessons', 'paper.json'), 'utf8'));
const EXAMPLE = path.join(ROOT, 'www', 'lessons', 'example.json');

/** Waits until the lesson shows step `n` and the results of its setting are on screen. */
function untilStep(page, n) {
  return until(page, (k) => {
    const l = window.ddpp?.lesson?.current;
    return l && l.step === k && document.getElementById('lesson-count')?.textContent.startsWith(`${k} /`);
  }, n);
}

/** The URL-state hash of the setting on screen, as the module encodes it. */
function settingOnScreen(page) {
  return page.evaluate(() => window.ddpp.config && window.ddpp.lesson.current?.setting);
}

export async function runLesson(browser, base) {
  const problems = [];
  const page = await openPage(browser, `${base}#lesson=paper&step=4`, problems, { width: 1280, height: 720 });

  await check('lesson: #lesson=paper&step=4 opens step 4 with its caption, tab and setting', async () => {
    await untilStep(page, 4);
    const step = PAPER.steps[3];
    const caption = await page.textContent('#lesson-caption');
    assert(caption === step.caption, `caption "${caption}" is not step 4's`);
    // The setting is the step's: preset (c) is active and its TLS column is highlighted.
    await until(page, (id) => window.ddpp.activePreset === id, step.setting.replace('preset=', ''));
    const selected = await page.getAttribute('#tab-overview', 'aria-selected');
    assert(selected === 'true', 'the overview tab is not shown');
    await until(page, () => document.querySelector('#metrics td.lesson-highlight')?.dataset.col === 'TLS');
    const controls = await page.$eval('#controls', (f) => getComputedStyle(f).display);
    assert(controls === 'none', 'the controls are shown although the step does not use them');
    assert(page.url().endsWith('#lesson=paper&step=4'), `the URL ${page.url()} is not the step's`);
  });

  await check('lesson: → and PageUp move a step each, and the URL and the setting follow', async () => {
    await page.evaluate(() => document.activeElement?.blur());
    await page.keyboard.press('ArrowRight');
    await untilStep(page, 5);
    assert(page.url().endsWith('#lesson=paper&step=5'), `after →, the URL is ${page.url()}`);
    assert((await page.textContent('#lesson-caption')) === PAPER.steps[4].caption, 'step 5 caption not shown');
    assert((await settingOnScreen(page)) === PAPER.steps[4].setting, 'step 5 setting not loaded');
    await page.keyboard.press('PageUp');
    await untilStep(page, 4);
    assert(page.url().endsWith('#lesson=paper&step=4'), `after PageUp, the URL is ${page.url()}`);
    await page.keyboard.press('PageDown');
    await untilStep(page, 5);
    await page.goBack();
    await untilStep(page, 4);
    assert(page.url().endsWith('#lesson=paper&step=4'), `after Back, the URL is ${page.url()}`);
  });

  await check('lesson: the arrow keys in an input do not move the lesson', async () => {
    await page.click('#lesson-next');
    await untilStep(page, 5); // step 5 shows the controls
    await page.focus('#pf-order');
    await page.keyboard.press('ArrowRight');
    await page.keyboard.press('PageDown');
    const l = await page.evaluate(() => window.ddpp.lesson.current.step);
    assert(l === 5, `typing moved the lesson to step ${l}`);
  });

  await check('lesson: a link to the 10× noise step puts that setting on screen', async () => {
    const ten = PAPER.steps.findIndex((s) => s.setting.includes('noiseScale=10')) + 1;
    assert(ten > 0, 'the paper lesson has no 10× noise step');
    await page.goto(`${base}#lesson=paper&step=${ten}`);
    await untilStep(page, ten);
    await until(page, () => window.ddpp.config?.experiment.noiseScale === 10);
  });

  await check('lesson: an invalid own lesson is refused, naming the step and the field', async () => {
    const bad = JSON.parse(fs.readFileSync(EXAMPLE, 'utf8'));
    bad.steps[2].setting = 'experiment.noiseScale=loud';
    await page.setInputFiles('#lesson-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
    await until(page, () => document.getElementById('lesson-error')?.textContent.length > 0);
    const text = await page.textContent('#lesson-error');
    assert(text.includes('step 3: setting.experiment.noiseScale') && text.includes('loud'), `error "${text}" does not name step 3's setting and value`);
    const l = await page.evaluate(() => window.ddpp.lesson.current?.title);
    assert(l === PAPER.title, 'the lesson on screen changed after a bad file');
  });

  await check('lesson: the example lesson opens from disk and from a link', async () => {
    const example = JSON.parse(fs.readFileSync(EXAMPLE, 'utf8'));
    await page.setInputFiles('#lesson-file', EXAMPLE);
    await until(page, (t) => window.ddpp.lesson.current?.title === t && window.ddpp.lesson.current.step === 1, example.title);
    assert(page.url().endsWith('#lesson=local&step=1'), `URL ${page.url()}`);
    assert((await page.textContent('#lesson-caption')) === example.steps[0].caption, 'example step 1 caption not shown');
    await page.goto(`${base}#lesson=example&step=2`);
    await untilStep(page, 2);
    assert((await page.textContent('#lesson-caption')) === example.steps[1].caption, 'example step 2 caption not shown');
  });

  await check('lesson: a lesson link to another site or out of the page is refused', async () => {
    for (const hash of ['lesson=https%3A%2F%2Fevil.example%2Fl.json', 'lesson=..%2Fsecret.json', 'lesson=%2F%2Fevil.example%2Fx.json', 'lesson=paper&step=0', 'lesson=paper&x=1']) {
      await page.evaluate(() => { document.getElementById('lesson-error').textContent = ''; });
      await page.goto(`${base}#${hash}`);
      await until(page, () => document.getElementById('lesson-error')?.textContent.startsWith('Lesson not opened'));
      const text = await page.textContent('#lesson-error');
      assert(/lesson link: /.test(text), `${hash}: error "${text}"`);
    }
  });

  await check('lesson: a page opened at a bad lesson link says why and shows the default results', async () => {
    const fresh = await openPage(browser, `${base}#lesson=..%2F..%2Fetc%2Fpasswd`, problems, { width: 1280, height: 720 });
    await until(fresh, () => document.getElementById('lesson-error')?.textContent.startsWith('Lesson not opened'));
    await until(fresh, () => /up to date/.test(document.getElementById('status').textContent));
    const cells = await fresh.$$eval('#metrics td.num', (tds) => tds.length);
    assert(cells > 0, 'no Table 2 cells after a refused lesson link');
    await fresh.close();
  });

  await check('lesson: Leave the lesson brings the controls back and writes the setting', async () => {
    await page.goto(`${base}#lesson=paper&step=3`);
    await untilStep(page, 3);
    await page.click('#lesson-leave');
    await until(page, () => !document.body.classList.contains('lesson') && getComputedStyle(document.getElementById('controls')).display !== 'none');
    await until(page, () => location.hash === '#preset=b');
  });

  await check('lesson: no console errors', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
  await page.close();
}
