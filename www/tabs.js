// The results' tabs (WAI-ARIA tabs pattern): one panel shown at a time; ← → Home End move between
// tabs and activate them; the choice is kept for the session.

const KEY = 'ddpp.tab';

/** Wires the tab list `list`; `onChange(panelId)` runs after a panel is shown. */
export function attachTabs(list, onChange) {
  const tabs = [...list.querySelectorAll('[role="tab"]')];
  const select = (tab, focus) => {
    for (const t of tabs) {
      const on = t === tab;
      t.setAttribute('aria-selected', String(on));
      t.tabIndex = on ? 0 : -1;
      const panel = document.getElementById(t.getAttribute('aria-controls'));
      if (panel) panel.hidden = !on;
    }
    if (focus) tab.focus();
    try {
      sessionStorage.setItem(KEY, tab.id);
    } catch {
      // Storage may be unavailable (privacy settings, sandboxed iframes): the tab just is not kept.
    }
    onChange(tab.getAttribute('aria-controls'));
  };
  for (const t of tabs) {
    t.addEventListener('click', () => select(t, false));
    t.addEventListener('keydown', (e) => {
      const i = tabs.indexOf(t);
      const to = { ArrowRight: i + 1, ArrowLeft: i - 1, Home: 0, End: tabs.length - 1 }[e.key];
      if (to === undefined) return;
      e.preventDefault();
      select(tabs[(to + tabs.length) % tabs.length], true);
    });
  }
  let saved = null;
  try {
    saved = sessionStorage.getItem(KEY);
  } catch {
    saved = null;
  }
  const first = tabs.find((t) => t.id === saved) ?? tabs[0];
  if (first) select(first, false);
  return { select: (id) => { const t = tabs.find((x) => x.id === id || x.getAttribute('aria-controls') === id); if (t) select(t, false); } };
}
