// Lessons: a lecture through the page, one step at a time (docs/lessons.md has the format).
//
// `#lesson=paper&step=4` opens the built-in lesson (www/lessons/paper.json) at its 4th step;
// `#lesson=lessons/mine.json` opens a lesson file served next to the page (a relative path on the
// same origin only); a lesson opened from disk is `#lesson=local`. The file is checked in Rust
// (src/lesson.rs, `checkLesson` of the own-data module pkg/ddpp_own.js, loaded when the first
// lesson opens): every step's setting goes through the link decoder, and an error names the
// step and the field. A step loads its setting into the controls, shows its tab
// and panels, and points at one element; → ← PageDown PageUp (a presentation clicker's keys)
// move between steps, each a history entry, so the back button goes to the previous step.

import { panelCards } from './embed.js';
import { loadOwnModule } from './engine.js';
import { schema } from './schema.js';

/** Largest lesson file fetched or opened, in bytes: the module's (schema().lesson, lesson::MAX_BYTES), checked before the text is copied in. */
const maxLessonBytes = () => schema().lesson.maxBytes;
/** The name of the lesson opened from disk in this page. */
export const LOCAL = 'local';
const LARGE_KEY = 'ddpp.lessonLarge';
const NAME = /^[a-z0-9][a-z0-9-]{0,63}$/;
const PATH = /^(?:[A-Za-z0-9_-][A-Za-z0-9_.-]*\/){0,8}[A-Za-z0-9_-][A-Za-z0-9_.-]*\.json$/;
// The canvases of a curve highlight, by panel and index (noise: θw, θb, φ).
const CURVE_CANVAS = {
  noise: ['fig-noise-0', 'fig-noise-1', 'fig-noise-4'],
  excitation: ['fig-exc-0', 'fig-exc-1'],
  state: ['fig-state-0', 'fig-state-1', 'fig-state-2', 'fig-state-3', 'fig-state-4', 'fig-state-5'],
};

/** True when a hash (without '#') asks for a lesson. */
export function isLessonHash(hash) {
  return hash.split('&').some((kv) => kv.startsWith('lesson='));
}

/**
 * Reads `lesson=ID[&step=N]`: ID is a name (`paper` → lessons/paper.json), `local`, or a relative
 * path to a .json file; N is a step number from 1. Returns {id, url, step}; throws an Error that
 * says what is wrong. `base` is the page's URL (the origin a path must stay on).
 */
export function parseLessonHash(hash, base) {
  const parts = hash.split('&').filter(Boolean);
  let id = null;
  let step = 1;
  const seen = new Set();
  for (const part of parts) {
    const eq = part.indexOf('=');
    const key = eq < 0 ? part : part.slice(0, eq);
    if (key !== 'lesson' && key !== 'step') throw new Error(`lesson link: ${JSON.stringify(key.slice(0, 40))} is not part of a lesson link (only lesson and step are)`);
    if (seen.has(key)) throw new Error(`lesson link: ${key} is set twice`);
    seen.add(key);
    let value;
    try {
      value = decodeURIComponent(part.slice(eq + 1));
    } catch {
      throw new Error(`lesson link: ${key} is not correctly encoded`);
    }
    if (key === 'step') {
      if (!/^[1-9][0-9]{0,2}$/.test(value)) throw new Error(`lesson link: step must be a whole number from 1 (got ${JSON.stringify(value.slice(0, 20))})`);
      step = Number(value);
    } else {
      id = value;
    }
  }
  if (!id) throw new Error('lesson link: lesson is empty');
  if (id === LOCAL) return { id, url: null, step };
  let path;
  if (NAME.test(id)) path = `lessons/${id}.json`;
  else if (PATH.test(id) && !id.split('/').some((seg) => seg === '..' || seg === '.')) path = id;
  else throw new Error(`lesson link: ${JSON.stringify(id.slice(0, 60))} is neither a lesson name nor a relative path to a .json file next to the page`);
  const url = new URL(path, base);
  if (url.origin !== new URL(base).origin) throw new Error('lesson link: the lesson must come from the same site as the page');
  return { id, url: url.href, step };
}

/** True when a key press belongs to a control that uses the arrow keys itself (or to typing). */
function ownsKeys(target) {
  return Boolean(target?.closest?.('input, textarea, select, [contenteditable=""], [contenteditable="true"], [role="tab"], canvas, dialog'));
}

/** Creates an element with text only (no user text ever reaches innerHTML). */
function el(tag, props = {}, children = []) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'text') e.textContent = v;
    else if (k === 'cls') e.className = v;
    else e.setAttribute(k, v);
  }
  e.append(...children);
  return e;
}

/**
 * Wires the lesson player. `host` gives: loadSetting(hash) (fills the controls from a setting and runs; throws when it is not valid),
 * showTab(panelId), highlightPole(sub, index) (-1: none), leave() (writes the setting's hash),
 * result() and guarded(fn).
 */
export function attachLesson(host) {
  const bar = document.getElementById('lesson-bar');
  const launch = document.getElementById('lesson-launch');
  const cache = new Map(); // url or 'local' → checked lesson
  let checker = null; // the own-data module's checkLesson, once loaded
  const ui = {
    title: el('p', { cls: 'lesson-title', id: 'lesson-title' }),
    caption: el('p', { cls: 'lesson-caption', id: 'lesson-caption', 'aria-live': 'polite' }),
    count: el('span', { cls: 'lesson-count', id: 'lesson-count' }),
    prev: el('button', { type: 'button', id: 'lesson-prev', 'aria-label': 'Previous step', text: '← Previous' }),
    next: el('button', { type: 'button', id: 'lesson-next', 'aria-label': 'Next step', text: 'Next →', cls: 'primary' }),
    large: el('button', { type: 'button', id: 'lesson-large', 'aria-pressed': 'false', text: 'Larger type' }),
    leave: el('button', { type: 'button', id: 'lesson-leave', text: 'Leave the lesson' }),
    error: el('p', { cls: 'lesson-error', id: 'lesson-error', role: 'alert' }),
  };
  bar.replaceChildren(
    el('div', { cls: 'lesson-head' }, [ui.count, ui.title]),
    ui.caption,
    el('div', { cls: 'lesson-nav' }, [ui.prev, ui.next, ui.large, ui.leave]),
  );
  const file = el('input', { type: 'file', id: 'lesson-file', accept: '.json,application/json' });
  const fileLabel = el('label', { for: 'lesson-file', text: 'Open your own lesson (JSON):' });
  const start = el('a', { id: 'lesson-start', href: '#lesson=paper&step=1', text: 'Lesson: the paper in about 10 steps' });
  launch.replaceChildren(start, el('span', { cls: 'lesson-file' }, [fileLabel, file]), ui.error);

  const state = { lesson: null, id: null, step: 0, pendingMc: null, highlight: null, token: 0, reveal: false };

  const setError = (message) => {
    ui.error.textContent = message;
    ui.error.hidden = !message;
  };
  setError('');

  let large = false;
  try {
    large = sessionStorage.getItem(LARGE_KEY) === '1';
  } catch {
    large = false;
  }
  const applyLarge = () => {
    document.body.classList.toggle('lesson-large', large && Boolean(state.lesson));
    ui.large.setAttribute('aria-pressed', String(large));
  };

  async function load(where) {
    if (cache.has(where.url ?? LOCAL)) return cache.get(where.url ?? LOCAL);
    if (!where.url) throw new Error('the lesson opened from disk is no longer in this page: open the file again');
    const response = await fetch(where.url, { credentials: 'same-origin', mode: 'same-origin', redirect: 'error' });
    if (!response.ok) throw new Error(`the lesson ${where.id} could not be loaded (HTTP ${response.status})`);
    const text = await response.text();
    const lesson = await check(text);
    cache.set(where.url, lesson);
    return lesson;
  }

  async function check(text) {
    if (text.length > maxLessonBytes()) throw new Error(`lesson is ${text.length} characters long; at most ${maxLessonBytes()}`);
    checker ??= loadOwnModule().then(({ mod }) => mod.checkLesson).catch((e) => {
      checker = null;
      throw new Error(`the lesson checker could not be loaded (${e?.message ?? e})`);
    });
    return (await checker)(text);
  }

  /** Shows step `n` (from 1) of the current lesson. */
  function show(n) {
    const lesson = state.lesson;
    const step = lesson.steps[n - 1];
    state.step = n;
    document.body.classList.add('lesson');
    document.body.classList.toggle('lesson-controls', step.panels.includes('controls'));
    applyLarge();
    bar.hidden = false;
    ui.count.textContent = `${n} / ${lesson.steps.length}`;
    ui.title.textContent = `${lesson.title} · ${step.title}`;
    ui.caption.textContent = step.caption;
    ui.prev.disabled = n <= 1;
    ui.next.disabled = n >= lesson.steps.length;
    const only = step.panels.filter((p) => p !== 'controls');
    for (const { name, card } of panelCards()) {
      if (only.length && !only.includes(name)) card.setAttribute('data-lesson-hidden', '');
      else card.removeAttribute('data-lesson-hidden');
    }
    host.showTab(`panel-${step.tab}`);
    state.highlight = step.highlight ?? null;
    const pole = state.highlight?.kind === 'pole' ? state.highlight : null;
    host.highlightPole(pole ? pole.subsystem - 1 : -1, pole ? pole.index : -1);
    state.pendingMc = step.montecarlo ?? null;
    state.reveal = true;
    host.loadSetting(step.setting);
    mark();
  }

  /** Puts the highlight class on the step's element (the tables are rebuilt on every render). */
  function mark() {
    for (const e of document.querySelectorAll('.lesson-highlight')) e.classList.remove('lesson-highlight');
    const h = state.highlight;
    if (!h || !state.lesson) return;
    let target = null;
    if (h.kind === 'cell') {
      const metric = `${h.metric}${h.subsystem}`;
      target = [...document.querySelectorAll('#metrics td')].find((td) => td.dataset.col === h.solve && td.dataset.metric === metric) ?? null;
    } else if (h.kind === 'pole') {
      target = document.getElementById(`fig-pole-sub${h.subsystem}`)?.closest('figure') ?? null;
    } else if (h.kind === 'curve') {
      const id = CURVE_CANVAS[h.panel]?.[h.index];
      target = id ? document.getElementById(id)?.closest('figure') ?? null : null;
    }
    target?.classList.add('lesson-highlight');
    if (target && state.reveal) {
      // Once per step: bring the element into view (a wide table scrolls inside its card).
      state.reveal = false;
      target.scrollIntoView({ block: 'nearest', inline: 'nearest' });
    }
  }

  /** Starts the step's Monte Carlo once its setting has been run (the study runs the setting on screen). */
  function startPendingMc() {
    const mc = state.pendingMc;
    if (!mc) return;
    state.pendingMc = null;
    const seeds = document.getElementById('mc-seeds');
    const vary = document.getElementById('mc-vary');
    const run = document.getElementById('mc-run');
    if (!seeds || !vary || !run || run.disabled) return;
    seeds.value = String(mc.seeds);
    vary.value = mc.vary;
    seeds.dispatchEvent(new Event('input', { bubbles: true }));
    vary.dispatchEvent(new Event('change', { bubbles: true }));
    run.click();
  }

  /** Opens the lesson a hash names, at its step (the hash is the history entry: nothing is written). */
  async function open(hash) {
    const token = ++state.token;
    let where;
    try {
      where = parseLessonHash(hash, location.href);
    } catch (e) {
      return fail(e);
    }
    let lesson;
    try {
      lesson = await load(where);
    } catch (e) {
      if (token === state.token) fail(e);
      return undefined;
    }
    if (token !== state.token) return undefined;
    state.lesson = lesson;
    state.id = where.id;
    setError('');
    const n = Math.min(Math.max(1, where.step), lesson.steps.length);
    try {
      show(n);
    } catch (e) {
      fail(e);
    }
    return undefined;
  }

  function fail(e) {
    setError(`Lesson not opened: ${e?.message ?? e}`);
    if (!state.lesson) {
      close(false);
      host.nothingShown(); // a bad lesson link on a fresh page: the defaults, not an endless "Loading"
    }
  }

  /** Moves by `delta` steps, as a new history entry. */
  function go(delta) {
    if (!state.lesson) return;
    const n = state.step + delta;
    if (n < 1 || n > state.lesson.steps.length) return;
    const id = state.id === LOCAL ? LOCAL : encodeURIComponent(state.id).replace(/%2F/g, '/');
    history.pushState(null, '', `${location.pathname}${location.search}#lesson=${id}&step=${n}`);
    show(n);
  }

  /** Leaves the lesson: every panel and the controls come back; the setting stays. */
  function close(writeHash = true) {
    state.token += 1;
    state.lesson = null;
    state.highlight = null;
    state.pendingMc = null;
    bar.hidden = true;
    document.body.classList.remove('lesson', 'lesson-controls', 'lesson-large');
    for (const c of document.querySelectorAll('[data-lesson-hidden]')) c.removeAttribute('data-lesson-hidden');
    for (const e of document.querySelectorAll('.lesson-highlight')) e.classList.remove('lesson-highlight');
    host.highlightPole(-1, -1);
    if (writeHash) host.leave();
  }

  ui.prev.addEventListener('click', host.guarded(() => go(-1)));
  ui.next.addEventListener('click', host.guarded(() => go(1)));
  ui.leave.addEventListener('click', host.guarded(() => close(true)));
  ui.large.addEventListener('click', host.guarded(() => {
    large = !large;
    try {
      sessionStorage.setItem(LARGE_KEY, large ? '1' : '0');
    } catch {
      // Storage may be unavailable: the choice lasts for this page only.
    }
    applyLarge();
  }));
  document.addEventListener('keydown', host.guarded((e) => {
    if (!state.lesson || e.altKey || e.ctrlKey || e.metaKey || e.shiftKey || ownsKeys(e.target)) return;
    const delta = { ArrowRight: 1, PageDown: 1, ArrowLeft: -1, PageUp: -1 }[e.key];
    if (!delta) return;
    e.preventDefault();
    go(delta);
  }));
  file.addEventListener('change', host.guarded(async () => {
    const f = file.files?.[0];
    file.value = '';
    if (!f) return;
    try {
      if (f.size > maxLessonBytes()) throw new Error(`lesson is ${f.size} bytes long; at most ${maxLessonBytes()}`);
      const lesson = await check(await f.text());
      cache.set(LOCAL, lesson);
      setError('');
      history.pushState(null, '', `${location.pathname}${location.search}#lesson=${LOCAL}&step=1`);
      await open(`lesson=${LOCAL}&step=1`);
    } catch (e) {
      setError(`Lesson not opened: ${e?.message ?? e}`);
    }
  }));
  bar.hidden = true;

  return {
    open,
    close,
    /** True while a lesson is shown (the page then leaves the URL to the lesson). */
    active: () => Boolean(state.lesson),
    /** Re-applies the highlight after a render, and starts a step's Monte Carlo once its setting is on screen. */
    afterRender() {
      if (!state.lesson) return;
      mark();
      startPendingMc();
    },
    /** The lesson on screen and its step, for tests: {title, step, steps, caption} or null. */
    get current() {
      const l = state.lesson;
      return l ? { title: l.title, step: state.step, steps: l.steps.length, caption: l.steps[state.step - 1].caption, setting: l.steps[state.step - 1].setting } : null;
    },
  };
}
