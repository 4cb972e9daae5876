// Toasts: the page's messages. Every server error reaches the user here in words, with what to
// do about it; errors stay until closed, information fades after a few seconds.

import { el } from './dom.js';

const INFO_MS = 4000;

export function mountToasts(container, state) {
  state.signals.message.add(({ level, text }) => {
    const close = el('button', { class: 'toast-close', title: 'Dismiss', 'aria-label': 'Dismiss' }, '×');
    const toast = el('div', { class: `toast toast-${level}`, role: level === 'error' ? 'alert' : 'status' },
      el('span', { class: 'toast-text' }, text), close);
    close.addEventListener('click', () => toast.remove());
    container.append(toast);
    while (container.children.length > 5) container.firstElementChild.remove();
    if (level !== 'error') setTimeout(() => toast.remove(), INFO_MS);
  });
}
