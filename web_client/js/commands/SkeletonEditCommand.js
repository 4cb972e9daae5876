// SkeletonEditCommand: one undoable change of the skeleton (add, move, rename, delete a joint;
// link or unlink; stiffness). It keeps the skeleton before and after and sends the whole one to
// the server either way, so undo is exact whatever the edit was.
//
// Made from a `change` function, the command takes its "before" when it first runs, not when it
// is made: commands queue behind each other in the History, and an edit clicked while the
// previous one is still on its way must build on that one's result.

export class SkeletonEditCommand {
  // edit: {state, change(skeleton) -> void} (mutates a copy of the skeleton current at execution)
  //    or {before, after} (a drag whose result is known already).
  constructor(session, label, edit) {
    this.session = session;
    this.label = label;
    this.state = edit.state ?? null;
    this.change = edit.change ?? null;
    this.before = edit.before ? structuredClone(edit.before) : null;
    this.after = edit.after ? structuredClone(edit.after) : null;
  }

  execute() {
    if (!this.after) {
      this.before = structuredClone(this.state.skeleton);
      const after = structuredClone(this.before);
      this.change(after);
      this.after = after;
    }
    return this.session.commitSkeleton(structuredClone(this.after));
  }

  undo() {
    return this.session.commitSkeleton(structuredClone(this.before));
  }
}
