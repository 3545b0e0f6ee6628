// Offline use: registers the service worker (sw.js), says in the footer whether the page is
// saved for offline use, and applies a new version at the next load.
//
// A new version (a new pkg/ or page file) is downloaded in the background during a visit with
// the network; the page then says that an update is ready, with a button to reload into it. At
// the next load it takes over by itself, provided no other tab still shows the old version (so
// two versions never share one cache), and the page reloads once into it. A lecture in progress
// is never switched: the new version only ever starts with a load.
//
// The state is in #offline-status: data-state is "unsupported", "installing", "ready",
// "update-ready", "update-waiting" (other tabs hold the old version), "update-failed" or
// "failed", and
// data-version the version the page runs under (from precache.js, through the worker).

import { firstResults } from './ui.js';

const STATUS_ID = 'offline-status';

/** The status line in the footer (created here, so the page's HTML needs no slot for it). */
function statusLine() {
  let p = document.getElementById(STATUS_ID);
  if (!p) {
    p = document.createElement('p');
    p.id = STATUS_ID;
    p.className = 'offline-status';
    p.setAttribute('aria-live', 'polite');
    (document.querySelector('footer.foot') ?? document.body).append(p);
  }
  return p;
}

/** Shows `text` (and an optional button) in the status line, with `state` for tests and styles. */
function show(state, text, button) {
  const p = statusLine();
  p.dataset.state = state;
  p.replaceChildren(document.createTextNode(text));
  if (button) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = button.label;
    b.addEventListener('click', button.onClick);
    p.append(' ', b);
  }
}

/** Sends `request` to `worker` and resolves to its answer (null if it gives none in time). */
function ask(worker, request) {
  return new Promise((resolve) => {
    const channel = new MessageChannel();
    const timer = setTimeout(() => resolve(null), 10000);
    channel.port1.onmessage = (e) => {
      clearTimeout(timer);
      channel.port1.close();
      resolve(e.data);
    };
    worker.postMessage({ type: 'ddpp-sw', request }, [channel.port2]);
  });
}

let applying = false;

/** Asks the waiting worker to take over; resolves to false when other tabs hold the old version. */
async function apply(worker) {
  applying = true;
  const answer = await ask(worker, 'activate');
  if (answer && answer.activating === true) return true;
  applying = false;
  return false;
}

/** Shows the state of `reg`: the version the page runs under, and whether a new one waits. */
async function describe(reg) {
  const worker = navigator.serviceWorker.controller ?? reg.active;
  const p = statusLine();
  let info = null;
  if (worker) {
    info = await ask(worker, 'version');
    if (info && typeof info.version === 'string') p.dataset.version = info.version;
  }
  if (reg.waiting && navigator.serviceWorker.controller) {
    if (p.dataset.state === 'update-waiting') return;
    show('update-ready', 'An update of this page is ready: it is used from the next load.', {
      label: 'Reload now',
      onClick: async () => {
        if (reg.waiting && !(await apply(reg.waiting))) waitingForTabs();
      },
    });
    return;
  }
  if (!worker || ['update-ready', 'update-waiting', 'update-failed'].includes(p.dataset.state)) return;
  show('ready', `Saved for offline use (version ${info?.version ?? '?'}).`);
}

/** Says that the update waits for the other tabs of the page to close. */
function waitingForTabs() {
  show('update-waiting', 'An update of this page is ready: it is used once the other tabs showing this page are closed.');
}

/** Follows an installing worker to its end: waiting (an update), active (the first copy) or failed. */
function follow(reg, worker) {
  if (!navigator.serviceWorker.controller) show('installing', 'Saving the page for offline use…');
  worker.addEventListener('statechange', () => {
    if (worker.state === 'redundant' && reg.installing !== worker && reg.waiting !== worker && reg.active !== worker) {
      if (navigator.serviceWorker.controller) show('update-failed', 'An update of this page could not be downloaded (the console of the service worker says why); this version stays saved for offline use.');
      else show('failed', 'This page could not be saved for offline use (the console of the service worker says why); it works online as usual.');
    } else if (worker.state === 'installed' || worker.state === 'activated') {
      describe(reg);
    }
  });
}

async function start() {
  navigator.serviceWorker.addEventListener('controllerchange', async () => {
    if (applying) location.reload();
    else {
      const reg = await navigator.serviceWorker.getRegistration('./');
      if (reg) describe(reg);
    }
  });
  // A version downloaded during an earlier visit: take it now, before the lecture starts.
  const earlier = await navigator.serviceWorker.getRegistration('./');
  if (earlier && earlier.waiting && navigator.serviceWorker.controller) {
    if (await apply(earlier.waiting)) return;
    waitingForTabs();
  }
  // The first visit downloads the files for offline use only once the page has shown its
  // results, so that the copy does not compete with the page's own start.
  await firstResults();
  const reg = await navigator.serviceWorker.register('sw.js', { scope: './', updateViaCache: 'none' });
  reg.addEventListener('updatefound', () => { if (reg.installing) follow(reg, reg.installing); });
  if (reg.installing) follow(reg, reg.installing);
  await describe(reg);
}

if ('serviceWorker' in navigator && window.isSecureContext) {
  start().catch((e) => {
    console.warn('ddpp: the service worker could not be registered', e);
    show('failed', 'This page could not be saved for offline use; it works online as usual.');
  });
} else {
  statusLine().dataset.state = 'unsupported';
}
