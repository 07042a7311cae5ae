// The CI smoke of the watch load test (issue 15; bench/watch_load/load.mjs, whose whole
// 12-minute version is bench/watch_load_study): physiod --simulate at real speed, a 60-s
// session watched by 20 WebSocket clients taking every frame class, a round of REST
// exports every 20 s while it runs, then 200 concurrent REST clients on
// GET /api/v1/sessions for 5 s. It asserts the functional results only: every client got
// imu, breath, zone and session frames, all of them the same number of frames made in
// one window (after the last client joined, up to the stop), no "dropped" report, every
// export and REST answer 200. The latency, memory and CPU figures are printed, not
// asserted: CI's machine is shared and noisy. No paused client: at real speed one is
// closed only after about a minute of its own (its buffers fill, then the 10-s stall
// timeout), longer than this session; the daemon's close of a stalled client is a C++
// test (and bench/watch_load_study measures it).
// Run: PHYSIOD_BIN=build/release/daemon/physiod node --test tests/web/watch_load.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const physiodBin = process.env.PHYSIOD_BIN;
const loadScript = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..', 'bench', 'watch_load', 'load.mjs');

const kSessionS = 60;
const kClients = 20;
const kRestClients = 200;
const kRestSeconds = 5;
const kExportsEveryS = 20;
// Rounds of exports in the session: at 20 and 40 s (none at the stop).
const kExpectedExportRounds = Math.ceil(kSessionS / kExportsEveryS) - 1;
// Start (about 5 s: the devices must stream first), session, 3 s of drain, the REST
// burst, the stop: about 75 s here; past this the run is stuck (ms).
const kTestTimeoutMs = 100000;
const kClassesEveryClientGets = ['imu', 'breath', 'zone', 'session'];

test('20 watch clients, exports and a REST burst: no frame lost, every answer 200', { timeout: kTestTimeoutMs }, async () => {
  assert.ok(physiodBin, 'PHYSIOD_BIN must name the physiod binary');
  const dir = mkdtempSync(join(tmpdir(), 'physiod-watch-smoke-'));
  const jsonFile = join(dir, 'load.json');
  try {
    const child = spawn(process.execPath, [loadScript, '--physiod', physiodBin, '--duration', String(kSessionS),
      '--clients', String(kClients), '--paused', 'no', '--rest-clients', String(kRestClients),
      '--rest-seconds', String(kRestSeconds), '--exports-every', String(kExportsEveryS), '--json', jsonFile],
    { stdio: ['ignore', 'pipe', 'pipe'] });
    let output = '';
    child.stdout.on('data', (c) => { output += c; });
    child.stderr.on('data', (c) => { output += c; });
    const code = await new Promise((r) => child.on('exit', r));
    console.log(output);
    assert.equal(code, 0, `load.mjs failed (exit ${code}):\n${output}`);

    const r = JSON.parse(readFileSync(jsonFile, 'utf8'));
    assert.deepEqual(r.failures, []);
    assert.equal(r.clients.length, kClients);
    for (const c of r.clients) {
      for (const cls of kClassesEveryClientGets) assert.ok(c.by_class[cls] > 0, `client ${c.index} got no ${cls} frame: ${JSON.stringify(c.by_class)}`);
      assert.deepEqual(c.dropped_reports, [], `client ${c.index} was told it lost frames`);
      assert.equal(c.closed_early, null, `client ${c.index} was closed by the daemon`);
    }
    // The window starts a second after the last client's open and ends at the stop: every
    // client was in the daemon's hub for all of it, so the counts must be equal.
    const f = r.frames_per_client;
    assert.ok(f.min > 0, 'frames in the window');
    assert.equal(f.max, f.min, `frames per client in the window: ${f.min} to ${f.max}`);

    assert.ok(r.exports.rounds >= kExpectedExportRounds, `${r.exports.rounds} export rounds`);
    for (const [path, x] of Object.entries(r.exports.by_path)) {
      assert.ok(x.statuses.every((s) => s === 200), `export ${path}: ${x.statuses}`);
    }
    assert.ok(r.rest.requests > kRestClients, `${r.rest.requests} REST requests`);
    assert.equal(r.rest.non_200, 0, `REST answers: ${JSON.stringify(r.rest.statuses)}`);
    assert.equal(r.session.stop_status, 200);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
