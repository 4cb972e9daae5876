// PoseEditCommand: one undoable change of the pose (a gizmo drag, pin or unpin, reset to rest).
// Holds the pose entries of the joints it touched before and after, and the names of the STGM
// states saved on the server before and after it (protocol/README.md 3.2): the structure's
// state depends on the path of edits, so undo restores the state saved before the edit and
// redo the one saved before the undo, exactly. Undo sends the "before" entries (a free joint
// goes back to following the simulation), skipping joints the skeleton no longer has; once the
// server has dropped its saved states (a new skeleton), undo and redo only send the entries.
// `reset`: the edit returns the whole structure to rest (Reset to rest).

export class PoseEditCommand {
  constructor(session, state, label, before, after, { reset = false } = {}) {
    this.session = session;
    this.state = state;
    this.label = label;
    this.before = structuredClone(before);
    this.after = structuredClone(after);
    this.reset = reset;
    // A drag streamed live: its first edit saved the state before it.
    this.beforeState = session.takeEditStart();
    this.afterState = null;
    this.epoch = session.stateEpoch;
  }

  // First run, and redo.
  async execute() {
    const ops = {};
    if (this.afterState && this.#statesKept()) {
      ops.restore = this.afterState;
    } else {
      this.beforeState = this.session.newStateName();
      this.epoch = this.session.stateEpoch;
      ops.save = this.beforeState;
      if (this.reset) ops.reset = true;
    }
    try {
      await this.session.sendPose(this.#existing(this.after), false, ops);
    } finally {
      this.session.armStateSave();
    }
  }

  async undo() {
    const ops = {};
    if (this.beforeState && this.#statesKept()) {
      this.afterState = this.session.newStateName();
      ops.save = this.afterState;
      ops.restore = this.beforeState;
    }
    try {
      await this.session.sendPose(this.#existing(this.before), false, ops);
    } finally {
      this.session.armStateSave();
    }
  }

  #statesKept() {
    return this.epoch === this.session.stateEpoch;
  }

  #existing(entries) {
    return entries.filter((entry) => this.state.joint(entry.id) !== null);
  }
}
