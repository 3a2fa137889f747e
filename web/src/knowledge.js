// The knowledge view: categories (views, corrections, who taught them and
// when, small renderings of their newest stored views), affordances, grasp
// templates, deletion for admins, and the audit log (teachers and admins).
//
// The renderings are 2-D canvases (a fixed oblique orthographic projection,
// shaded by depth), not WebGL: a browser allows only a handful of WebGL
// contexts, and a knowledge base has many categories.
import { decodeFloats, del, get, seg } from './api.js';

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'dataset') Object.assign(e.dataset, v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

const day = (iso) => (iso ? iso.replace('T', ' ').replace(/\.\d+Z$/, 'Z') : '');

// Draws xyz32 points into a small canvas: centred, turned 35 degrees about
// the view's vertical and tilted 25, scaled to fit, far points darker.
export function drawThumbnail(canvas, b64) {
  const f = decodeFloats(b64);
  const n = Math.floor(f.length / 3);
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#1d2128';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (n === 0) return;
  let cx = 0, cy = 0, cz = 0;
  for (let i = 0; i < n; ++i) { cx += f[3 * i]; cy += f[3 * i + 1]; cz += f[3 * i + 2]; }
  cx /= n; cy /= n; cz /= n;
  const a = 0.6, t = 0.45;
  const ca = Math.cos(a), sa = Math.sin(a), ct = Math.cos(t), st = Math.sin(t);
  const u = new Float32Array(n), v = new Float32Array(n), d = new Float32Array(n);
  let ext = 1e-6, dmin = Infinity, dmax = -Infinity;
  for (let i = 0; i < n; ++i) {
    const x = f[3 * i] - cx, y = f[3 * i + 1] - cy, z = f[3 * i + 2] - cz;
    const x1 = ca * x - sa * y, y1 = sa * x + ca * y;   // about z
    const y2 = ct * y1 - st * z, z2 = st * y1 + ct * z; // about x
    u[i] = x1; v[i] = -z2; d[i] = y2;
    ext = Math.max(ext, Math.abs(x1), Math.abs(z2));
    dmin = Math.min(dmin, y2); dmax = Math.max(dmax, y2);
  }
  const s = (0.45 * Math.min(canvas.width, canvas.height)) / ext;
  for (let i = 0; i < n; ++i) {
    const shade = 1 - 0.6 * ((d[i] - dmin) / Math.max(dmax - dmin, 1e-6));
    ctx.fillStyle = `rgb(${Math.round(120 * shade + 40)},${Math.round(200 * shade + 30)},${Math.round(255 * shade)})`;
    ctx.fillRect(canvas.width / 2 + u[i] * s, canvas.height / 2 + v[i] * s, 1.5, 1.5);
  }
}

export class KnowledgeView {
  constructor(root, { onError, may }) {
    this.root = root;
    this.onError = onError;
    this.may = may;
    this.auditBefore = null;
    root.querySelector('#audit-more').addEventListener('click', () => this.loadAudit(false));
  }

  async refresh() {
    try {
      await Promise.all([this.loadCategories(), this.loadAffordances(), this.loadGrasps(),
                         this.may().transfer ? this.loadAudit(true) : Promise.resolve()]);
    } catch (e) {
      this.onError(e);
    }
  }

  async loadCategories() {
    const list = await get('/v1/categories');
    const body = this.root.querySelector('#categories tbody');
    body.replaceChildren();
    for (const c of list.categories) {
      const thumbs = el('td', { class: 'thumbs' });
      const by = el('td');
      const when = el('td');
      const actions = el('td');
      if (this.may().admin) {
        const b = el('button', { class: 'danger', dataset: { delete: c.name } }, 'delete');
        b.addEventListener('click', () => this.deleteCategory(c.name));
        actions.append(b);
      }
      body.append(el('tr', { dataset: { category: c.name } },
        el('td', {}, c.name), el('td', {}, c.views), el('td', {}, c.corrections), by, when, thumbs, actions));
      const [detail, views] = await Promise.all([
        get(`/v1/categories/${seg(c.name)}`),
        get(`/v1/categories/${seg(c.name)}/views?limit=3&points=1500`)]);
      const names = [...new Set(detail.view_list.map((v) => v.taught_by))];
      by.textContent = names.join(', ');
      const times = detail.view_list.map((v) => v.taught_at).sort();
      when.textContent = times.length === 1 ? day(times[0])
        : `${day(times[0])} – ${day(times[times.length - 1])}`;
      for (const v of views.view_list) {
        const canvas = el('canvas', { width: 96, height: 96, title: `view ${v.id}: ${v.points} points, ${v.taught_by}` });
        drawThumbnail(canvas, v.cloud.data);
        thumbs.append(canvas);
      }
    }
    if (!list.categories.length) {
      body.append(el('tr', {}, el('td', { colspan: 7, class: 'empty' }, 'nothing taught yet')));
    }
  }

  async deleteCategory(name) {
    if (!window.confirm(`Delete the category '${name}' and all its views?`)) return;
    try {
      await del(`/v1/categories/${seg(name)}`);
      await this.refresh();
    } catch (e) {
      this.onError(e);
    }
  }

  async loadAffordances() {
    const a = await get('/v1/affordances');
    const body = this.root.querySelector('#affordances tbody');
    body.replaceChildren(...a.affordances.map((x) =>
      el('tr', {}, el('td', {}, x.name), el('td', {}, x.instances), el('td', {}, x.grasp_templates))));
    if (!a.affordances.length) body.append(el('tr', {}, el('td', { colspan: 3, class: 'empty' }, 'none')));
  }

  async loadGrasps() {
    const g = await get('/v1/grasps');
    const body = this.root.querySelector('#grasps tbody');
    body.replaceChildren(...g.grasps.map((x) =>
      el('tr', {}, el('td', {}, x.id), el('td', {}, x.affordance), el('td', {}, x.points),
        el('td', {}, x.pose.position.map((p) => p.toFixed(3)).join(', ')),
        el('td', {}, x.taught_by), el('td', {}, day(x.taught_at)))));
    if (!g.grasps.length) body.append(el('tr', {}, el('td', { colspan: 6, class: 'empty' }, 'none')));
  }

  async loadAudit(first) {
    try {
      if (first) this.auditBefore = null;
      const q = this.auditBefore == null ? '' : `&before=${this.auditBefore}`;
      const page = await get(`/v1/audit?limit=25${q}`);
      const body = this.root.querySelector('#audit tbody');
      if (first) body.replaceChildren();
      for (const e of page.entries) {
        body.append(el('tr', { title: JSON.stringify(e.detail) }, el('td', {}, e.id),
          el('td', { title: e.at }, day(e.at).slice(5)),
          el('td', {}, e.actor), el('td', {}, e.action), el('td', {}, e.subject)));
      }
      this.auditBefore = page.next_before;
      this.root.querySelector('#audit-more').hidden = page.next_before == null;
    } catch (e) {
      this.onError(e);
    }
  }
}
