// PoseEditCommand: one undoable change of the pose (a gizmo drag, pin or unpin, reset to rest).
// Holds the pose entries of the joints it touched before and after; undo sends the "before"
// entries (a free joint goes back to following the simulation), skipping joints the skeleton
// no longer has.

export class PoseEditCommand {
  constructor(session, state, label, before, after) {
    this.session = session;
    this.state = state;
    this.label = label;
    this.before = structuredClone(before);
    this.after = structuredClone(after);
  }

  execute() {
    return this.session.sendPose(this.#existing(this.after));
  }

  undo() {
    return this.session.sendPose(this.#existing(this.before));
  }

  #existing(entries) {
    return entries.filter((entry) => this.state.joint(entry.id) !== null);
  }
}
