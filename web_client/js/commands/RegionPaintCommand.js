// RegionPaintCommand: one brush stroke of the Weights step (paint vertices into a joint's
// region, or erase them back to automatic), undoable. The first run sends the stroke itself
// (PUT /regions {joint, vertices}); undo and redo send the whole set of painted regions before
// or after it ({regions}), so each step is exact whatever happened in between.

import { paintedRegionsAfter } from '../net/Protocol.js';

export class RegionPaintCommand {
  // joint: the id painted into, or null to erase; vertices: mesh vertex indices, each once.
  constructor(session, state, joint, vertices) {
    this.session = session;
    this.state = state;
    this.joint = joint;
    this.vertices = [...vertices];
    this.label = joint ? `Paint ${this.vertices.length} vertices into ${joint}`
      : `Erase the paint of ${this.vertices.length} vertices`;
    this.before = null;
    this.after = null;
  }

  execute() {
    if (!this.after) {
      // Taken when it runs, not when made: it builds on the strokes queued before it.
      this.before = structuredClone(this.state.skeleton.regions ?? []);
      this.after = paintedRegionsAfter(this.before, this.joint, this.vertices);
      return this.session.paintRegions({ joint: this.joint, vertices: this.vertices }, this.after);
    }
    return this.session.paintRegions({ regions: this.after }, structuredClone(this.after));
  }

  undo() {
    return this.session.paintRegions({ regions: this.before }, structuredClone(this.before));
  }
}
