// The web console end to end (docs/web.md): the real engramd (this
// build's binary, a temporary database, a tokens file) serving this build's
// console, a generated organized 640x480 scene (engram datagen --mode
// scenes) posted by a robot, and Debian's chromium driven headless by
// playwright-core. A teacher sees the objects appear with their TrackIDs,
// clicks one, teaches it a category, and the API confirms the stored view; a
// reader sees no teach button; a bad token shows the server's message.
// Measures the console's update cost per new frame (fetch + decode +
// geometry + render, median over 20 frames) and saves screenshots of the
// scene and knowledge views under ${ENGRAM_BINARY_DIR}/web-test/.
//
// Run by ctest (tests/web/CMakeLists.txt) with ENGRAM_BINARY_DIR and
// ENGRAM_SOURCE_DIR set; fails with a message saying what to install or
// build when chromium, the npm packages or the build outputs are missing.
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import os from 'node:os';
import path from 'node:path';
import { after, before, test } from 'node:test';

const BIN = process.env.ENGRAM_BINARY_DIR;
const SRC = process.env.ENGRAM_SOURCE_DIR;
const CHROMIUM = process.env.ENGRAM_CHROMIUM || '/usr/bin/chromium';
const FRAMES = 20;

const TOKENS = {
  admin: 'admin-secret-0123456789',
  teacher: 'teacher-secret-0123456789',
  robot: 'robot-secret-0123456789',
  reader: 'reader-secret-0123456789',
};

function need(ok, message) {
  if (!ok) {
    console.error(`web console test: ${message}`);
    process.exit(1);
  }
}

need(BIN && SRC, 'set ENGRAM_BINARY_DIR and ENGRAM_SOURCE_DIR (ctest does)');
need(fs.existsSync(CHROMIUM),
     `${CHROMIUM} is missing: install Debian's chromium (scripts/install_deps.sh does; ` +
     'or set ENGRAM_CHROMIUM to a Chromium binary)');
let chromium;
try {
  ({ chromium } = createRequire(path.join(SRC, 'web', 'package.json'))('playwright-core'));
} catch (e) {
  need(false, `playwright-core is not installed in ${SRC}/web/node_modules ` +
              `(the engram_web build target runs npm ci): ${e.message}`);
}
const WEB_ROOT = path.join(BIN, 'web', 'dist');
const ENGRAMD = path.join(BIN, 'server', 'engramd');
const ENGRAM = path.join(BIN, 'tools', 'engram');
need(fs.existsSync(path.join(WEB_ROOT, 'index.html')),
     `${WEB_ROOT}/index.html is missing: build the engram_web target`);
need(fs.existsSync(ENGRAMD), `${ENGRAMD} is missing: build engramd`);
need(fs.existsSync(ENGRAM), `${ENGRAM} is missing: build engram`);

const ARTIFACTS = path.join(BIN, 'web-test');
fs.mkdirSync(ARTIFACTS, { recursive: true });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'engram_web_'));
let server;
let base;
let browser;

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function api(method, route, tokenName, body) {
  const headers = { Authorization: `Bearer ${TOKENS[tokenName]}` };
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const res = await fetch(base + route, {
    method, headers, body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await res.text();
  if (!res.ok) throw new Error(`${method} ${route}: ${res.status} ${text}`);
  return text ? JSON.parse(text) : null;
}

let sceneBody;
let truth;

// A kinesthetic grasp for a track: the gripper 12 cm before the box centre
// on the line from the sensor, approaching along it (+z of G), as
// {position, orientation [qx, qy, qz, qw]} in the cloud's frame.
function graspToward(track) {
  const c = track.box.center;
  const n = Math.hypot(...c);
  const z = c.map((v) => v / n);
  const up = Math.abs(z[1]) < 0.9 ? [0, 1, 0] : [1, 0, 0];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  let x = cross(up, z);
  const xn = Math.hypot(...x);
  x = x.map((v) => v / xn);
  const y = cross(z, x);
  // Rotation matrix columns x, y, z to a quaternion.
  const [m00, m01, m02, m10, m11, m12, m20, m21, m22] = [x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]];
  const tr = m00 + m11 + m22;
  let q;
  if (tr > 0) {
    const S = Math.sqrt(tr + 1) * 2;
    q = [(m21 - m12) / S, (m02 - m20) / S, (m10 - m01) / S, 0.25 * S];
  } else if (m00 > m11 && m00 > m22) {
    const S = Math.sqrt(1 + m00 - m11 - m22) * 2;
    q = [0.25 * S, (m01 + m10) / S, (m02 + m20) / S, (m21 - m12) / S];
  } else if (m11 > m22) {
    const S = Math.sqrt(1 + m11 - m00 - m22) * 2;
    q = [(m01 + m10) / S, 0.25 * S, (m12 + m21) / S, (m02 - m20) / S];
  } else {
    const S = Math.sqrt(1 + m22 - m00 - m11) * 2;
    q = [(m02 + m20) / S, (m12 + m21) / S, 0.25 * S, (m10 - m01) / S];
  }
  return { position: c.map((v, k) => v - 0.12 * z[k]), orientation: q };
}

// The generated object nearest to a track's box centre (scene_1.json: X_CO
// row-major, bounds in the object's frame O): what the teacher calls it.
function truthOf(track) {
  let best = null;
  let bestD = Infinity;
  for (const o of truth) {
    const X = o.X_CO;
    const m = [0, 1, 2].map((k) => 0.5 * (o.object_bounds_O.min[k] + o.object_bounds_O.max[k]));
    const c = [0, 1, 2].map((r) => X[4 * r] * m[0] + X[4 * r + 1] * m[1] + X[4 * r + 2] * m[2] + X[4 * r + 3]);
    const d = Math.hypot(...c.map((v, k) => v - track.box.center[k]));
    if (d < bestD) { bestD = d; best = o; }
  }
  return best;
}
async function postScene(robot) {
  return api('POST', `/v1/robots/${robot}/scenes`, 'robot', sceneBody);
}

before(async () => {
  fs.writeFileSync(path.join(tmp, 'tokens.txt'),
    Object.entries(TOKENS).map(([role, s]) => `${role} ${role} ${s}`).join('\n') + '\n');
  const portFile = path.join(tmp, 'port');
  const log = fs.openSync(path.join(ARTIFACTS, 'engramd.log'), 'w');
  server = spawn(ENGRAMD, ['--db', path.join(tmp, 'engram.db'), '--listen', '127.0.0.1:0',
                           '--port-file', portFile, '--tokens', path.join(tmp, 'tokens.txt'),
                           '--quiet', '--web-root', WEB_ROOT],
                 { stdio: ['ignore', log, log] });
  for (let i = 0; i < 400 && !fs.existsSync(portFile); ++i) await sleep(25);
  assert.ok(fs.existsSync(portFile), 'engramd did not start (see web-test/engramd.log)');
  base = `http://127.0.0.1:${fs.readFileSync(portFile, 'utf8').trim()}`;

  // One organized 640x480 table-top scene with three objects.
  const gen = spawnSync(ENGRAM, ['datagen', path.join(tmp, 'scenes'), '--mode', 'scenes',
                                 '--scenes', '1', '--objects', '3,3', '--seed', '11'],
                        { encoding: 'utf8' });
  assert.equal(gen.status, 0, `engram datagen failed: ${gen.stderr}`);
  truth = JSON.parse(fs.readFileSync(path.join(tmp, 'scenes', 'scene_1.json'), 'utf8')).objects;
  const pcd = fs.readFileSync(path.join(tmp, 'scenes', 'scene_1.pcd'));
  sceneBody = { cloud: { frame: 'camera', encoding: 'pcd', data: pcd.toString('base64') } };

  browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    // Root in a container: no sandbox. WebGL on the CPU (SwiftShader): CI
    // machines have no GPU.
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist'],
  });
});

after(async () => {
  if (browser) await browser.close();
  if (server) {
    server.kill('SIGTERM');
    await new Promise((r) => server.once('exit', r));
  }
  fs.rmSync(tmp, { recursive: true, force: true });
});

async function openConsole(tokenName) {
  const context = await browser.newContext({ viewport: { width: 1400, height: 800 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  // Everything comes from engramd: no CDN, works on a closed network.
  page.on('request', (r) => {
    if (!r.url().startsWith(base + '/')) errors.push(`request outside engramd: ${r.url()}`);
  });
  await page.goto(base + '/');
  await page.fill('#token-input', TOKENS[tokenName]);
  await page.click('#login-ok');
  await page.waitForSelector('#login', { state: 'hidden' });
  return { context, page, errors };
}

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

test('a teacher sees the tracked objects, teaches one, and the view is stored', async () => {
  const first = await postScene('r1');
  // Three objects on the table; the segmentation may split one in two.
  assert.ok(first.objects.length >= 3, `objects detected: ${first.objects.length}`);
  const ids = first.objects.map((o) => o.track_id);

  const { context, page, errors } = await openConsole('teacher');
  await page.waitForFunction((n) => document.querySelectorAll('.obj-label').length === n,
                             ids.length, { timeout: 10000 });
  const labels = await page.$$eval('.obj-label', (ls) => ls.map((l) => l.textContent));
  for (const id of ids) {
    assert.ok(labels.some((t) => t.startsWith(`#${id} `)), `label of TrackID ${id} in ${labels}`);
  }
  assert.equal(await page.locator('#act-teach').isVisible(), false, 'no object selected yet');

  // Click the first object's label in the 3-D view and teach it what it is.
  const target = ids[0];
  const names = first.objects.slice(0, 3).map((o) => truthOf(o).category);
  await page.click(`.obj-label[data-track-id="${target}"]`);
  await page.waitForSelector('#selected:not([hidden])');
  assert.equal(await page.textContent('#sel-title'), `Track ${target}`);
  assert.ok(await page.locator('#act-teach').isVisible(), 'a teacher has the teach button');
  await page.fill('#category-input', names[0]);
  await page.click('#act-teach');
  await page.waitForFunction(() => document.querySelector('#answer').textContent.startsWith('taught'));
  const stored = await api('GET', `/v1/categories/${names[0]}`, 'reader');
  assert.equal(stored.views, 1);
  assert.equal(stored.view_list[0].taught_by, 'teacher');
  assert.ok(stored.view_list[0].points > 100);

  // The next two objects (picked in the side list) and one affordance, so
  // that the knowledge view and the labels have something to show.
  for (const i of [1, 2]) {
    await page.click(`#object-list li[data-track-id="${ids[i]}"]`);
    await page.fill('#category-input', names[i]);
    await page.click('#act-teach');
    await page.waitForFunction((n) => document.querySelector('#answer').textContent.includes(`'${n}'`),
                               names[i]);
  }
  const affordance = truthOf(first.objects[2]).affordance;
  await page.fill('#affordance-input', affordance);
  await page.click('#act-affordance');
  await page.waitForFunction((a) => document.querySelector('#answer').textContent.includes(a), affordance);
  // A grasp shown for that object (through the API: the console has no
  // arm to move), so that Plan grasp has a template to find.
  await api('POST', `/v1/robots/r1/objects/${ids[2]}/grasps`, 'teacher',
            { pose: graspToward(first.objects[2]), affordance });

  // The update cost of a new 640x480 frame, over FRAMES frames posted by
  // the robot while the console polls.
  const before = await page.evaluate(() => window.engram.stats.length);
  for (let i = 0; i < FRAMES; ++i) {
    const want = before + i + 1;
    await postScene('r1');
    await page.waitForFunction((n) => window.engram.stats.length >= n, want, { timeout: 10000 });
  }
  const stats = (await page.evaluate(() => window.engram.stats)).slice(before);
  assert.equal(stats.length, FRAMES);
  const cost = {};
  for (const k of ['fetch', 'decode', 'geometry', 'render', 'total']) {
    cost[k] = +median(stats.map((s) => s[k])).toFixed(2);
  }
  cost.max_total = +Math.max(...stats.map((s) => s.total)).toFixed(2);
  cost.points = stats[0].points;
  cost.frames = FRAMES;
  cost.chromium = browser.version();
  fs.writeFileSync(path.join(ARTIFACTS, 'update_cost.json'), JSON.stringify(cost, null, 2) + '\n');
  console.log(`# update cost of a new frame (median ms over ${FRAMES}): ${JSON.stringify(cost)}`);
  assert.ok(cost.points > 10000, 'the display cloud has the scene');

  // The labels now carry the taught categories.
  await page.waitForFunction(([id, name]) => document.querySelector(`.obj-label[data-track-id="${id}"]`)
    ?.textContent.includes(` ${name} `), [target, names[0]], { timeout: 5000 });
  // Plan the grasp of the object taught one: drawn as a gripper.
  await page.click(`.obj-label[data-track-id="${ids[2]}"]`);
  await page.click('#act-plan');
  await page.waitForFunction(() => /^(no )?grasp/.test(document.querySelector('#answer').textContent));
  const planned = await page.textContent('#answer');
  assert.match(planned, /^grasp: template /, planned);
  assert.ok(await page.evaluate(() => window.engram.view.grippers.children.length >= 1),
            'the planned grasp is drawn');
  // Orbit a little and zoom, as a user would, so that the gripper is seen
  // from the side (the first view looks along its approach).
  await page.mouse.move(560, 420);
  await page.mouse.down();
  await page.mouse.move(470, 400, { steps: 8 });
  await page.mouse.up();
  await page.mouse.wheel(0, -250);
  await sleep(500);
  assert.equal(await page.textContent('#sel-title'), `Track ${ids[2]}`, 'orbiting selects nothing');
  await page.screenshot({ path: path.join(ARTIFACTS, 'console_scene.png') });

  await page.click('#tab-knowledge');
  await page.waitForFunction((n) => document.querySelectorAll('#categories .thumbs canvas').length >= n,
                             names.length);
  await page.waitForFunction(() => document.querySelectorAll('#audit tbody tr').length > 0);
  const rows = await page.$$eval('#categories tbody tr', (rs) => rs.map((r) => r.dataset.category));
  assert.deepEqual(rows.sort(), [...new Set(names)].sort());
  assert.equal(await page.locator('[data-delete]').count(), 0, 'a teacher may not delete');
  await page.screenshot({ path: path.join(ARTIFACTS, 'console_knowledge.png') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('a reader sees the objects but no teach button', async () => {
  const { context, page, errors } = await openConsole('reader');
  await page.waitForSelector('.obj-label');
  const first = await page.getAttribute('.obj-label', 'data-track-id');
  await page.click(`.obj-label[data-track-id="${first}"]`);
  await page.waitForSelector('#selected:not([hidden])');
  assert.ok(await page.locator('#act-ask').isVisible(), 'a reader may ask');
  assert.equal(await page.locator('#act-teach').isVisible(), false);
  assert.equal(await page.locator('#act-correct').isVisible(), false);
  assert.equal(await page.locator('#act-affordance').isVisible(), false);
  assert.equal(await page.locator('#act-plan').isVisible(), false);
  await page.click('#act-ask');
  await page.waitForFunction(() => document.querySelector('#answer').textContent.length > 0);
  assert.match(await page.textContent('#whoami'), /reader/);
  // No audit log for readers.
  await page.click('#tab-knowledge');
  assert.equal(await page.locator('#audit').isVisible(), false);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a bad token is refused with the server\'s message', async () => {
  const context = await browser.newContext();
  const page = await context.newPage();
  await page.goto(base + '/');
  await page.fill('#token-input', 'not-a-token-at-all');
  await page.click('#login-ok');
  await page.waitForFunction(() => document.querySelector('#login-error').textContent.length > 0);
  const message = await page.textContent('#login-error');
  assert.match(message, /^UNAUTHENTICATED: /);
  assert.ok(await page.locator('#login').isVisible());
  await context.close();
});
