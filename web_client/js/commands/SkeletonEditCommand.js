// SkeletonEditCommand: one undoable change of the skeleton (add, move, rename, delete a joint;
// link or unlink; stiffness). It keeps the skeleton before and after and sends the whole one to
// the server either way, so undo is exact whatever the edit was.

export class SkeletonEditCommand {
  constructor(session, label, before, after) {
    this.session = session;
    this.label = label;
    this.before = structuredClone(before);
    this.after = structuredClone(after);
  }

  execute() {
    return this.session.commitSkeleton(structuredClone(this.after));
  }

  undo() {
    return this.session.commitSkeleton(structuredClone(this.before));
  }
}
