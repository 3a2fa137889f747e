// engram's web console (docs/web.md): asks for a token, learns its role from
// GET /v1/whoami and shows only the actions it allows, polls the selected
// robot's scene, and hosts the scene and knowledge views.
//
// Polling, not server-sent events: engramd's HTTP server (cpp-httplib) gives
// each open connection a worker thread, so a console holding an event
// stream would hold a worker for as long as it is open; a poll with
// ?after=N costs one short request and a 204 when nothing changed, and
// needs no new server machinery. One poll at a time (the next starts when
// the last has finished), every 100 ms.
import './style.css';
import { ApiError, get, post, seg, setToken, token } from './api.js';
import { KnowledgeView } from './knowledge.js';
import { SceneView } from './scene.js';

const POLL_MS = 100;
const ROBOTS_MS = 2000;

const $ = (sel) => document.querySelector(sel);
const state = { who: null, robot: '', frame: null, view: 'scene', selected: null };

function may() {
  return (state.who && state.who.may) || {};
}

function showError(e) {
  const box = $('#error');
  box.textContent = e instanceof ApiError ? e.toString() : String(e.message || e);
  box.hidden = false;
  clearTimeout(showError.timer);
  showError.timer = setTimeout(() => { box.hidden = true; }, 8000);
}

function applyRole() {
  for (const e of document.querySelectorAll('[data-may]')) {
    e.hidden = !may()[e.dataset.may];
  }
  $('#whoami').textContent = state.who ? `${state.who.name} (${state.who.role})` : '';
}

async function login(secret) {
  setToken(secret);
  try {
    state.who = await get('/v1/whoami');
  } catch (e) {
    state.who = null;
    setToken('');
    throw e;
  }
  applyRole();
}

function askToken(message) {
  const dlg = $('#login');
  $('#login-error').textContent = message || '';
  if (!dlg.open) dlg.showModal();
  $('#token-input').focus();
}

$('#login-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  try {
    await login($('#token-input').value.trim());
    $('#login').close();
    start();
  } catch (e) {
    $('#login-error').textContent = e.toString();
  }
});
$('#login').addEventListener('cancel', (ev) => ev.preventDefault());
$('#logout').addEventListener('click', () => {
  setToken('');
  state.who = null;
  applyRole();
  askToken();
});

// Tabs.
for (const b of document.querySelectorAll('.tab')) {
  b.addEventListener('click', () => {
    state.view = b.dataset.view;
    for (const t of document.querySelectorAll('.tab')) t.classList.toggle('active', t === b);
    $('#view-scene').hidden = state.view !== 'scene';
    $('#view-knowledge').hidden = state.view !== 'knowledge';
    if (state.view === 'knowledge') knowledge.refresh();
    else sceneView.resize();
  });
}

// The selected object's panel.
function fact(dl, k, v) {
  const dt = document.createElement('dt');
  dt.textContent = k;
  const dd = document.createElement('dd');
  dd.textContent = v;
  dl.append(dt, dd);
}

function showSelected(o) {
  state.selected = o ? o.track_id : null;
  $('#selected').hidden = !o;
  for (const li of document.querySelectorAll('#object-list li')) {
    li.classList.toggle('selected', Number(li.dataset.trackId) === state.selected);
  }
  if (!o) return;
  $('#sel-title').textContent = `Track ${o.track_id}`;
  const dl = $('#sel-facts');
  dl.replaceChildren();
  fact(dl, 'category', o.category == null ? 'unknown'
    : `${o.category}${o.known === false && o.nearest ? ` (nearest ${o.nearest})` : ''}` +
      ` (confidence ${o.confidence == null ? '?' : o.confidence.toFixed(3)})`);
  fact(dl, 'posterior', o.posterior == null ? '—' : o.posterior.toFixed(3));
  fact(dl, 'scores', (o.scores || []).slice(0, 3)
    .map((s) => `${s.category} ${s.posterior.toFixed(3)}`).join(', ') || '—');
  fact(dl, 'affordance', o.affordance ?? '—');
  fact(dl, 'points', o.points);
  fact(dl, 'frames', `${o.first_frame} – ${o.last_frame}${o.missed ? ` (missed ${o.missed})` : ''}`);
  fact(dl, 'box', o.box.dimensions.map((d) => d.toFixed(3)).join(' × ') + ' m');
}

function answer(text) {
  $('#answer').textContent = typeof text === 'string' ? text : JSON.stringify(text, null, 1);
}

function trackPath(suffix) {
  return `/v1/robots/${seg(state.robot)}/objects/${state.selected}${suffix}`;
}

async function act(fn) {
  if (state.selected == null) return;
  try {
    await fn();
  } catch (e) {
    showError(e);
    answer(e.toString());
  }
}

$('#act-ask').addEventListener('click', () => act(async () => {
  const r = await post(trackPath('/recognize'), {});
  answer(r.category == null ? r.reason || 'no answer'
    : `${r.category} (${r.scores[0].posterior.toFixed(3)}); affordance ${r.affordance.name}`);
}));

async function teach(correction) {
  const category = $('#category-input').value.trim();
  const r = await post(trackPath('/category'), { category, correction });
  answer(`taught: view ${r.view_id} of '${r.category}'${r.correction ? ' (correction)' : ''}` +
         `${r.created_category ? ', new category' : ''}; ${r.category_views} views`);
  await Promise.all([loadSuggestions(), refreshObjects()]);
}
$('#act-teach').addEventListener('click', () => act(() => teach(false)));
$('#act-correct').addEventListener('click', () => act(() => teach(true)));

$('#act-affordance').addEventListener('click', () => act(async () => {
  const affordance = $('#affordance-input').value.trim();
  const r = await post(trackPath('/affordance'), { affordance });
  answer(`taught: instance ${r.instance_id} of '${r.affordance}'; ${r.affordance_instances} instances`);
  await loadSuggestions();
}));

$('#act-plan').addEventListener('click', () => act(async () => {
  const r = await post(trackPath('/grasps/plan'), {});
  sceneView.showGrasps(r);
  answer(r.found ? `grasp: template ${r.grasp.template_id}, score ${r.grasp.score.toFixed(2)}; ` +
                   `${(r.alternatives || []).length} alternatives (grey)`
                 : `no grasp: ${r.reason}`);
}));

for (const r of document.querySelectorAll('input[name=shade]')) {
  r.addEventListener('change', () => sceneView.setShading(r.value));
}

async function loadSuggestions() {
  const [cats, affs] = await Promise.all([get('/v1/categories'), get('/v1/affordances')]);
  $('#category-options').replaceChildren(...cats.categories.map((c) => new Option(c.name)));
  $('#affordance-options').replaceChildren(...affs.affordances.map((a) => new Option(a.name)));
}

// Robots and the scene.
async function loadRobots() {
  const list = await get('/v1/robots');
  const sel = $('#robot');
  const names = list.robots.map((r) => r.robot);
  const current = [...sel.options].map((o) => o.value);
  if (names.join('\n') !== current.join('\n')) {
    sel.replaceChildren(...names.map((n) => new Option(n, n)));
  }
  if (!state.robot && names.length) selectRobot(names[0]);
  if (state.robot) sel.value = state.robot;
  $('#no-scene').hidden = names.length > 0;
}

function selectRobot(name) {
  state.robot = name;
  state.frame = null;
  sceneView.setObjects([]);
  sceneView.select(null);
}
$('#robot').addEventListener('change', (e) => selectRobot(e.target.value));

function renderObjectList(objects) {
  const ul = $('#object-list');
  ul.replaceChildren(...objects.map((o) => {
    const li = document.createElement('li');
    li.dataset.trackId = String(o.track_id);
    const nearest = o.known === false && o.nearest ? ` (${o.nearest}?)` : '';
    li.textContent = `#${o.track_id} ${o.category ?? 'unknown'}${nearest}` +
      `${o.confidence == null ? '' : ` ${o.confidence.toFixed(2)}`} · ${o.affordance ?? '—'}`;
    li.classList.toggle('selected', o.track_id === state.selected);
    li.addEventListener('click', () => sceneView.select(o.track_id));
    return li;
  }));
}

async function refreshObjects() {
  if (!state.robot) return;
  const r = await get(`/v1/robots/${seg(state.robot)}/objects`);
  sceneView.setObjects(r.objects);
  renderObjectList(r.objects);
  if (state.selected != null) {
    const o = r.objects.find((x) => x.track_id === state.selected);
    if (o) showSelected(o);
  }
}

async function pollOnce() {
  if (!state.robot || state.view !== 'scene') return;
  const robot = state.robot;
  const after = state.frame == null ? '' : `?after=${state.frame}`;
  const t0 = performance.now();
  const scene = await get(`/v1/robots/${seg(robot)}/scene${after}`);
  const fetchMs = performance.now() - t0;
  if (scene == null || robot !== state.robot) return;
  state.frame = scene.frame;
  sceneView.setScene(scene, fetchMs);
  $('#frame-info').textContent = `frame ${scene.frame} · ${scene.count} points`;
  await refreshObjects();
}

let started = false;
function start() {
  if (started) return;
  started = true;
  loadSuggestions().catch(showError);
  const robots = async () => {
    try {
      await loadRobots();
    } catch (e) {
      showError(e);
    }
    setTimeout(robots, ROBOTS_MS);
  };
  robots();
  const poll = async () => {
    try {
      await pollOnce();
    } catch (e) {
      showError(e);
    }
    setTimeout(poll, POLL_MS);
  };
  poll();
}

const sceneView = new SceneView($('#scene-canvas'), {
  onSelect: (o) => showSelected(o),
});
const knowledge = new KnowledgeView($('#view-knowledge'), { onError: showError, may });
// For the browser test and for curious users: the update timings.
window.engram = { stats: sceneView.stats, state, view: sceneView };

applyRole();
if (token()) {
  login(token()).then(start, (e) => askToken(e.toString()));
} else {
  askToken();
}
