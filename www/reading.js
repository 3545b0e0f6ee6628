// Lecture-grade reading (issue 15, item 5): projector mode, the phone's quick bar, focusable
// scroll regions and the glossary. Each part is its own module; this starts them once the
// document is parsed (module scripts run after parsing).

import { attachProjector } from './projector.js';
import { attachQuickbar } from './quickbar.js';
import { attachScrollRegions } from './scrollregions.js';
import { attachGlossary } from './glossary.js';

attachProjector();
attachScrollRegions();
attachGlossary();
attachQuickbar();
