// Viewer section: the three.js canvas with the built-in walk computed by the wasm
// module's forward kinematics. The motion player issue fills in the rest.
import { h } from './dom.js';
import { SkeletonViewer, PALETTE } from '../viewer/skeleton-viewer.js';

export async function mountViewer(root, bridge) {
  const stage = h('div', { class: 'stage', dataset: { context: 'ok' } });
  const frameOut = h('output', { class: 'readout', 'aria-label': 'frame' }, '–');
  const playBtn = h('button', { type: 'button', title: 'Play / pause (space)' }, 'Pause');
  const followBox = h('input', { type: 'checkbox', checked: true, id: 'follow-root' });
  const resetBtn = h('button', { type: 'button' }, 'Reset view');
  const swatch = h('span', { class: 'swatch' });
  swatch.style.background = `#${PALETTE.groundTruth.toString(16).padStart(6, '0')}`;
  root.append(
    h('div', { class: 'toolbar' }, playBtn, resetBtn, h('label', {}, followBox, ' follow root'), frameOut),
    stage,
    h('div', { class: 'legend' }, swatch, ' built-in demo walk (21 joints, 60 Hz, forward kinematics in wasm)'),
  );

  const viewer = new SkeletonViewer(stage);
  const { names, parents, positions, frames, rateHz } = await bridge.call('demoWalk', { frames: 600, rateHz: 60 });
  viewer.setMotion({ names, parents, positions, frames, rateHz, name: 'demo walk' });
  viewer.onFrame = (f) => {
    frameOut.value = `frame ${f + 1}/${frames} · ${(f / rateHz).toFixed(2)} s`;
  };

  const togglePlay = () => {
    viewer.playing = !viewer.playing;
    playBtn.textContent = viewer.playing ? 'Pause' : 'Play';
  };
  playBtn.addEventListener('click', togglePlay);
  resetBtn.addEventListener('click', () => viewer.resetView());
  followBox.addEventListener('change', () => (viewer.follow = followBox.checked));
  window.addEventListener('keydown', (e) => {
    if (root.hidden || e.target.closest?.('input, textarea, select')) return;
    if (e.code === 'Space') {
      e.preventDefault();
      togglePlay();
    }
  });
  window.addEventListener('fewimu:section', (e) => e.detail === 'viewer' && viewer.resize());
  return viewer;
}
