// Colors: the palette of weight regions (one distinct colour per joint, as in the paper's
// figures 5-9) and the heat map ramp of one joint's weight (0 blue -> 1 red).

import * as THREE from 'three';

const GOLDEN_ANGLE = 137.508 / 360;

// Distinct hues for neighbouring indices: golden-angle steps around the colour wheel.
export function regionColor(index, target = new THREE.Color()) {
  return target.setHSL((index * GOLDEN_ANGLE) % 1, 0.62, 0.58, THREE.SRGBColorSpace);
}

export function regionCss(index) {
  return `#${regionColor(index).getHexString()}`;
}

// weight in [0, 1]: dark blue, cyan, yellow, red.
const RAMP = [[0.12, 0.16, 0.52], [0.1, 0.7, 0.85], [0.98, 0.85, 0.2], [0.85, 0.12, 0.1]];

export function heatColor(weight, target = new THREE.Color()) {
  const t = Math.min(1, Math.max(0, weight)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(t));
  const f = t - i;
  const [a, b] = [RAMP[i], RAMP[i + 1]];
  return target.setRGB(a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f,
    a[2] + (b[2] - a[2]) * f, THREE.SRGBColorSpace);
}

export function heatCssGradient() {
  return `linear-gradient(to right, ${RAMP.map((c) => `rgb(${c.map((x) => Math.round(255 * x)).join(',')})`).join(', ')})`;
}
