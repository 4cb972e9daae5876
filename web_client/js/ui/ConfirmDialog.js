// ConfirmDialog: asks before something that cannot be taken back (opening another model over
// unsaved work). An in-page modal rather than window.confirm, so it looks like the page, names
// its buttons by what they do, and can be driven by the end-to-end tests in every browser.
// While it is open it has the keyboard: Esc cancels, no shortcut reaches the page.

export function mountConfirmDialog(overlay) {
  const title = overlay.querySelector('.confirm-title');
  const text = overlay.querySelector('.confirm-text');
  const accept = overlay.querySelector('.confirm-accept');
  const cancel = overlay.querySelector('.confirm-cancel');
  let answer = null; // resolves the open question

  const close = (agreed) => {
    if (!answer) return;
    overlay.hidden = true;
    const resolve = answer;
    answer = null;
    resolve(agreed);
  };
  accept.addEventListener('click', () => close(true));
  cancel.addEventListener('click', () => close(false));
  overlay.addEventListener('click', (event) => {
    if (event.target === overlay) close(false);
  });
  window.addEventListener('keydown', (event) => {
    if (!answer) return;
    event.stopPropagation();
    if (event.key === 'Escape') {
      event.preventDefault();
      close(false);
    }
  }, true);

  // question: {title, text, accept}; resolves to true when the user accepts.
  return (question) => {
    close(false); // one question at a time: a newer one replaces the older
    title.textContent = question.title;
    text.textContent = question.text;
    accept.textContent = question.accept;
    overlay.hidden = false;
    cancel.focus();
    return new Promise((resolve) => { answer = resolve; });
  };
}
