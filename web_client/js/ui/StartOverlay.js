// StartOverlay: how a model gets in. A panel with the server's samples and a file chooser (mesh
// or saved session), shown at start and from the "Open" button; and a drop target: a mesh or
// session file dropped anywhere on the page opens it.

import { el } from './dom.js';
import { describeError, UPLOAD_FORMAT_NAMES, UPLOAD_FORMATS } from '../net/Protocol.js';

const SESSION_FILES = ['.json', '.tpsession'];

export function mountStartOverlay(overlay, state, actions, api) {
  const samples = overlay.querySelector('.samples');
  const fileInput = overlay.querySelector('input[type=file]');
  const hide = () => { overlay.hidden = true; };
  const show = () => { overlay.hidden = false; };
  // The chooser offers what the server accepts, and the text says the same.
  fileInput.accept = [...UPLOAD_FORMATS.map((format) => `.${format}`), ...SESSION_FILES].join(',');
  overlay.querySelector('.formats').textContent = UPLOAD_FORMAT_NAMES.join(', ');

  overlay.querySelector('.choose-file').addEventListener('click', () => fileInput.click());
  overlay.querySelector('.close').addEventListener('click', () => {
    if (state.session) hide();
  });
  fileInput.addEventListener('change', () => {
    const [file] = fileInput.files;
    fileInput.value = '';
    if (file) {
      hide();
      actions.openFile(file).then(() => { if (!state.session) show(); });
    }
  });

  api.samples().then((list) => {
    samples.replaceChildren(...list.map((sample) => el('button', {
      class: 'sample', 'data-sample': sample.name,
      onclick: () => {
        hide();
        actions.openSample(sample.name).then(() => { if (!state.session) show(); });
      },
    }, el('b', {}, sample.name), el('span', {}, sample.description))));
  }).catch((error) => {
    samples.replaceChildren(el('p', { class: 'muted' }, `No samples: ${describeError(error)}`));
  });

  let depth = 0;
  window.addEventListener('dragenter', (event) => {
    event.preventDefault();
    depth += 1;
    document.body.classList.add('dropping');
  });
  window.addEventListener('dragleave', () => {
    depth = Math.max(0, depth - 1);
    if (depth === 0) document.body.classList.remove('dropping');
  });
  window.addEventListener('dragover', (event) => event.preventDefault());
  window.addEventListener('drop', (event) => {
    event.preventDefault();
    depth = 0;
    document.body.classList.remove('dropping');
    const [file] = event.dataTransfer?.files ?? [];
    if (!file) return;
    hide();
    actions.openFile(file).then(() => { if (!state.session) show(); });
  });

  return { show, hide };
}
