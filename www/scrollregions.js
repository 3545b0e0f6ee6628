// Tables that scroll sideways (`.scroll` boxes): while one overflows, it is a focusable, named
// region (so the keyboard can scroll it: WCAG 2.1.1, axe-core's scrollable-region-focusable) and
// a hint under it says that it scrolls; while it fits, it is neither (no empty Tab stop).

/** The name of a region: its card's heading, and that it scrolls. */
function regionName(box) {
  const heading = box.closest('section, details')?.querySelector('h2, h3, summary');
  const what = heading ? heading.textContent.trim().replace(/\s+/g, ' ') : 'Table';
  return `${what} (scrolls sideways)`;
}

/** The hint shown under an overflowing box (created once, beside it). */
function hintFor(box) {
  let hint = box.nextElementSibling;
  if (!hint || !hint.classList.contains('scroll-hint')) {
    hint = document.createElement('p');
    hint.className = 'scroll-hint';
    hint.setAttribute('aria-hidden', 'true');
    hint.textContent = 'Scroll the table sideways for more columns ⇆';
    box.after(hint);
  }
  return hint;
}

/** Marks `box` as a scrolling region while its content is wider than it is. */
export function updateRegion(box) {
  const overflows = box.clientWidth > 0 && box.scrollWidth > box.clientWidth + 1;
  if (overflows === (box.dataset.overflow === 'true')) {
    if (overflows) box.setAttribute('aria-label', regionName(box));
    return;
  }
  box.dataset.overflow = String(overflows);
  if (overflows) {
    box.tabIndex = 0;
    box.setAttribute('role', 'region');
    box.setAttribute('aria-label', regionName(box));
  } else {
    box.removeAttribute('tabindex');
    box.removeAttribute('role');
    box.removeAttribute('aria-label');
  }
  hintFor(box).hidden = !overflows;
}

/** Watches every `.scroll` box of the page: its own size and its table's. */
export function attachScrollRegions(root = document) {
  const boxes = [...root.querySelectorAll('.scroll')];
  if (typeof ResizeObserver !== 'function') return;
  const observer = new ResizeObserver((entries) => {
    const seen = new Set();
    for (const e of entries) {
      const box = e.target.classList.contains('scroll') ? e.target : e.target.parentElement;
      if (box && !seen.has(box)) {
        seen.add(box);
        updateRegion(box);
      }
    }
  });
  for (const box of boxes) {
    observer.observe(box);
    for (const child of box.children) observer.observe(child);
  }
}
