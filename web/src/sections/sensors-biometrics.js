// Sensors view, the live biometrics estimate: its model (stored in the database, trained
// on its lower-back recordings, or a file) and the gender, height and age cards.
import { h, fmt, plural, card } from './ui.js';
import { BiometricsClient } from '../clients/biometrics.js';
import { rateOf } from './sensors-list.js';

/**
 * Builds the model controls and the estimate's box; sets `st.onBiometrics`,
 * `st.loadStoredModel`.
 * @returns {{controls: Node[], box: HTMLElement}}
 */
export function mountLiveBiometrics(st, bridge) {
  const biometrics = new BiometricsClient(bridge);
  const { root, sensors } = st;
  const modelBtn = h('button', { type: 'button', id: 'ss-model' }, 'Train biometrics model');
  const modelFile = h('input', { type: 'file', id: 'ss-model-file', accept: '.bin,.fwbm', 'aria-label': 'biometrics model file' });
  const bioBox = h('div', { class: 'ss-bio', id: 'ss-bio' }, h('span', { class: 'hint' }, 'The biometrics estimate needs a model (train one, or load a file) and a few steps of the lower-trunk sensor.'));
  const controls = [
    h('div', { class: 'row' }, modelBtn),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, '…or load a model file'), modelFile),
  ];

  function onBiometrics(m) {
    if (m.error) {
      bioBox.replaceChildren(h('span', { class: 'warn' }, m.error));
      return;
    }
    const a = m.aggregate ?? {};
    const cls = (x) => (x ? `${x.name}` : '—');
    const conf = (x) => (x ? `confidence ${(100 * x.confidence).toFixed(0)} %, ${(100 * x.agreement).toFixed(0)} % of steps` : '');
    bioBox.replaceChildren(h('div', { class: 'an-cards' },
      card('gender', 'gender', cls(a.gender), { note: conf(a.gender) }),
      card('height', 'height', a.height_cm ? `${a.height_cm.mean.toFixed(0)} cm` : cls(a.height), { note: a.height_cm ? `± ${a.height_cm.sd.toFixed(0)} cm · ${cls(a.height)}` : conf(a.height) }),
      card('age', 'age', a.age_years ? `${a.age_years.mean.toFixed(0)} y` : cls(a.age), { note: a.age_years ? `± ${a.age_years.sd.toFixed(0)} y · ${cls(a.age)}` : conf(a.age) })),
    h('div', { class: 'hint' }, `from ${plural(m.steps ?? 0, 'step')} of the last ${fmt(m.windowS, 0, ' s')} of the lower-trunk sensor${st.modelInfo?.subjects ? ` · the model knows ${st.modelInfo.subjects} subjects: one of them walking is recognised more than estimated` : ''}`));
    root.dataset.biometrics = 'true';
  }

  modelBtn.addEventListener('click', async () => {
    modelBtn.disabled = true;
    const trunk = [...sensors.values()].find((s) => s.site === 'trunk');
    bioBox.replaceChildren(h('span', { class: 'hint' }, 'training a model on the database’s lower-back recordings (the gait method, 400 trees per task)…'));
    try {
      // The method measured best on people the model has never seen (docs/biometrics.md):
      // gravity-aligned step features, so the sensor's mounting does not matter.
      const info = await biometrics.train({ placement: 'lb', rateHz: trunk ? rateOf(trunk) ?? undefined : undefined, featureSet: 'gait-step' });
      const bytes = await biometrics.modelBytes({ modelId: info.modelId });
      await st.live.model({ bytes: bytes.buffer }, { transfer: [bytes.buffer] });
      st.modelInfo = { id: `trained ${info.modelId}`, subjects: info.trainedSubjects };
      bioBox.replaceChildren(h('span', { class: 'hint' }, `model trained on ${plural(info.trainedSteps, 'step')} of ${plural(info.trainedSubjects, 'subject')} (gait method, features ${info.featureSet}); the estimate comes after a few steps of the lower-trunk sensor.`));
      st.scheduleConfigure();
      st.configured = null;
    } catch (err) {
      bioBox.replaceChildren(h('span', { class: 'warn' }, `no biometrics model: ${err.message}`));
    } finally {
      modelBtn.disabled = false;
    }
  });
  /** With no model yet, a lower-back model stored in the database is loaded (the demo
   * image has one): the estimate then needs no click. */
  async function loadStoredModel() {
    if (st.modelInfo) return;
    try {
      const stored = await biometrics.storedModels();
      const m = stored.find((x) => x.placement === 'lb');
      if (!m || st.modelInfo) {
        if (!m) bioBox.replaceChildren(h('span', { class: 'hint' }, 'No biometrics model in this database yet: '), h('button', { type: 'button', id: 'ss-model-first', onclick: () => modelBtn.click() }, 'Train one on its lower-back recordings'));
        return;
      }
      const bytes = await biometrics.storedModelBytes({ name: m.name });
      await st.live.model({ bytes: bytes.buffer }, { transfer: [bytes.buffer] });
      st.modelInfo = { id: `stored ${m.name}`, subjects: m.trainedSubjects, synthesized: m.synthesized, name: m.name };
      bioBox.replaceChildren(h('span', { class: 'hint' }, `model “${m.name}” from the database: ${plural(m.trainedSubjects, 'subject')}${m.synthesized ? ' (synthesized)' : ''}; the estimate comes after a few steps of the lower-trunk sensor.`));
      root.dataset.model = m.name;
      st.configured = null;
      st.scheduleConfigure();
    } catch (err) {
      bioBox.replaceChildren(h('span', { class: 'warn' }, `the stored biometrics model could not be loaded: ${err.message}`));
    }
  }

  modelFile.addEventListener('change', async () => {
    const f = modelFile.files?.[0];
    if (!f) return;
    try {
      const bytes = await f.arrayBuffer();
      await st.live.model({ bytes }, { transfer: [bytes] });
      st.modelInfo = { id: `file ${f.name}` };
      bioBox.replaceChildren(h('span', { class: 'hint' }, `model ${f.name} loaded`));
      st.configured = null;
      st.scheduleConfigure();
    } catch (err) {
      bioBox.replaceChildren(h('span', { class: 'warn' }, `${f.name}: ${err.message}`));
    }
  });

  Object.assign(st, { onBiometrics, loadStoredModel });
  return { controls, box: bioBox };
}
