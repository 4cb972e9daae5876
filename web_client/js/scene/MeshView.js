// MeshView: the model in the scene. One BufferGeometry for the session's mesh whose position and
// normal attributes are swapped between the rest shape (skeleton and weights steps, where joints
// are placed on the rest mesh) and the posed shape, which every frame overwrites in place: no
// geometry is created per frame, and bounds are updated so raycasts hit the shape on screen.
// Vertex colours show weight regions or one joint's weight as a heat map.

import * as THREE from 'three';
import { regionColor, heatColor } from './Colors.js';

const BASE_COLOR = new THREE.Color(0xb8bcc6);

export class MeshView {
  geometry = null;
  mesh = null;
  #rest = null; // {position, normal, bounds} attributes of the rest shape
  #posed = null; // {position, normal, bounds}, overwritten by every frame
  #showingRest = true;
  #onChange;
  #material;

  constructor(scene, onChange) {
    this.#onChange = onChange;
    this.#material = new THREE.MeshStandardMaterial({
      color: 0xffffff, roughness: 0.65, metalness: 0.05, vertexColors: true,
      side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    });
    this.group = new THREE.Group();
    scene.add(this.group);
  }

  get vertexCount() {
    return this.#rest ? this.#rest.position.count : 0;
  }

  // rest: {positions, normals, indices, bounds} decoded by the worker.
  setRest({ positions, normals, indices, bounds }) {
    if (this.mesh) {
      this.group.remove(this.mesh);
      this.geometry.dispose();
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setIndex(new THREE.BufferAttribute(indices, 1));
    this.#rest = { position: new THREE.BufferAttribute(positions, 3),
      normal: new THREE.BufferAttribute(normals, 3), bounds };
    const posedPosition = new THREE.BufferAttribute(positions.slice(), 3);
    posedPosition.setUsage(THREE.DynamicDrawUsage);
    const posedNormal = new THREE.BufferAttribute(normals.slice(), 3);
    posedNormal.setUsage(THREE.DynamicDrawUsage);
    this.#posed = { position: posedPosition, normal: posedNormal, bounds };
    const colors = new THREE.BufferAttribute(new Float32Array(positions.length), 3);
    geometry.setAttribute('color', colors);
    geometry.boundingBox = new THREE.Box3();
    geometry.boundingSphere = new THREE.Sphere();
    this.geometry = geometry;
    this.mesh = new THREE.Mesh(geometry, this.#material);
    this.mesh.name = 'model';
    this.group.add(this.mesh);
    this.#showingRest = !this.#showingRest; // force the attribute swap below
    this.showRest(!this.#showingRest);
    this.paintUniform();
  }

  // Rest shape (true) or the streamed posed shape (false).
  showRest(rest) {
    if (!this.geometry || rest === this.#showingRest) return;
    this.#showingRest = rest;
    const source = rest ? this.#rest : this.#posed;
    this.geometry.setAttribute('position', source.position);
    this.geometry.setAttribute('normal', source.normal);
    this.#setBounds(source.bounds);
    this.#onChange();
  }

  // A decoded frame: copied into the posed attributes (the caller recycles the arrays).
  applyFrame({ positions, normals, bounds }) {
    if (!this.#posed || positions.length !== this.#posed.position.array.length) return;
    this.#posed.position.array.set(positions);
    this.#posed.position.needsUpdate = true;
    this.#posed.normal.array.set(normals);
    this.#posed.normal.needsUpdate = true;
    this.#posed.bounds = bounds;
    if (!this.#showingRest) {
      this.#setBounds(bounds);
      this.#onChange();
    }
  }

  // The positions on screen now (the tests read them back to compare with the server's export).
  shownPositions() {
    return this.geometry ? this.geometry.attributes.position.array : new Float32Array();
  }

  restPositions() {
    return this.#rest ? [...this.#rest.position.array] : [];
  }

  paintUniform() {
    this.#paint(() => BASE_COLOR);
  }

  paintRegions(regions) {
    const color = new THREE.Color();
    this.#paint((v) => (regions[v] < 0 ? BASE_COLOR : regionColor(regions[v], color)));
  }

  paintHeat(weights) {
    const color = new THREE.Color();
    this.#paint((v) => heatColor(weights[v], color));
  }

  // Colours the given vertices (a brush stroke before the server's regions replace it).
  tint(vertices, color) {
    if (!this.geometry || vertices.length === 0) return;
    const colors = this.geometry.attributes.color;
    for (const v of vertices) colors.setXYZ(v, color.r, color.g, color.b);
    colors.needsUpdate = true;
    this.#onChange();
  }

  #paint(colorOf) {
    if (!this.geometry) return;
    const colors = this.geometry.attributes.color;
    for (let v = 0; v < colors.count; v++) {
      const c = colorOf(v);
      colors.setXYZ(v, c.r, c.g, c.b);
    }
    colors.needsUpdate = true;
    this.#onChange();
  }

  #setBounds({ min, max, center, radius }) {
    this.geometry.boundingBox.min.fromArray(min);
    this.geometry.boundingBox.max.fromArray(max);
    this.geometry.boundingSphere.center.fromArray(center);
    this.geometry.boundingSphere.radius = radius;
  }
}
