// RegionBrush: the region brush of the Weights step on the canvas. While it is on, a press and
// drag over the model paints (orbit is off during a stroke): each pointer position takes the
// vertices within the brush radius of the surface point under it, the radius given in screen
// pixels and turned into model units at that point's depth (Viewport.pixelsPerUnit), so the
// brush covers what its circle covers on screen. The stroke shows at once in the region colour
// of the joint painted into (or uncoloured when erasing); on release its vertices go to
// Actions.paintRegions as one undoable command, and the server's regions replace the preview.
// A circle follows the pointer as the cursor.

import * as THREE from 'three';
import { Mode, WeightsStatus } from '../app/State.js';
import { regionColor } from './Colors.js';

const ERASE_COLOR = new THREE.Color(0.6, 0.6, 0.6);

export class RegionBrush {
  #state;
  #actions;
  #viewport;
  #meshView;
  #cursor;
  #stroke = null; // Set of vertex indices while a stroke runs
  #joint = null; // the joint id it paints into, null to erase (taken when the stroke starts)

  constructor({ state, actions, viewport, meshView }) {
    this.#state = state;
    this.#actions = actions;
    this.#viewport = viewport;
    this.#meshView = meshView;
    this.#cursor = document.createElement('div');
    this.#cursor.className = 'brush-cursor';
    this.#cursor.dataset.testid = 'brush-cursor';
    this.#cursor.hidden = true;
    viewport.container.append(this.#cursor);
    const canvas = viewport.canvas;
    // Capture on the window: runs before OrbitControls' own listener on the canvas.
    window.addEventListener('pointerdown', (event) => {
      if (event.target !== canvas || event.button !== 0 || !this.active) return;
      const vertices = this.#verticesAt(event.clientX, event.clientY);
      if (!vertices) return;
      viewport.orbit.enabled = false;
      this.#stroke = new Set();
      this.#joint = state.brush.erase ? null : state.selectedJoint()?.id ?? null;
      this.#add(vertices);
    }, true);
    canvas.addEventListener('pointermove', (event) => {
      this.#moveCursor(event);
      if (this.#stroke) this.#add(this.#verticesAt(event.clientX, event.clientY) ?? []);
    });
    canvas.addEventListener('pointerleave', () => { this.#cursor.hidden = true; });
    window.addEventListener('pointerup', () => this.#finish());
    window.addEventListener('pointercancel', () => this.#finish());
    for (const name of ['brushChanged', 'modeChanged', 'weightsChanged']) {
      state.signals[name].add(() => {
        this.#cursor.style.width = `${2 * state.brush.radiusPx}px`;
        this.#cursor.style.height = `${2 * state.brush.radiusPx}px`;
        if (!this.active) this.#cursor.hidden = true;
      });
    }
  }

  // Painting needs weights (their regions are what it edits) and the brush on, in the Weights
  // step.
  get active() {
    const s = this.#state;
    return s.brush.on && s.mode === Mode.WEIGHTS && s.session !== null
      && (s.weights === WeightsStatus.READY || s.weights === WeightsStatus.STALE);
  }

  #moveCursor(event) {
    if (!this.active) return;
    const rect = this.#viewport.container.getBoundingClientRect();
    this.#cursor.hidden = false;
    this.#cursor.style.left = `${event.clientX - rect.left}px`;
    this.#cursor.style.top = `${event.clientY - rect.top}px`;
  }

  // The vertices within the brush of the model point under the client point (null: off the model).
  #verticesAt(x, y) {
    const mesh = this.#meshView.mesh;
    if (!mesh) return null;
    const hit = this.#viewport.raycasterAt(x, y).intersectObject(mesh, false)[0];
    if (!hit) return null;
    const centre = this.#viewport.modelRoot.worldToLocal(hit.point.clone());
    const radius = this.#state.brush.radiusPx / this.#viewport.pixelsPerUnit(centre.toArray());
    const positions = this.#meshView.shownPositions();
    const out = [];
    const r2 = radius * radius;
    for (let v = 0; v * 3 < positions.length; v++) {
      const dx = positions[3 * v] - centre.x;
      const dy = positions[3 * v + 1] - centre.y;
      const dz = positions[3 * v + 2] - centre.z;
      if (dx * dx + dy * dy + dz * dz <= r2) out.push(v);
    }
    return out;
  }

  #add(vertices) {
    const fresh = vertices.filter((v) => !this.#stroke.has(v));
    for (const v of fresh) this.#stroke.add(v);
    this.#meshView.tint(fresh, this.#strokeColor());
  }

  #strokeColor() {
    const index = this.#joint === null ? -1 : this.#state.regions?.joints.indexOf(this.#joint) ?? -1;
    return index < 0 ? ERASE_COLOR : regionColor(index);
  }

  #finish() {
    const stroke = this.#stroke;
    if (!stroke) return;
    this.#stroke = null;
    this.#viewport.orbit.enabled = true;
    const state = this.#state;
    // Whatever the server answers, the regions it has are shown again afterwards.
    Promise.resolve(this.#actions.paintRegions(this.#joint, [...stroke].sort((a, b) => a - b)))
      .finally(() => state.setRegions(state.regions));
  }
}
