// Analysis section: ground contacts, reconstruction and soft biometrics arrive with
// their issues; the panel lists what runs where.
import { h } from './dom.js';

export function mountAnalysis(root) {
  root.append(
    h('div', { class: 'panel' },
      h('h2', {}, 'Analysis'),
      h('ul', {},
        h('li', {}, 'Ground contacts from one lower-trunk IMU (time–frequency reassignment)'),
        h('li', {}, 'Full-body reconstruction from wrist and trunk accelerometers (kd-tree + lazy neighbourhood graph)'),
        h('li', {}, 'Gender, height and age from one walking step (random forests)'),
      ),
      h('p', { class: 'hint' }, 'Everything runs in this browser: nothing leaves the device.'),
    ),
  );
  return {};
}
