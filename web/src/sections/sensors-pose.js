// Sensors view, the live reconstruction: the pose in the three.js viewer, the latency
// from the bytes' arrival to the pose on screen, and the ground contacts of the lower
// trunk.
import { h, fmt, plural, card } from './ui.js';
import { drawContacts } from './sensors-plot.js';
import { SkeletonViewer, PALETTE } from '../viewer/skeleton-viewer.js';

const LATENCY_KEEP = 500;

function quantile(sorted, q) {
  if (!sorted.length) return NaN;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.round(q * (sorted.length - 1))));
  return sorted[i];
}

/**
 * Builds the live figure, the latency cards and the contacts figure; sets
 * `st.poseNote`, `st.showPoseSetup`, `st.onFrames`, `st.onContacts`.
 * @returns {{figure: HTMLElement, latency: HTMLElement, contacts: HTMLElement,
 *   frame: (now: number) => void, slow: () => void}} `frame` runs every animation frame,
 *   `slow` four times a second
 */
export function mountPose(st) {
  const { root, latencies, received } = st;
  const stage = h('div', { class: 'stage ss-stage', id: 'ss-stage' });
  const poseNote = h('div', { class: 'hint ss-pose-note', id: 'ss-pose-note' }, 'The pose appears once sensors at reconstruction sites stream and a knowledge base is chosen.');
  const latencyCards = h('div', { class: 'an-cards', id: 'ss-latency' });
  const contactsCanvas = h('canvas', { class: 'ss-contacts', id: 'ss-contacts', 'aria-label': 'ground contacts, last 10 s' });
  const contactsInfo = h('span', { class: 'an-readout', id: 'ss-contacts-info' });
  const setupEl = h('span', { class: 'an-readout', id: 'ss-setup' });
  const qualitySel = h('select', { id: 'ss-quality', 'aria-label': 'rendering quality' },
    h('option', { value: 'auto' }, 'quality: auto'), h('option', { value: 'high' }, 'quality: high'), h('option', { value: 'low' }, 'quality: low'));
  const liveFig = h('figure', { class: 'an-plot ss-live' },
    h('figcaption', {}, h('span', {}, 'Live reconstruction'), setupEl, qualitySel),
    stage, poseNote);
  const contactsFig = h('figure', { class: 'an-plot ss-contacts-fig' },
    h('figcaption', {}, h('span', {}, 'Ground contacts (lower trunk)'), contactsInfo), contactsCanvas,
    h('div', { class: 'hint' }, 'black: on the ground · white: in the air · grey: unreliable or not final yet'));
  st.poseNote = poseNote;

  let skeleton = null; // {names, parents, fk2, slot}
  let pendingPose = null;
  let renderedPose = null;
  /** Animation-frame intervals, for the automatic quality (the viewer's own needs it playing). */
  const rafMs = [];
  let lastRaf = 0;
  const contactState = { left: [], right: [], rateHz: 0, steps: 0 };

  /** The live worker's setup: the figure's caption, the skeleton, the note. */
  function showPoseSetup(m, setupText) {
    setupEl.textContent = `${setupText}${m.kdBuildMs !== null && m.kdBuildMs !== undefined ? ` · kd-tree ${m.kdBuildMs.toFixed(0)} ms` : ''}${st.baseInfo ? ` · base “${st.baseInfo.name}”` : ''}`;
    if (m.reconstruction && m.names && m.parents) setSkeleton(m.names, m.parents);
    poseNote.textContent = m.reconstruction ? 'waiting for the first frame…' : m.notes.join(' · ') || 'no reconstruction';
  }

  function setSkeleton(names, parents) {
    const joints = parents.length;
    if (skeleton && skeleton.joints === joints && skeleton.names.join() === names.join()) return;
    const fk2 = new Float32Array(2 * joints * 7);
    for (let i = 0; i < 2 * joints; i++) fk2[7 * i + 6] = 1; // identity quaternions (x y z w)
    skeleton = { names, parents, joints, fk2, slot: 0 };
    st.viewer ??= new SkeletonViewer(stage);
    const viewer = st.viewer;
    viewer.setMotions([{ name: 'live', color: PALETTE.reconstruction, fk: fk2, parents, names, frames: 2, rateHz: 1, syncFrame: 0 }]);
    viewer.playing = false;
    viewer.loop = false;
    viewer.follow = true;
    if (qualitySel.value !== 'auto') viewer.setQuality(qualitySel.value);
  }

  function onFrames(m) {
    st.frameCount = m.frames;
    st.totalFrames += m.count;
    // Frames reconstructed with both feet's contacts known (GCCMR with the live contacts).
    st.framesWithContacts = (st.framesWithContacts ?? 0) + (m.withContacts ?? 0);
    st.framesSinceReplay = (st.framesSinceReplay ?? 0) + m.count;
    if (m.fk) {
      received.push(performance.now() - m.arrivalMs);
      if (received.length > LATENCY_KEEP) received.shift();
    }
    if (m.fk && skeleton) pendingPose = m;
    root.dataset.frames = String(m.frames);
    st.lastFrameMsg = m;
  }

  function onContacts(m) {
    const L = contactState.left;
    const R = contactState.right;
    for (let i = 0; i < m.left.length; i++) {
      L.push(m.left[i]);
      R.push(m.right[i]);
    }
    const keep = Math.ceil(12 * (m.rateHz || 100));
    if (L.length > 2 * keep) {
      L.splice(0, L.length - keep);
      R.splice(0, R.length - keep);
    }
    contactState.rateHz = m.rateHz;
    contactState.steps = m.steps;
    // The largest delay of the final states behind the trunk's newest sample.
    if (m.lagS >= 0 && m.left.length) st.contactsLagMaxS = Math.max(st.contactsLagMaxS ?? 0, m.lagS);
    contactState.dirty = true;
  }

  function latencyCardsRender() {
    const sorted = latencies.slice().sort((a, b) => a - b);
    const last = latencies[latencies.length - 1];
    const ms = (key, label, v, note) => card(key, label, fmt(v, 0, ' ms'), { value: v, note });
    const lastFrameMsg = st.lastFrameMsg;
    const fps = lastFrameMsg ? lastFrameMsg.frames : 0;
    latencyCards.replaceChildren(
      ms('latency-last', 'latency, last', last, 'bytes in → pose on screen'),
      ms('latency-median', 'median', quantile(sorted, 0.5), `of the last ${sorted.length}`),
      ms('latency-p95', 'p95', quantile(sorted, 0.95), 'of the same frames'),
      card('frames', 'frames (25 Hz)', fps.toLocaleString('en'), { value: fps, note: lastFrameMsg ? `${fmt(lastFrameMsg.workMs / Math.max(1, lastFrameMsg.count), 1, ' ms')} per frame in the worker, ${fmt(lastFrameMsg.lagMs, 0, ' ms')} after the bytes` : 'assembled from the sensors' }));
    root.dataset.latencyMedian = String(quantile(sorted, 0.5));
    root.dataset.latencyP95 = String(quantile(sorted, 0.95));
    root.dataset.latencyCount = String(sorted.length);
  }

  qualitySel.addEventListener('change', () => st.viewer?.setQuality(qualitySel.value));

  function frame(now) {
    const viewer = st.viewer;
    // Automatic quality: the lighter one when 6 of the last 8 frames took over 40 ms.
    if (lastRaf) {
      rafMs.push(now - lastRaf);
      if (rafMs.length > 8) rafMs.shift();
      if (viewer && qualitySel.value === 'auto' && viewer.quality === 'high' && rafMs.length === 8 && rafMs.filter((x) => x > 40).length >= 6 && root.dataset.pose === 'true') {
        viewer.setQuality('low');
        viewer.qualityMode = 'auto';
      }
    }
    lastRaf = now;
    // The pose set in the previous animation frame is on screen now.
    if (renderedPose) {
      latencies.push(now - renderedPose.arrivalMs);
      if (latencies.length > LATENCY_KEEP) latencies.shift();
      renderedPose = null;
    }
    if (pendingPose && viewer && skeleton) {
      const m = pendingPose;
      pendingPose = null;
      const n = skeleton.joints * 7;
      if (m.fk.length === n) {
        skeleton.slot ^= 1;
        skeleton.fk2.set(m.fk, skeleton.slot * n);
        viewer.setFrame(skeleton.slot);
        if (!skeleton.framed) {
          skeleton.framed = true;
          viewer.resetView();
        }
        renderedPose = m;
        root.dataset.pose = 'true';
        if (poseNote.textContent) poseNote.textContent = '';
      }
    }
  }

  function contactsFrame() {
    if (contactState.dirty && contactState.rateHz) {
      contactState.dirty = false;
      drawContacts(contactsCanvas, contactState.left, contactState.right, contactState.rateHz, 10);
      const L = contactState.left[contactState.left.length - 1];
      const R = contactState.right[contactState.right.length - 1];
      const word = (x) => ['unreliable', 'on the ground', 'in the air'][x] ?? '—';
      contactsInfo.textContent = `${plural(contactState.steps, 'step')} · left ${word(L)}, right ${word(R)}`;
      root.dataset.steps = String(contactState.steps);
    }
  }

  function slow() {
    if (latencies.length || st.lastFrameMsg) latencyCardsRender();
  }

  Object.assign(st, { showPoseSetup, onFrames, onContacts });
  return { figure: liveFig, latency: latencyCards, contacts: contactsFig, frame, contactsFrame, slow };
}
