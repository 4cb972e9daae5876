// ProgressView: the bar over the viewport while something long runs (upload, mesh decode,
// weights). An unknown fraction shows a moving stripe instead of a percentage.

export function mountProgress(container, state) {
  const label = container.querySelector('.progress-label');
  const fill = container.querySelector('.progress-fill');
  state.signals.progressChanged.add((progress) => {
    container.hidden = !progress;
    if (!progress) return;
    const known = Number.isFinite(progress.fraction);
    container.classList.toggle('indeterminate', !known);
    fill.style.width = known ? `${Math.round(progress.fraction * 100)}%` : '30%';
    label.textContent = known ? `${progress.label} — ${Math.round(progress.fraction * 100)}%`
      : `${progress.label}…`;
  });
}
