// build.js — the Build view: pick or drop a frontal and a profile photo, see
// the detected points (coloured by confidence) in a display mode of choice,
// drag points (the partner in the other photo follows in height), build the
// model, correct it (PUT features → rebuild), preview it in 3D and download it.
// A refused photo pair is shown on the photo it is about (see refusal.js).

import * as api from './api.js';
import { PointView, partnerHeight } from './points.js';
import { placeFailure } from './refusal.js';
import { Viewer } from './gl.js';

const $ = (id) => document.getElementById(id);

export class BuildView {
  /** `onModel(id)` is told about every model built, so a call can use it. */
  constructor(onModel) {
    this.onModel = onModel;
    this.files = { front: null, profile: null };
    this.encoding = null;
    this.corrections = { front: {}, profile: {} };
    this.modelId = null;
    this.rebuilds = 0;
    this.views = {
      front: new PointView($('front-canvas'), (id, p, done) => this.moved('front', id, p, done)),
      profile: new PointView($('profile-canvas'), (id, p, done) => this.moved('profile', id, p, done)),
    };
    this.viewer = new Viewer($('preview'));
    for (const view of ['front', 'profile']) {
      $(`${view}-file`).onchange = (e) => this.setPhoto(view, e.target.files[0]);
      const drop = $(`${view}-drop`);
      drop.ondragover = (e) => e.preventDefault();
      drop.ondrop = (e) => { e.preventDefault(); this.setPhoto(view, e.dataTransfer.files[0]); };
    }
    const display = () => {
      for (const v of Object.values(this.views)) v.setDisplay($('display-mode').value, Number($('threshold').value));
      $('threshold').disabled = $('display-mode').value !== 'intensity';
    };
    $('display-mode').onchange = display;
    $('threshold').oninput = display;
    $('preview-mode').onchange = () => this.viewer.setMode($('preview-mode').value);
    $('build-button').onclick = () => this.build();
  }

  status(text, error = false) {
    const s = $('build-status');
    s.textContent = text;
    s.classList.toggle('error', error);
  }

  /** Shows `text` (null: nothing) in the banner over photo `view`. */
  banner(view, text) {
    const b = $(`${view}-refusal`);
    b.textContent = text || '';
    b.hidden = !text;
  }

  /** A failed request: the status line, and a refusal on its photo(s). */
  failed(error, what) {
    const place = placeFailure(error, what);
    this.banner('front', place.front);
    this.banner('profile', place.profile);
    this.status(place.status, true);
  }

  clearBanners() {
    this.banner('front', null);
    this.banner('profile', null);
  }

  async setPhoto(view, file) {
    if (!file) return;
    this.files[view] = file;
    this.clearBanners();
    const img = await api.loadImage(URL.createObjectURL(file));
    this.views[view].setPhoto(img);
    this.views[view].setDisplay($('display-mode').value, Number($('threshold').value));
    if (this.files.front && this.files.profile) await this.detect();
  }

  /** POST /v1/encode and show the points. */
  async detect() {
    this.status('detecting feature points…');
    try {
      this.encoding = await api.encode(this.files.front, this.files.profile);
      this.corrections = { front: {}, profile: {} };
      this.showPoints();
      $('build-button').disabled = false;
      const n = Object.keys(this.encoding.front.points).length + Object.keys(this.encoding.profile.points).length;
      this.status(`${n} points found; drag any to correct it, then Build model`);
    } catch (e) {
      this.failed(e, 'point detection failed');
    }
  }

  showPoints() {
    for (const view of ['front', 'profile']) {
      const vp = this.encoding[view];
      this.views[view].setPoints(vp.points, vp.confidence);
    }
  }

  /** A point was dragged: move its partner's height; on release, record both and rebuild. */
  moved(view, id, p, done) {
    if (!this.encoding) return;
    const other = view === 'front' ? 'profile' : 'front';
    const own = this.encoding[view].points;
    const theirs = this.encoding[other].points;
    if (theirs[id]) {
      const y = partnerHeight(this.encoding.alignment, view, theirs[id][1], own[id][1], p[1]);
      this.views[other].points[id] = [theirs[id][0], y];
      this.views[other].draw();
    }
    if (!done) return;
    own[id] = p;
    this.encoding[view].confidence[id] = 1;
    this.corrections[view][id] = p;
    if (theirs[id]) {
      theirs[id] = this.views[other].points[id];
      this.encoding[other].confidence[id] = 1;
      this.corrections[other][id] = theirs[id];
    }
    this.showPoints();
    if (this.modelId) this.rebuild();
  }

  async build() {
    $('build-button').disabled = true;
    this.status('building the model…');
    try {
      const meta = await api.createModel(this.files.front, this.files.profile, $('model-name').value);
      this.modelId = meta.id;
      if (Object.keys(this.corrections.front).length || Object.keys(this.corrections.profile).length) {
        await api.putFeatures(this.modelId, this.corrections);
      }
      await this.showModel();
      this.clearBanners();
      this.status(`model ${this.modelId} built`);
    } catch (e) {
      this.failed(e, 'build failed');
    } finally {
      $('build-button').disabled = false;
    }
  }

  async rebuild() {
    this.status('rebuilding with your corrections…');
    try {
      await api.putFeatures(this.modelId, this.corrections);
      this.rebuilds += 1;
      await this.showModel();
      this.status(`model ${this.modelId} rebuilt (${this.rebuilds})`);
      $('build-status').dataset.rebuilds = String(this.rebuilds);
    } catch (e) {
      this.failed(e, 'rebuild failed');
    }
  }

  /** Loads the model's neutral mesh and texture into the preview. */
  async showModel() {
    const m = await api.mesh(this.modelId);
    this.viewer.setMesh(m.triangles, Float32Array.from(m.positions), m.uvs);
    this.lastPositions = m.positions;
    if (m.texture_url) this.viewer.setTexture(await api.loadImage(`${m.texture_url}?v=${Date.now()}`));
    this.viewer.setMode($('preview-mode').value);
    $('download-obj').href = api.meshUrl(this.modelId, 'obj');
    $('download-glb').href = api.meshUrl(this.modelId, 'glb');
    $('downloads').hidden = false;
    this.onModel(this.modelId);
  }
}
