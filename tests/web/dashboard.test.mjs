// The dashboard (web/) in a real browser: Debian's Chromium, headless, driven by
// playwright-core, against the real physiod binary in --simulate mode. The page must go
// live on the WebSocket watch, show both devices streaming, the phase the detector starts
// in (rest: the simulated athlete stands for the first 2 minutes), the first breath's
// heart rate and VO2 as numbers, a drawn ankle trace, and say so when the daemon goes
// away. It is opened as `physio token` prints it (/?token=TOKEN, the token physiod made
// in its state folder): the page must take the token out of the address bar, keep it
// across a reload, and send it on the watch (?token=). A screenshot is left in
// SCREENSHOT_DIR.
// Run: node --test tests/web/dashboard.test.mjs  (PHYSIOD_BIN, SCREENSHOT_DIR from ctest)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const physiodBin = process.env.PHYSIOD_BIN;
const screenshotDir = process.env.SCREENSHOT_DIR || tmpdir();
const chromiumPath = process.env.CHROMIUM || '/usr/bin/chromium';

// Chromium as root in a sandboxed VM with no network beyond loopback.
const kChromiumArgs = ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

function startDaemon(dir) {
  const daemon = spawn(physiodBin, ['--simulate', '--db', join(dir, 's.db'), '--listen', '127.0.0.1:0'],
    { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  const url = new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`physiod did not start:\n${log}`)), 20000);
    daemon.stderr.on('data', (chunk) => {
      log += chunk;
      const m = /dashboard at (http:\/\/\S+)/.exec(log);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    daemon.on('exit', (code) => reject(new Error(`physiod exited with ${code}:\n${log}`)));
  });
  return { daemon, url, log: () => log };
}

test('the dashboard follows the simulated session live and notices the daemon leaving', async () => {
  assert.ok(physiodBin, 'PHYSIOD_BIN must name the physiod binary');
  const dir = mkdtempSync(join(tmpdir(), 'physiod-web-'));
  const { daemon, url, log } = startDaemon(dir);
  const browser = await chromium.launch({ executablePath: chromiumPath, headless: true, args: kChromiumArgs });
  try {
    const page = await browser.newPage({ viewport: { width: 412, height: 915 } });  // a phone
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    const watchUrls = [];
    page.on('websocket', (ws) => watchUrls.push(ws.url()));
    const started = Date.now();
    const base = await url;
    // physiod made the token at its start, next to its database (mode 0600).
    const token = readFileSync(join(dir, 'token'), 'utf8').split('\n')[0];
    assert.match(token, /^[0-9a-f]{64}$/);
    await page.goto(`${base}?token=${token}`);

    await page.waitForSelector('#link[data-state="live"]', { timeout: 20000 });
    const liveMs = Date.now() - started;
    assert.equal(new URL(page.url()).search, '', 'the token is taken out of the address bar');
    assert.equal(watchUrls.length, 1);
    assert.equal(new URL(watchUrls[0]).searchParams.get('token'), token, 'the watch carries the token');
    // A reload keeps it (sessionStorage), though the address no longer holds it.
    await page.reload();
    await page.waitForSelector('#link[data-state="live"]', { timeout: 20000 });
    assert.equal(new URL(watchUrls[watchUrls.length - 1]).searchParams.get('token'), token);
    await page.waitForSelector('#dev-imu[data-state="streaming"]', { timeout: 20000 });
    await page.waitForSelector('#dev-gas[data-state="streaming"]', { timeout: 20000 });
    await page.waitForFunction(() => document.getElementById('phase').textContent === 'rest', null,
      { timeout: 20000 });
    await page.waitForFunction(() => /^\d+$/.test(document.getElementById('hr').textContent), null,
      { timeout: 30000 });
    const breathMs = Date.now() - started;

    const hr = Number(await page.textContent('#hr'));
    const vo2 = Number(await page.textContent('#vo2'));
    assert.ok(hr > 40 && hr < 120, `resting heart rate ${hr} bpm`);
    assert.ok(vo2 > 150 && vo2 < 1000, `resting VO2 ${vo2} ml/min`);
    assert.match(await page.textContent('#version'), /^physiod \d+\.\d+\.\d+, watch protocol 1\.\d+$/);
    assert.match(await page.textContent('#phase-since'), /^for \d+:\d\d$/);
    // The ankle trace is drawn: once a couple of seconds of imu frames are in, its line
    // covers more than 100 pixels.
    const tracePixels = () => {
      const c = document.getElementById('imu-trace');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 3; i < d.length; i += 4) n += d[i] > 0 ? 1 : 0;
      return n;
    };
    await page.waitForFunction(`(${tracePixels})() > 100`, null, { timeout: 10000 });
    const drawn = await page.evaluate(tracePixels);
    assert.ok(drawn > 100, `${drawn} pixels drawn in the ankle trace`);
    await page.screenshot({ path: join(screenshotDir, 'dashboard.png'), fullPage: true });

    daemon.kill('SIGTERM');
    await page.waitForSelector('#link[data-state="down"]', { timeout: 5000 });
    assert.match(await page.textContent('#link'), /^reconnecting in \d\.\d s$/);
    assert.deepEqual(errors, [], 'no script errors on the page');
    assert.ok(!log().includes(token), 'physiod never logs the token');
    console.log(`[ measured ] dashboard live after ${liveMs} ms, first breath shown after ${breathMs} ms ` +
      `(HR ${hr} bpm, VO2 ${vo2} ml/min), ${drawn} trace pixels`);
  } catch (e) {
    e.message += `\nphysiod's log:\n${log()}`;
    throw e;
  } finally {
    await browser.close();
    daemon.kill('SIGKILL');
    rmSync(dir, { recursive: true, force: true });
  }
});
