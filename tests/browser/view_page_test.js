#!/usr/bin/env node
// iDog's live view in a real browser (issue 16): starts `idog run` in the simulated world with
// the view on a free loopback port, opens the page in Debian's headless Chromium
// (puppeteer-core), sees the state reach guiding, checks the page with axe-core, turns the
// camera on, presses Stop and sees the robot stop; then a Start without the token is refused
// and one with it goes. Exits non-zero on any failure.
//
//   node tests/browser/view_page_test.js --idog build/app/idog [--chromium /usr/bin/chromium]
//                                        [--screenshot out/view.png]
'use strict';

const { spawn, execFileSync } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1]]);
  return acc;
}, []));
const repo = path.resolve(__dirname, '..', '..');
const idog = path.resolve(args.idog || path.join(repo, 'build/app/idog'));
const chromium = args.chromium || '/usr/bin/chromium';
const screenshot = args.screenshot || '';

let failures = 0;
function check(ok, what, detail) {
  console.log((ok ? 'ok   ' : 'FAIL ') + what + (detail !== undefined ? ': ' + detail : ''));
  if (!ok) failures += 1;
}

function fail(why) {
  console.error('view_page_test: ' + why);
  process.exit(1);
}

if (!fs.existsSync(idog)) fail('no idog binary at ' + idog);
if (!fs.existsSync(chromium)) fail('no Chromium at ' + chromium + ' (scripts/install-deps installs it)');
let puppeteer, axePath;
try {
  puppeteer = require('puppeteer-core');
  axePath = require.resolve('axe-core/axe.min.js');
} catch (e) {
  fail('puppeteer-core or axe-core is missing: run scripts/install-deps (npm ci in tests/browser)');
}

const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'idog-view-'));
const token = path.join(dir, 'view.token');
execFileSync(idog, ['keygen', token], { stdio: 'ignore' });
const tokenText = fs.readFileSync(token, 'utf8').trim();
const shipped = fs.readFileSync(path.join(repo, 'config/idog.toml'), 'utf8');
// The shipped default, with the view on a free port, the token, and speech into a file.
const config = shipped
  .replace(/^listen = .*$/m, 'listen = "127.0.0.1:0"\ntoken_file = "' + token + '"')
  .replace(/^sink = .*$/m, 'sink = "wav:' + path.join(dir, 'speech.wav') + '"')
  .replace(/^scenario = "(.*)"$/m, (m, p) => 'scenario = "' + path.join(repo, 'config', p) + '"');
fs.writeFileSync(path.join(dir, 'idog.toml'), config);

const child = spawn(idog, ['run', '--config', path.join(dir, 'idog.toml'), '--duration', '90'],
  { cwd: dir, stdio: ['ignore', 'pipe', 'pipe'] });
let log = '';
const urlPromise = new Promise((resolve, reject) => {
  child.stderr.on('data', (d) => {
    log += d.toString();
    const m = log.match(/live view at (http:\/\/127\.0\.0\.1:\d+\/)/);
    if (m) resolve(m[1]);
  });
  child.on('exit', (code) => reject(new Error('idog ended (' + code + ') before its view:\n' + log)));
  setTimeout(() => reject(new Error('no live view in the log after 20 s:\n' + log)), 20000);
});

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function stateJson(url) {
  const res = await fetch(url + 'state.json');
  return res.json();
}

async function main() {
  const url = await urlPromise;
  console.log('idog serves ' + url);
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--no-first-run'],
  });
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1100, height: 1800 });
    // axe-core is injected as a script of its own: the page's policy allows only its own.
    await page.setBypassCSP(true);
    const consoleErrors = [];
    page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
    page.on('pageerror', (e) => consoleErrors.push(String(e)));

    // The latency from a state change leaving idog to its frame arriving in the browser.
    const cdp = await page.createCDPSession();
    await cdp.send('Network.enable');
    const latencies = [];
    cdp.on('Network.webSocketFrameReceived', (e) => {
      const text = e.response && e.response.payloadData;
      if (!text || text[0] !== '{') return;
      try {
        const m = JSON.parse(text);
        if (m.type === 'change' && typeof m.sent_us === 'number') {
          latencies.push(Date.now() - m.sent_us / 1000);
        }
      } catch (err) { /* not JSON: ignore */ }
    });

    await page.goto(url, { waitUntil: 'load' });
    await page.waitForFunction(() => document.getElementById('connection').textContent.includes('Connected'),
      { timeout: 10000 });
    check(true, 'the page connected');
    await page.waitForFunction(() => document.getElementById('state').textContent === 'guiding',
      { timeout: 20000 });
    check(true, 'the state reached guiding');
    await page.waitForFunction(() => document.getElementById('scan-summary').textContent.includes('laser returns'),
      { timeout: 5000 });
    check(true, 'the laser scan is drawn and described',
      await page.$eval('#scan-summary', (e) => e.textContent));

    // Stop, without the token: the robot stops and stays stopped.
    // Moving first. On a loaded machine or a sanitizer build a stream can go stale and iDog
    // stops itself (fault, then paused, as it must); then a second viewer with the token starts
    // it again, so that the Stop below is the tokenless viewer's.
    let helper = null;
    let before = await stateJson(url);
    const moving = (st) => st.state === 'guiding' && st.speed_mps > 0.05;
    for (let i = 0; i < 200 && !moving(before); ++i) {
      if (before.state === 'paused' || before.state === 'idle') {
        console.log('iDog stopped by itself before the Stop (' + (before.reason || '?') +
          '); starting it again from a viewer with the token');
        if (!helper) {
          helper = await browser.newPage();
          await helper.goto(url, { waitUntil: 'load' });
          await helper.waitForFunction(() => document.getElementById('connection').textContent.includes('Connected'),
            { timeout: 10000 });
          await helper.type('#token', tokenText);
          await helper.click('#unlock');
          await helper.waitForFunction(() => document.getElementById('reply').textContent.includes('Unlock: done'),
            { timeout: 5000 });
        }
        await helper.click('#start');
        await sleep(1000);
      }
      await sleep(100);
      before = await stateJson(url);
    }
    check(moving(before), 'the robot is guiding and moving before Stop',
      before.state + ', ' + before.speed_mps + ' m/s');
    if (helper) await helper.close();
    const t0 = Date.now();
    await page.click('#stop');
    await page.waitForFunction(() => document.getElementById('state').textContent === 'paused',
      { timeout: 5000 });
    const stopShownMs = Date.now() - t0;
    check(true, 'Stop from the page: paused on the page', stopShownMs + ' ms after the click');
    await sleep(1500);
    const after = await stateJson(url);
    check(after.state === 'paused' && Math.abs(after.speed_mps) < 1e-6,
      'the robot has stopped and stays stopped', after.state + ', ' + after.speed_mps + ' m/s');
    const driveStopped = after.drive && after.drive.velocity_mm_s === 0;
    check(driveStopped, 'the last drive command is a stop', JSON.stringify(after.drive));
    await page.waitForFunction(() => document.getElementById('speech').textContent.includes('Stopped from the web page.'),
      { timeout: 5000 }).then(() => check(true, 'iDog said "Stopped from the web page."'))
      .catch(() => check(false, 'iDog said "Stopped from the web page."'));

    // Start without the token: refused, nothing moves.
    await page.click('#start');
    await page.waitForFunction(() => document.getElementById('reply').textContent.includes('refused'),
      { timeout: 5000 });
    check(true, 'Start without the token is refused', await page.$eval('#reply', (e) => e.textContent));
    await sleep(700);
    check((await stateJson(url)).state === 'paused', 'still paused after the refused Start');

    // With the token: Start goes.
    await page.type('#token', tokenText);
    await page.click('#unlock');
    await page.waitForFunction(() => document.getElementById('reply').textContent.includes('Unlock: done'),
      { timeout: 5000 });
    await page.click('#start');
    await page.waitForFunction(() => document.getElementById('state').textContent === 'guiding',
      { timeout: 5000 });
    check(true, 'Start with the token: guiding again');

    // Tuning with the token: applied, and the line to keep it is shown.
    const kp = '#tune-control-kp';
    await page.$eval(kp, (e) => { e.value = ''; });
    await page.type(kp, '2.5');
    await page.click('button[aria-label="Apply control.kp"]');
    const lines = await page.waitForFunction(() => {
      const t = document.getElementById('config-lines').textContent;
      return t.includes('kp = 2.5') ? t : false;
    }, { timeout: 5000 }).then((h) => h.jsonValue()).catch(() => false);
    check(Boolean(lines) && lines.includes('[control]'), 'tuning kp shows the config lines to keep it',
      JSON.stringify(lines));

    await page.click('#pictures');
    const pictured = await page.waitForFunction(() => {
      const img = document.getElementById('camera');
      return !img.hidden && img.naturalWidth > 0 ? img.naturalWidth + 'x' + img.naturalHeight : false;
    }, { timeout: 10000 }).then((h) => h.jsonValue()).catch(() => false);
    check(Boolean(pictured), 'the camera picture arrives', pictured);

    await page.addScriptTag({ path: axePath });
    const axe = await page.evaluate(async () => {
      const r = await window.axe.run(document, { resultTypes: ['violations'] });
      return r.violations.map((v) => v.id + ' (' + v.impact + '): ' + v.help + ' ' +
        v.nodes.map((n) => n.target.join(' ')).join(', '));
    });
    check(axe.length === 0, 'axe-core finds no accessibility violations', axe.join('; ') || 'none');

    if (latencies.length) {
      const sorted = latencies.slice().sort((a, b) => a - b);
      console.log('state change to the browser: ' + sorted.length + ' changes, median ' +
        sorted[Math.floor(sorted.length / 2)].toFixed(1) + ' ms, most ' + sorted[sorted.length - 1].toFixed(1) + ' ms');
    }
    check(latencies.length >= 2, 'state changes were timed', latencies.length);
    check(consoleErrors.length === 0, 'no errors in the page\'s console', consoleErrors.join('; ') || 'none');
    if (screenshot) {
      fs.mkdirSync(path.dirname(path.resolve(screenshot)), { recursive: true });
      await page.screenshot({ path: screenshot, fullPage: true });
      console.log('screenshot: ' + screenshot);
    }
  } finally {
    await browser.close();
  }
}

main().then(() => {
  child.kill('SIGINT');
  child.on('exit', (code) => {
    check(code === 0, 'idog ended cleanly on SIGINT', code);
    if (!/viewer \d+ \(127\.0\.0\.1:\d+\): stop/.test(log)) check(false, 'the stop is in idog\'s log');
    check(log.includes('tuned control.kp (from the web page); in the config file: [control] kp = 2.5'),
      'the controller applied the tuning and logged its config line');
    fs.rmSync(dir, { recursive: true, force: true });
    if (failures) console.log('idog log:\n' + log);
    console.log(failures ? failures + ' check(s) failed' : 'all checks passed');
    process.exit(failures ? 1 : 0);
  });
}).catch((e) => {
  console.error(e && e.stack ? e.stack : e);
  console.error('idog log:\n' + log);
  child.kill('SIGKILL');
  process.exit(1);
});
