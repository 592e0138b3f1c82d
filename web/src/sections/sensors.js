// Sensors section: live IMUs over Web Serial arrive with the sensors issue; for now it
// reports whether this browser can talk to serial devices at all.
import { h } from './dom.js';

export function mountSensors(root) {
  const supported = 'serial' in navigator;
  root.append(
    h('div', { class: 'panel' },
      h('h2', {}, 'Sensors'),
      h('p', { class: supported ? 'ok' : 'warn', id: 'serial-support' },
        supported ? 'Web Serial is available in this browser.' : 'Web Serial is not available in this browser: use a Chromium-based browser (Chrome, Edge) on desktop to connect sensors.'),
      h('p', {}, 'Connecting up to four IMUs (wrists, lower trunk), calibration, recording and live reconstruction come with the live-sensors feature. Recordings can then be replayed here without hardware.'),
    ),
  );
  return { supported };
}
