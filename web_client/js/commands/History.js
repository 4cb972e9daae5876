// History: undo and redo of command objects (three.js editor pattern). A command has a `label`,
// `execute()` and `undo()`, both async because they change the session on the server. Commands
// run one after another, never interleaved; a command whose execute fails is not recorded.

export class History {
  #undo = [];
  #redo = [];
  #queue = Promise.resolve();
  #onChange;

  constructor(onChange) {
    this.#onChange = onChange;
  }

  get canUndo() {
    return this.#undo.length > 0;
  }

  get canRedo() {
    return this.#redo.length > 0;
  }

  get undoLabel() {
    return this.#undo.at(-1)?.label ?? null;
  }

  get redoLabel() {
    return this.#redo.at(-1)?.label ?? null;
  }

  // Runs the command and records it; rejects with its error (recording nothing) when it fails.
  execute(command) {
    return this.#enqueue(async () => {
      await command.execute();
      this.#undo.push(command);
      this.#redo = [];
    });
  }

  // Records a command whose effect already happened (a gizmo drag streamed live).
  record(command) {
    return this.#enqueue(async () => {
      this.#undo.push(command);
      this.#redo = [];
    });
  }

  undo() {
    return this.#enqueue(async () => {
      const command = this.#undo.pop();
      if (!command) return;
      try {
        await command.undo();
      } catch (error) {
        this.#undo.push(command);
        throw error;
      }
      this.#redo.push(command);
    });
  }

  redo() {
    return this.#enqueue(async () => {
      const command = this.#redo.pop();
      if (!command) return;
      try {
        await command.execute();
      } catch (error) {
        this.#redo.push(command);
        throw error;
      }
      this.#undo.push(command);
    });
  }

  clear() {
    this.#undo = [];
    this.#redo = [];
    this.#onChange();
  }

  #enqueue(step) {
    const run = this.#queue.then(step).then(() => true);
    this.#queue = run.catch(() => false);
    return run.finally(() => this.#onChange());
  }
}
