// The packing viewer: every sphere one instance of a single mesh (three.js InstancedMesh: one
// draw call for 1e5 spheres), orbit and zoom (OrbitControls, arrow keys too), colour by contact
// number Z or by height on viridis (perceptually uniform, readable with the common colour-vision
// deficiencies), rattlers (Z < 2) hidden on demand, the periodic box and the measurement slab.
// It draws only when something changed (no animation loop), so an idle page costs nothing.
import { interpolateViridis } from 'd3-scale-chromatic';
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { getBinary } from './api.js';
import { h, notice } from './dom.js';
import { decodePacking } from './packing.js';

const RATTLER_Z = 2; // fewer than 2 contacts (docs/physics.md 5)
const Z_SCALE_MAX = 8; // Z runs 0..8 in these beds; higher values take the top colour
// Fewer triangles per sphere in big beds (a sphere is then a few pixels wide): icosahedra of
// 180 triangles below DETAILED_BELOW spheres, 80 below COARSE_FROM, 20 below COARSEST_FROM and an
// octahedron's 8 from there on (at 1e5 a sphere is 3 to 5 pixels wide: 0.8 million triangles in
// all instead of 2 million). In software GL this did not measurably shorten a mesh frame
// (docs/dashboard.md, Speed), so points stay the default from POINTS_FROM spheres.
const DETAILED_BELOW = 20000;
const COARSE_FROM = 50000;
const COARSEST_FROM = 100000;
const sphereGeometry = (n) => (n >= COARSEST_FROM ? new THREE.OctahedronGeometry(1, 0)
  : new THREE.IcosahedronGeometry(1, n < DETAILED_BELOW ? 2 : n < COARSE_FROM ? 1 : 0));
// From POINTS_FROM spheres on, the default drawing is one shaded point sprite per sphere
// (THREE.Points: one vertex each instead of 20 triangles), for machines without a fast GPU; the
// mesh stays one choice away. Sprites are sized by the mean radius (one r_p per bed here) and
// overlap by their centres' depth, not exactly where two spheres cut each other.
const POINTS_FROM = 50000;
// A frame slower than SLOW_FRAME_MS (software GL, a weak GPU, a big bed) makes the viewer draw at
// MOVING_SCALE of its resolution while the view is being dragged or zoomed (a quarter of the
// pixels to shade), and once more at full resolution when the motion ends. On a GPU that draws a
// frame in time nothing changes.
const SLOW_FRAME_MS = 40;
const MOVING_SCALE = 0.5;

export async function mountViewer(box, url) {
  const status = h('p', { class: 'muted', 'aria-live': 'polite' }, 'loading the packing…');
  box.append(status);
  let p;
  try {
    p = decodePacking(await getBinary(url));
  } catch (err) {
    status.replaceWith(notice('error', 'The packing could not be read: ' + (err.message || err)));
    return null;
  }
  const canvas = h('canvas', { id: 'packing-canvas', tabindex: 0, role: 'img',
    'aria-label': 'three-dimensional view of ' + p.n + ' spheres; drag to turn, wheel or + and − to zoom, arrow keys pan, Shift with the arrow keys turns' });
  const colourBy = h('select', { id: 'colour-by' }, h('option', { value: 'z' }, 'contact number Z'), h('option', { value: 'height' }, 'height'));
  const hideRattlers = h('input', { type: 'checkbox', id: 'hide-rattlers' });
  const showSlab = h('input', { type: 'checkbox', id: 'show-slab', checked: true });
  const drawAs = h('select', { id: 'draw-as' }, h('option', { value: 'mesh' }, 'spheres (mesh)'), h('option', { value: 'points' }, 'points (fast)'));
  drawAs.value = p.n >= POINTS_FROM ? 'points' : 'mesh';
  const resetView = h('button', { type: 'button', id: 'reset-view' }, 'Reset view');
  const zoomIn = h('button', { type: 'button', id: 'zoom-in', 'aria-label': 'Zoom in' }, '+');
  const zoomOut = h('button', { type: 'button', id: 'zoom-out', 'aria-label': 'Zoom out' }, '−');
  const legend = h('div', { class: 'legend', id: 'packing-legend' });
  const counts = h('p', { class: 'muted', id: 'packing-counts' });
  status.replaceWith(h('div', { class: 'toolbar' },
    h('label', { for: 'colour-by' }, 'Colour by', colourBy),
    h('label', { for: 'draw-as' }, 'Draw as', drawAs),
    h('label', { for: 'hide-rattlers' }, h('span', {}, 'Hide rattlers (Z < 2)'), hideRattlers),
    h('label', { for: 'show-slab' }, h('span', {}, 'Show measurement slab'), showSlab),
    zoomIn, zoomOut, resetView),
  h('div', { class: 'viewer-wrap' }, canvas), legend, counts);

  // Scene units are mean radii, so the camera's near/far and the controls work at any r_p.
  let rMean = 0;
  for (let i = 0; i < p.n; i++) rMean += p.radius[i] / p.n;
  const u = 1 / (rMean || 1);
  const L = p.boxSide * u, H = p.boxHeight * u;
  let zTop = 0;
  for (let i = 0; i < p.n; i++) zTop = Math.max(zTop, p.position[3 * i + 2] * u);

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: p.n < DETAILED_BELOW, preserveDrawingBuffer: true });
  const fullRatio = Math.min(window.devicePixelRatio || 1, 2);
  renderer.setPixelRatio(fullRatio);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x101418);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 100 * Math.max(L, H, 1));
  scene.add(new THREE.HemisphereLight(0xffffff, 0x444455, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, 0.6, 1.6);
  scene.add(sun);

  const geometry = sphereGeometry(p.n);
  const material = new THREE.MeshLambertMaterial();
  const mesh = new THREE.InstancedMesh(geometry, material, p.n);
  mesh.instanceMatrix.setUsage(THREE.StaticDrawUsage);
  // The bed's z is up; three.js looks along -z with y up: the group turns z up.
  const world = new THREE.Group();
  world.rotation.x = -Math.PI / 2;
  world.position.set(-L / 2, 0, L / 2);
  world.add(mesh);
  const pointGeometry = new THREE.BufferGeometry();
  pointGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * p.n), 3));
  pointGeometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * p.n), 3));
  const ball = ballTexture();
  // PointsMaterial scales a sprite by (canvas height / 2) / depth; a sphere of radius 1 at that
  // depth spans (canvas height / 2) / (depth tan(fov / 2)) pixels: hence the size.
  const pointMaterial = new THREE.PointsMaterial({ size: 2 / Math.tan((camera.fov * Math.PI) / 360), sizeAttenuation: true,
    vertexColors: true, map: ball, alphaTest: 0.5 });
  const points = new THREE.Points(pointGeometry, pointMaterial);
  world.add(points);
  scene.add(world);

  const boxLines = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxGeometry(L, L, H)),
    new THREE.LineBasicMaterial({ color: 0x8899aa }));
  boxLines.position.set(L / 2, L / 2, H / 2);
  world.add(boxLines);
  const slab = new THREE.Group();
  if (Number.isFinite(p.slabMin) && Number.isFinite(p.slabMax)) {
    for (const zs of [p.slabMin, p.slabMax]) {
      const plane = new THREE.Mesh(new THREE.PlaneGeometry(L, L), new THREE.MeshBasicMaterial({
        color: 0xffb000, transparent: true, opacity: 0.18, side: THREE.DoubleSide, depthWrite: false }));
      plane.position.set(L / 2, L / 2, zs * u);
      const edge = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.PlaneGeometry(L, L)), new THREE.LineBasicMaterial({ color: 0xffb000 }));
      edge.position.copy(plane.position);
      slab.add(plane, edge);
    }
  } else {
    showSlab.disabled = true;
    showSlab.checked = false;
  }
  world.add(slab);

  const controls = new OrbitControls(camera, canvas);
  controls.listenToKeyEvents(canvas);
  controls.keyPanSpeed = 20;
  function home() {
    const span = Math.max(L, zTop, 1);
    controls.target.set(0, zTop / 2, 0);
    camera.position.set(1.6 * span, zTop / 2 + 0.9 * span, 1.9 * span);
    controls.update();
  }

  let drawn = 0;
  const m4 = new THREE.Matrix4(), colour = new THREE.Color(), q = new THREE.Quaternion(), pos = new THREE.Vector3(), scl = new THREE.Vector3();
  function fill() {
    const byHeight = colourBy.value === 'height';
    const asPoints = drawAs.value === 'points';
    const pp = pointGeometry.attributes.position.array, pc = pointGeometry.attributes.color.array;
    let k = 0;
    for (let i = 0; i < p.n; i++) {
      if (hideRattlers.checked && p.z[i] < RATTLER_Z) continue;
      const r = p.radius[i] * u;
      pos.set(p.position[3 * i] * u, p.position[3 * i + 1] * u, p.position[3 * i + 2] * u);
      const t = byHeight ? (zTop > 0 ? pos.z / zTop : 0) : Math.min(p.z[i], Z_SCALE_MAX) / Z_SCALE_MAX;
      colour.set(interpolateViridis(t));
      if (asPoints) {
        pos.toArray(pp, 3 * k);
        colour.toArray(pc, 3 * k);
      } else {
        scl.set(r, r, r);
        mesh.setMatrixAt(k, m4.compose(pos, q, scl));
        mesh.setColorAt(k, colour);
      }
      k++;
    }
    mesh.visible = !asPoints;
    points.visible = asPoints;
    if (asPoints) {
      pointMaterial.size = (2 * rMean * u) / Math.tan((camera.fov * Math.PI) / 360);
      pointGeometry.setDrawRange(0, k);
      pointGeometry.attributes.position.needsUpdate = true;
      pointGeometry.attributes.color.needsUpdate = true;
      pointGeometry.computeBoundingSphere();
    } else {
      mesh.count = k;
      mesh.instanceMatrix.needsUpdate = true;
      if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
    }
    drawn = k;
    slab.visible = showSlab.checked;
    paintLegend(byHeight, k);
  }
  function paintLegend(byHeight, shown) {
    if (byHeight) {
      const stops = Array.from({ length: 11 }, (_, i) => interpolateViridis(i / 10)).join(', ');
      legend.replaceChildren(h('span', {}, 'height 0'), h('span', { class: 'bar', style: 'background: linear-gradient(to right, ' + stops + ')' }),
        h('span', {}, (zTop * rMean * 1e6).toPrecision(3) + ' µm'));
    } else {
      const zs = new Map();
      for (let i = 0; i < p.n; i++) zs.set(p.z[i], (zs.get(p.z[i]) || 0) + 1);
      legend.replaceChildren(h('span', {}, 'Z:'), ...[...zs.keys()].sort((a, b) => a - b).map((z) =>
        h('span', { 'data-z': z }, h('span', { class: 'swatch', style: 'background:' + interpolateViridis(Math.min(z, Z_SCALE_MAX) / Z_SCALE_MAX) }),
          ' ' + z + (z >= Z_SCALE_MAX ? '+' : '') + ' (' + zs.get(z) + ')')));
    }
    let rattlers = 0;
    for (let i = 0; i < p.n; i++) if (p.z[i] < RATTLER_Z) rattlers++;
    // The whole bed's rattlers, the floor's and the top's included: the result panel's count is of
    // the measurement slab alone, so the two differ and each says which it is.
    counts.textContent = shown + ' of ' + p.n + ' spheres drawn; ' + rattlers + ' rattlers in the whole bed (Z < 2)' +
      (Number.isFinite(p.slabMin) ? '; measurement slab ' + (p.slabMin * 1e6).toPrecision(3) + '–' + (p.slabMax * 1e6).toPrecision(3) + ' µm' : '');
  }

  let pending = false;
  let moving = false, lastFullFrameMs = 0;
  function draw() {
    const ratio = moving && lastFullFrameMs > SLOW_FRAME_MS ? fullRatio * MOVING_SCALE : fullRatio;
    if (renderer.getPixelRatio() !== ratio) renderer.setPixelRatio(ratio);
    pending = false;
    const w = canvas.clientWidth, hgt = canvas.clientHeight;
    if (canvas.width !== Math.round(w * renderer.getPixelRatio()) || canvas.height !== Math.round(hgt * renderer.getPixelRatio())) {
      renderer.setSize(w, hgt, false);
      camera.aspect = w / Math.max(hgt, 1);
      camera.updateProjectionMatrix();
    }
    const t0 = performance.now();
    renderer.render(scene, camera);
    // What was drawn, for the browser test and the benchmark: instances, triangles, and the
    // frame's time to a finished image (a one-pixel read waits for the GPU).
    const gl = renderer.getContext();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
    const frameMs = performance.now() - t0;
    if (ratio === fullRatio) lastFullFrameMs = frameMs;
    canvas.dataset.frameMs = frameMs.toFixed(1);
    canvas.dataset.pixelRatio = String(ratio);
    canvas.dataset.spheres = String(drawn);
    canvas.dataset.drawAs = drawAs.value;
    canvas.dataset.points = String(renderer.info.render.points);
    canvas.dataset.triangles = String(renderer.info.render.triangles);
    canvas.dataset.trianglesPerSphere = String(geometry.index ? geometry.index.count / 3 : geometry.attributes.position.count / 3);
    canvas.dataset.frames = String(Number(canvas.dataset.frames || 0) + 1);
  }
  const request = () => {
    if (!pending) {
      pending = true;
      requestAnimationFrame(draw);
    }
  };
  controls.addEventListener('change', request);
  controls.addEventListener('start', () => { moving = true; });
  controls.addEventListener('end', () => { moving = false; request(); });
  const resize = new ResizeObserver(request);
  resize.observe(canvas);
  for (const el of [colourBy, drawAs, hideRattlers, showSlab]) el.addEventListener('change', () => { fill(); request(); });
  resetView.addEventListener('click', () => { home(); request(); });
  // Zoom from the keyboard too (+ and − on the focused picture): the camera moves along its line
  // of sight to the target, as the wheel does.
  const zoom = (factor) => {
    camera.position.sub(controls.target).multiplyScalar(factor).add(controls.target);
    controls.update();
  };
  zoomIn.addEventListener('click', () => zoom(0.8));
  zoomOut.addEventListener('click', () => zoom(1.25));
  canvas.addEventListener('keydown', (e) => {
    if (e.key === '+' || e.key === '=') zoom(0.8);
    else if (e.key === '-') zoom(1.25);
  });
  fill();
  home();
  draw();
  return {
    dispose() {
      resize.disconnect();
      controls.dispose();
      geometry.dispose();
      material.dispose();
      pointGeometry.dispose();
      pointMaterial.dispose();
      ball.dispose();
      renderer.dispose();
    },
  };
}

// A lit ball as a sprite: white with a soft shade towards the rim and a highlight, so the colour
// of each point (multiplied in) reads as a sphere; outside the disc it is transparent.
function ballTexture() {
  const size = 64, c = document.createElement('canvas');
  c.width = c.height = size;
  const g = c.getContext('2d');
  const grad = g.createRadialGradient(size * 0.38, size * 0.35, size * 0.05, size / 2, size / 2, size / 2);
  grad.addColorStop(0, '#ffffff');
  grad.addColorStop(0.75, '#b8b8b8');
  grad.addColorStop(1, '#5a5a5a');
  g.fillStyle = grad;
  g.beginPath();
  g.arc(size / 2, size / 2, size / 2 - 1, 0, 2 * Math.PI);
  g.fill();
  const t = new THREE.CanvasTexture(c);
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}
