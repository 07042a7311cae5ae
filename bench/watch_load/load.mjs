// The watch load test of issue 15: one physiod --simulate at real speed (a stair session
// of --duration seconds), N WebSocket clients on GET /api/v1/watch taking every frame
// class, rounds of REST exports while the session runs, optionally one paused client
// that stops reading, then a burst of concurrent REST clients on GET /api/v1/sessions.
// The load generator and the daemon run on this machine in this one run, so both CPU
// figures are reported.
//
// What it measures:
//   - latency from a frame's creation in the pipeline ("made_ns", CLOCK_MONOTONIC ns) to
//     its arrival at a client (process.hrtime.bigint(), the same clock on Linux): p50,
//     p99 and max over every reading client and frame, and per frame class;
//   - the frames each reading client got in one window (made after the last client
//     joined, up to the session's stop): they must all be equal, with no "dropped" report;
//   - with --paused yes: a client (Python, stdlib only, receive buffer 4096 bytes set
//     before connect) joins after 60 s of session and reads nothing after the 101: the
//     time until the daemon closes it (seen from the kernel's TCP table, then confirmed by
//     reading to the end), the daemon's log line about it, and the others' p99 while it
//     was connected against their p99 in an equal window before it joined (goal: within
//     1.5x); the daemon's VmRSS meanwhile;
//   - the daemon's VmRSS (once a second: start, max, end) and CPU (utime + stime), the
//     generator's CPU (main thread, export worker, Python child): seconds and % of one core;
//   - each export's time (breaths.csv, events, models, imu?format=ndjson);
//   - the REST burst: requests/s, p50 and p99.
// Latency figures are reported, never asserted (the machine is noisy). Exit status: 0
// when every functional check held, 1 when one failed (a reading client lost frames or
// got a dropped report, a client got no frames, an export or a REST answer not 200, the
// paused client not closed although the run was long enough), 2 when it could not run.
//
// Run (`npm ci --prefix tests/web --no-audit --no-fund` installs ws; needs python3):
//   node bench/watch_load/load.mjs [--physiod build/release/daemon/physiod] [--duration 720]
//     [--clients 20] [--paused yes|no] [--rest-clients 200] [--rest-seconds 20]
//     [--exports-every 30] [--json FILE]
// bench/watch_load_study runs it twice for the whole session; tests/web/watch_load.test.mjs
// is the 60-s CI smoke.
import { execFileSync, spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import http from 'node:http';
import { createRequire } from 'node:module';
import { cpus, loadavg, tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { Worker, isMainThread, parentPort, workerData } from 'node:worker_threads';

const kRepoRoot = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');

// --- Names for the numbers -------------------------------------------------------------

const kNsPerMs = 1e6;
const kNsPerS = 1e9;
const kUsPerS = 1e6;
const kMsPerS = 1e3;
// When the paused client joins, in seconds of session: the others have a steady minute
// behind them to compare against (the equal window before it joined).
const kPausedJoinS = 60;
// The paused client's receive buffer (SO_RCVBUF, bytes; Linux doubles it, socket(7)):
// small, so that its window shuts after a few frames and the daemon's send buffer fills.
const kPausedReceiveBufferBytes = 4096;
// How long after joining the daemon has to close the paused client before that counts
// as a failure, in seconds: its 64-KB send buffer (128 KB as Linux counts it) at the
// watch's few kB/s fills in well under a minute, then the 10-s stall timeout runs.
const kPausedCloseDeadlineS = 120;
// The daemon's log line for a stalled watch client closed (api/watch_session.cpp).
const kStallLogPattern = /watch: \S+: nothing could be written to it for 10000 ms[^\n]*/;
// The frame-count window starts this long (1 s) after the last client's open: the daemon
// adds a client to its watch after writing the 101, so a frame made just after the
// client read the 101 may be made before it was added, and is not for it.
const kCountWindowMarginNs = 1_000_000_000n;
// After the stop, the clients keep reading this long (ms) so that every frame made before
// it has arrived before they close (a frame later than that is a latency problem, seen).
const kDrainMs = 3000;
// How long the devices get to stream after the start (ms), and the health poll's period.
const kDevicesStreamingTimeoutMs = 30000;
const kHealthPollMs = 250;
const kDaemonStartTimeoutMs = 20000;
const kClientsOpenTimeoutMs = 10000;
const kClientCloseTimeoutMs = 2000;
// The paused client exits once its stdin closes, at most after its last read's 5-s wait
// (DRAIN_TIMEOUT_S in it) and its start-up (ms).
const kPausedClientExitTimeoutMs = 8000;
const kDaemonExitTimeoutMs = 10000;
// The daemon's VmRSS is sampled this often (ms).
const kRssSampleMs = 1000;
// The exports of one round (while the session runs), in order; IMU_NDJSON is the large
// chunked stream of the raw IMU.
const kExportPaths = ['breaths.csv', 'events', 'models', 'imu?format=ndjson'];
// How much of the daemon's log is shown with a failure (characters).
const kLogTailChars = 4000;

// --- The paused client: Python 3, stdlib only ------------------------------------------
// node cannot set SO_RCVBUF before connect, so this one is Python. It prints one JSON
// object a line on stdout, each with "event" and "t_ns" (time.monotonic_ns(), the
// CLOCK_MONOTONIC of process.hrtime). It learns that the daemon closed the connection
// from the kernel's TCP table (/proc/net/tcp: the daemon's side of it leaves
// ESTABLISHED), without reading: the daemon's FIN waits behind the bytes it could not
// send, so recv() would see it only after reading them all. Then it reads to the end to
// confirm (b'' or ECONNRESET), and waits for its stdin to close before it exits.
const kPausedClientPy = String.raw`
import base64, hashlib, json, os, select, socket, struct, sys, time

host, port, rcvbuf = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
POLL_S = 0.2            # how often the TCP table is read (s)
DRAIN_TIMEOUT_S = 5.0   # once closed, how long one read may wait for the rest (s)
HEADER_LIMIT = 8192     # bytes of the 101 answer's head at most
READ_BYTES = 65536      # one read's size, on stdin and at the end on the socket
WS_GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11"  # RFC 6455, section 1.3
ESTABLISHED = "01"      # the st column of /proc/net/tcp (include/net/tcp_states.h)

def emit(event, **fields):
    print(json.dumps({"event": event, "t_ns": time.monotonic_ns(), **fields}), flush=True)

def proc_address(ip, p):
    # /proc/net/tcp prints the address as the host-order int of the network-order bytes.
    return "%08X:%04X" % (struct.unpack("=I", socket.inet_aton(ip))[0], p)

def tcp_rows():
    with open("/proc/net/tcp") as table:
        next(table)
        for line in table:
            c = line.split()
            tx, rx = (int(v, 16) for v in c[4].split(":"))
            yield c[1], c[2], c[3], tx, rx

def wait_for_stdin_eof():
    while os.read(0, READ_BYTES):
        pass

s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)  # before connect: the window scale follows it
s.connect((host, port))
key = base64.b64encode(os.urandom(16)).decode()
s.sendall(("GET /api/v1/watch HTTP/1.1\r\nHost: %s:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n\r\n" % (host, port, key)).encode())
head = b""
while not head.endswith(b"\r\n\r\n"):
    byte = s.recv(1)  # one byte at a time: none of the frames behind the answer is taken
    if not byte or len(head) > HEADER_LIMIT:
        emit("failed", reason="no complete 101 answer", head=head.decode("latin-1"))
        sys.exit(1)
    head += byte
lines = head.decode("latin-1").split("\r\n")
expected = base64.b64encode(hashlib.sha1((key + WS_GUID).encode()).digest()).decode()
accept = [l.split(":", 1)[1].strip() for l in lines if l.lower().startswith("sec-websocket-accept:")]
if not lines[0].startswith("HTTP/1.1 101") or accept != [expected]:
    emit("failed", reason="not a WebSocket upgrade", head=head.decode("latin-1"))
    sys.exit(1)
local_ip, local_port = s.getsockname()
mine, theirs = proc_address(local_ip, local_port), proc_address(host, port)
emit("open", rcvbuf_bytes=s.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF), local_port=local_port)

most_queued, filled_ns, max_daemon_tx, max_own_rx = 0, time.monotonic_ns(), 0, 0
closed, daemon_side_seen = None, False
while closed is None:
    ready, _, _ = select.select([0], [], [], POLL_S)
    if ready and not os.read(0, READ_BYTES):
        emit("not_closed", max_daemon_tx_bytes=max_daemon_tx, max_own_rx_bytes=max_own_rx)
        sys.exit(0)
    daemon_side, own_rx = None, 0
    for local, remote, state, tx, rx in tcp_rows():
        if local == theirs and remote == mine:
            daemon_side = (state, tx)
        elif local == mine and remote == theirs:
            own_rx = rx
    daemon_side_seen = daemon_side_seen or daemon_side is not None
    if daemon_side_seen and (daemon_side is None or daemon_side[0] != ESTABLISHED):
        closed = daemon_side[0] if daemon_side else "gone"
        break  # not counted below: the close queues the daemon's FIN, one more byte
    daemon_tx = daemon_side[1] if daemon_side else 0
    max_daemon_tx, max_own_rx = max(max_daemon_tx, daemon_tx), max(max_own_rx, own_rx)
    if daemon_tx + own_rx > most_queued:
        most_queued, filled_ns = daemon_tx + own_rx, time.monotonic_ns()
emit("closed_by_daemon", daemon_state=closed, filled_ns=filled_ns,
     max_daemon_tx_bytes=max_daemon_tx, max_own_rx_bytes=max_own_rx)

s.settimeout(DRAIN_TIMEOUT_S)
drained, how = 0, None
while how is None:
    try:
        chunk = s.recv(READ_BYTES)
        if chunk:
            drained += len(chunk)
        else:
            how = "eof"
    except ConnectionResetError:
        how = "reset"
    except socket.timeout:
        how = "timeout"  # still open after all: the table was wrong
emit("end_seen", how=how, drained_bytes=drained)
wait_for_stdin_eof()
t = os.times()
emit("cpu", cpu_s=t.user + t.system)
`;

// --- The export worker: its own event loop, so that reading a large export does not
// delay the watch clients' message handlers (it would show as latency that is not the
// daemon's). It shares the process, so process.cpuUsage() counts it.
function exportWorker() {
  const { base, token } = workerData;
  parentPort.on('message', async ({ id }) => {
    const started = process.hrtime.bigint();
    const results = [];
    for (const path of kExportPaths) {
      const t = process.hrtime.bigint();
      let status = 0;
      let bytes = 0;
      let error = null;
      try {
        const res = await fetch(`${base}api/v1/sessions/${id}/${path}`, { headers: { authorization: `Bearer ${token}` } });
        status = res.status;
        for await (const chunk of res.body) bytes += chunk.length;
      } catch (e) {
        error = String(e);
      }
      results.push({ path, status, bytes, ms: Number(process.hrtime.bigint() - t) / kNsPerMs, error });
    }
    parentPort.postMessage({ results, ms: Number(process.hrtime.bigint() - started) / kNsPerMs });
  });
}

// --- Small helpers ---------------------------------------------------------------------

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const now = () => process.hrtime.bigint();

function withTimeout(promise, ms, what) {
  let timer;
  return Promise.race([promise, new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`${what}: no answer in ${ms} ms`)), ms);
  })]).finally(() => clearTimeout(timer));
}

// Nearest-rank percentile of an ascending Float64Array.
function percentile(sorted, p) {
  if (sorted.length === 0) return null;
  return sorted[Math.max(0, Math.ceil((p / 100) * sorted.length) - 1)];
}

function summarize(values) {
  const sorted = Float64Array.from(values).sort();
  return {
    n: sorted.length,
    min: sorted.length ? sorted[0] : null,
    p50: percentile(sorted, 50),
    p99: percentile(sorted, 99),
    max: sorted.length ? sorted[sorted.length - 1] : null,
  };
}

const fixed = (v, digits = 1) => (v === null || v === undefined ? 'n/a' : v.toFixed(digits));
const fmtStats = (s) => `p50 ${fixed(s.p50, 2)} ms, p99 ${fixed(s.p99, 2)} ms, max ${fixed(s.max, 2)} ms (${s.n} frames)`;

// utime + stime of a process in seconds (proc(5): fields 14 and 15, after the command's
// parenthesis, which may itself hold spaces).
function processCpuS(pid, clockTicks) {
  try {
    const stat = readFileSync(`/proc/${pid}/stat`, 'utf8');
    const fields = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
    const kUtime = 14 - 3;  // fields[0] is field 3 (state)
    const kStime = 15 - 3;
    return (Number(fields[kUtime]) + Number(fields[kStime])) / clockTicks;
  } catch {
    return null;
  }
}

function processRssKb(pid) {
  try {
    const m = /^VmRSS:\s+(\d+) kB/m.exec(readFileSync(`/proc/${pid}/status`, 'utf8'));
    return m ? Number(m[1]) : null;
  } catch {
    return null;
  }
}

const generatorCpuS = () => {
  const u = process.cpuUsage();
  return (u.user + u.system) / kUsPerS;  // cpuUsage() counts µs
};

function parseOptions() {
  const { values } = parseArgs({
    options: {
      physiod: { type: 'string', default: join(kRepoRoot, 'build/release/daemon/physiod') },
      duration: { type: 'string', default: '720' },
      clients: { type: 'string', default: '20' },
      paused: { type: 'string', default: 'yes' },
      'rest-clients': { type: 'string', default: '200' },
      'rest-seconds': { type: 'string', default: '20' },
      'exports-every': { type: 'string', default: '30' },
      json: { type: 'string' },
    },
    strict: true,
  });
  const number = (name, min) => {
    const v = Number(values[name]);
    if (!Number.isFinite(v) || v < min) throw new Error(`--${name} ${values[name]}: a number >= ${min} expected`);
    return v;
  };
  if (!['yes', 'no'].includes(values.paused)) throw new Error(`--paused ${values.paused}: yes or no expected`);
  return {
    physiod: values.physiod,
    durationS: number('duration', 1),
    clients: Math.trunc(number('clients', 1)),
    paused: values.paused === 'yes',
    restClients: Math.trunc(number('rest-clients', 0)),
    restSeconds: number('rest-seconds', 0),
    exportsEveryS: number('exports-every', 1),
    json: values.json,
  };
}

// --- The daemon ------------------------------------------------------------------------

function startDaemon(binary, dir) {
  const child = spawn(binary, ['--simulate', '--db', join(dir, 's.db'), '--listen', '127.0.0.1:0'],
    { stdio: ['ignore', 'ignore', 'pipe'] });
  const daemon = { child, log: '', stallLine: null, stallSeenNs: null, exited: null };
  const exited = new Promise((r) => {
    child.on('exit', (code, signal) => { daemon.exited = { code, signal }; r(); });
    child.on('error', (e) => { daemon.exited = { error: String(e) }; r(); });  // it never ran
  });
  daemon.exitedPromise = exited;
  daemon.url = new Promise((resolveUrl, reject) => {
    const timer = setTimeout(() => reject(new Error(`physiod did not start:\n${daemon.log}`)), kDaemonStartTimeoutMs);
    child.stderr.setEncoding('utf8');
    child.stderr.on('data', (chunk) => {
      daemon.log += chunk;
      const m = /dashboard at (http:\/\/\S+)/.exec(daemon.log);
      if (m) { clearTimeout(timer); resolveUrl(m[1]); }
      const stall = kStallLogPattern.exec(daemon.log);
      if (stall && daemon.stallLine === null) { daemon.stallLine = stall[0]; daemon.stallSeenNs = now(); }
    });
    exited.then(() => reject(new Error(`physiod exited (${JSON.stringify(daemon.exited)}):\n${daemon.log}`)));
  });
  return daemon;
}

async function waitForDevicesStreaming(base) {
  const deadline = Date.now() + kDevicesStreamingTimeoutMs;
  let last = null;
  while (Date.now() < deadline) {
    try {
      const health = await (await fetch(`${base}api/v1/health`)).json();
      last = health.devices;
      const state = (name) => health.devices.find((d) => d.name === name)?.state;
      if (state('imu') === 'streaming' && state('gas') === 'streaming') return;
    } catch {
      // not answering yet: poll again
    }
    await sleep(kHealthPollMs);
  }
  throw new Error(`the devices did not stream within ${kDevicesStreamingTimeoutMs} ms: ${JSON.stringify(last)}`);
}

// --- The reading watch clients ---------------------------------------------------------

// Every frame the pipeline made ends with its "made_ns" (a uint64: read as a BigInt from
// the text, JSON.parse would round it once the daemon's host is up for over 104 days).
const kMadeNs = /"made_ns":(\d+)\}\s*$/;

// What every reading client got, frame by frame (frames made after its open; the ones
// before are the late joiner's catch-up), in columns: latency (ms), made (ms from the
// origin: the load's start), class and client indices.
class Samples {
  constructor() { this.latencyMs = []; this.madeMs = []; this.cls = []; this.client = []; this.classNames = []; }
  classIndex(name) {
    let i = this.classNames.indexOf(name);
    if (i < 0) { i = this.classNames.length; this.classNames.push(name); }
    return i;
  }
  push(latencyMs, madeMs, cls, client) { this.latencyMs.push(latencyMs); this.madeMs.push(madeMs); this.cls.push(cls); this.client.push(client); }
}

function openWatchClient(WebSocket, index, watchUrl, samples, originNs) {
  const c = { index, ws: null, openNs: null, total: 0, catchUp: 0, byClass: {}, answers: {}, dropped: [], closedEarly: null, error: null };
  c.ws = new WebSocket(watchUrl, { perMessageDeflate: false });
  c.ws.on('message', (data, isBinary) => {
    const arrived = now();
    const text = data.toString('utf8');
    const cls = isBinary ? '(binary)' : JSON.parse(text).class;
    const made = kMadeNs.exec(text);
    c.total += 1;
    c.byClass[cls] = (c.byClass[cls] || 0) + 1;
    if (!made) {
      // version, and the answers (pong, watch, error): no made_ns.
      c.answers[cls] = (c.answers[cls] || 0) + 1;
      if (cls === 'error') {
        const frame = JSON.parse(text);
        if ('dropped' in frame) c.dropped.push(frame);
      }
      return;
    }
    const madeNs = BigInt(made[1]);
    if (madeNs < c.openNs) { c.catchUp += 1; return; }
    samples.push(Number(arrived - madeNs) / kNsPerMs, Number(madeNs - originNs) / kNsPerMs, samples.classIndex(cls), index);
  });
  c.opened = new Promise((resolveOpen, reject) => {
    c.ws.once('open', () => { c.openNs = now(); resolveOpen(); });
    c.ws.once('error', reject);
  });
  c.ws.on('error', (e) => { c.error = String(e); });  // after the open: the close that follows is a failure
  c.ws.on('close', (code) => { if (!c.closing) c.closedEarly = code; });
  return c;
}

async function closeWatchClient(c) {
  c.closing = true;
  const closed = new Promise((r) => c.ws.once('close', r));
  c.ws.close();
  try { await withTimeout(closed, kClientCloseTimeoutMs, `watch client ${c.index} close`); } catch { c.ws.terminate(); }
}

// --- The paused client -----------------------------------------------------------------

function startPausedClient(host, port) {
  const child = spawn('python3', ['-c', kPausedClientPy, host, String(port), String(kPausedReceiveBufferBytes)],
    { stdio: ['pipe', 'pipe', 'pipe'] });
  const p = { child, events: {}, stderr: '', exited: null, startedNs: now() };
  let pending = '';
  child.stdout.setEncoding('utf8');
  child.stdout.on('data', (chunk) => {
    pending += chunk;
    let nl;
    while ((nl = pending.indexOf('\n')) >= 0) {
      const line = pending.slice(0, nl);
      pending = pending.slice(nl + 1);
      if (!line.trim()) continue;
      const e = JSON.parse(line);
      p.events[e.event] = e;
    }
  });
  child.stderr.setEncoding('utf8');
  child.stderr.on('data', (chunk) => { p.stderr += chunk; });
  child.stdin.on('error', () => {});  // EPIPE when it had already exited: its events say why
  p.exitedPromise = new Promise((r) => child.on('exit', (code) => { p.exited = code; r(); }));
  return p;
}

// --- The REST burst: `clients` loops, each with its keep-alive socket, a request always
// in flight, for `seconds`.
async function restBurst(base, token, clients, seconds) {
  const agent = new http.Agent({ keepAlive: true, maxSockets: clients });
  const url = new URL(`${base}api/v1/sessions`);
  const latencies = [];
  const statuses = {};
  const get = () => new Promise((resolveGet) => {
    const req = http.get(url, { agent, headers: { authorization: `Bearer ${token}` } }, (res) => {
      res.resume();
      res.on('end', () => resolveGet(res.statusCode));
      res.on('error', () => resolveGet(0));
    });
    req.on('error', () => resolveGet(0));
  });
  const started = now();
  const end = started + BigInt(Math.round(seconds * kMsPerS)) * 1000000n;
  const loop = async () => {
    while (now() < end) {
      const t = now();
      const status = await get();
      latencies.push(Number(now() - t) / kNsPerMs);
      statuses[status] = (statuses[status] || 0) + 1;
    }
  };
  await Promise.all(Array.from({ length: clients }, loop));
  const wallS = Number(now() - started) / kNsPerS;
  agent.destroy();
  const stats = summarize(latencies);
  const non200 = Object.entries(statuses).filter(([s]) => s !== '200').reduce((n, [, k]) => n + k, 0);
  return { clients, seconds, wall_s: wallS, requests: latencies.length, statuses, non_200: non200,
    requests_per_s: latencies.length / wallS, latency_ms: stats };
}

// --- The run ---------------------------------------------------------------------------

const kUsage = 'usage: node bench/watch_load/load.mjs [--physiod PATH] [--duration S] [--clients N] [--paused yes|no] ' +
  '[--rest-clients N] [--rest-seconds S] [--exports-every S] [--json FILE]';

async function main() {
  let o;
  try {
    o = parseOptions();
  } catch (e) {
    console.error(`load.mjs: ${e.message}\n${kUsage}`);
    return 2;
  }
  const require = createRequire(join(kRepoRoot, 'tests/web/package.json'));
  let WebSocket;
  try {
    WebSocket = require('ws');
  } catch {
    console.error('load.mjs: ws is not installed: npm ci --prefix tests/web --no-audit --no-fund');
    return 2;
  }
  const clockTicks = Number(execFileSync('getconf', ['CLK_TCK'], { encoding: 'utf8' }).trim());
  const failures = [];
  const dir = mkdtempSync(join(tmpdir(), 'physiod-watch-load-'));
  const daemon = startDaemon(o.physiod, dir);
  const pid = daemon.child.pid;
  const rss = [];
  let rssTimer = null;
  let worker = null;
  const clients = [];
  let paused = null;
  const report = { options: o, machine: { cores: cpus().length, loadavg_start: loadavg() } };
  try {
    const base = await daemon.url;
    const { hostname, port } = new URL(base);
    const token = readFileSync(join(dir, 'token'), 'utf8').split('\n')[0];
    await waitForDevicesStreaming(base);
    const sampleRss = () => rss.push({ t_ns: now(), kb: processRssKb(pid) });
    sampleRss();
    rssTimer = setInterval(sampleRss, kRssSampleMs);

    // The watch phase: from before the clients connect to after they closed.
    const cpuStart = { daemon: processCpuS(pid, clockTicks), generator: generatorCpuS(), t: now() };
    const samples = new Samples();
    // Frames are timed from here (before the clients connect); the report's times are
    // from the session's start (sessionStartNs).
    const originNs = now();
    const watchUrl = `ws://${hostname}:${port}/api/v1/watch`;
    for (let i = 0; i < o.clients; i++) clients.push(openWatchClient(WebSocket, i, watchUrl, samples, originNs));
    await withTimeout(Promise.all(clients.map((c) => c.opened)), kClientsOpenTimeoutMs, 'the watch clients');
    const lastOpenNs = clients.reduce((m, c) => (c.openNs > m ? c.openNs : m), 0n);

    const started = await fetch(`${base}api/v1/sessions`, {
      method: 'POST',
      headers: { authorization: `Bearer ${token}`, 'content-type': 'application/json' },
      body: JSON.stringify({ athlete: { name: 'Load', age_years: 30, mass_kg: 70 } }),
    });
    if (started.status !== 201) throw new Error(`POST /api/v1/sessions: ${started.status} ${await started.text()}`);
    const sessionId = (await started.json()).id;
    const sessionStartNs = now();
    const sinceStartS = () => Number(now() - sessionStartNs) / kNsPerS;

    worker = new Worker(fileURLToPath(import.meta.url), { workerData: { base, token } });
    const rounds = [];
    let skippedRounds = 0;
    let roundInFlight = null;
    const exportTimer = setInterval(() => {
      if (sinceStartS() >= o.durationS) return;
      if (roundInFlight) { skippedRounds += 1; return; }  // the last round is still running
      const atS = sinceStartS();
      roundInFlight = new Promise((r) => worker.once('message', (m) => { rounds.push({ at_s: atS, ...m }); roundInFlight = null; r(); }));
      worker.postMessage({ id: sessionId });
    }, o.exportsEveryS * kMsPerS);

    if (o.paused && o.durationS > kPausedJoinS) {
      await sleep(kPausedJoinS * kMsPerS);
      paused = startPausedClient(hostname, Number(port));
    }
    await sleep(Math.max(0, o.durationS - sinceStartS()) * kMsPerS);
    clearInterval(exportTimer);

    const stopNs = now();
    const stopped = await fetch(`${base}api/v1/sessions/${sessionId}/stop`, { method: 'POST', headers: { authorization: `Bearer ${token}` } });
    const stopStatus = stopped.status;
    await stopped.arrayBuffer();
    if (stopStatus !== 200) failures.push(`POST /api/v1/sessions/${sessionId}/stop answered ${stopStatus}`);
    if (roundInFlight) await roundInFlight;
    await sleep(kDrainMs);
    await Promise.all(clients.map(closeWatchClient));
    const cpuWatchEnd = { daemon: processCpuS(pid, clockTicks), generator: generatorCpuS(), t: now() };

    let pausedPythonCpuS = null;
    if (paused) {
      paused.child.stdin.end();  // it may exit now
      await withTimeout(paused.exitedPromise, kPausedClientExitTimeoutMs, 'the paused client').catch(() => paused.child.kill('SIGKILL'));
      pausedPythonCpuS = paused.events.cpu?.cpu_s ?? null;
    }
    await worker.terminate();
    worker = null;

    // The REST burst, after the session's stop.
    const cpuRestStart = { daemon: processCpuS(pid, clockTicks), generator: generatorCpuS(), t: now() };
    const rest = o.restClients > 0 && o.restSeconds > 0 ? await restBurst(base, token, o.restClients, o.restSeconds) : null;
    const cpuRestEnd = { daemon: processCpuS(pid, clockTicks), generator: generatorCpuS(), t: now() };
    sampleRss();
    clearInterval(rssTimer);
    rssTimer = null;

    // --- Figures ---
    const toS = (ns) => Number(ns - sessionStartNs) / kNsPerS;
    // A sample's made time in ms from the session's start.
    const sessionOffsetMs = Number(sessionStartNs - originNs) / kNsPerMs;
    const madeSessionMs = (i) => samples.madeMs[i] - sessionOffsetMs;
    const cpuFigures = (a, b, extra = 0) => {
      const wallS = Number(b.t - a.t) / kNsPerS;
      const daemonS = b.daemon - a.daemon;
      const generatorS = b.generator - a.generator + extra;
      return { wall_s: wallS, daemon_cpu_s: daemonS, daemon_pct_of_one_core: (100 * daemonS) / wallS,
        generator_cpu_s: generatorS, generator_pct_of_one_core: (100 * generatorS) / wallS };
    };
    report.cpu = {
      clock_ticks_per_s: clockTicks,
      watch_phase: cpuFigures(cpuStart, cpuWatchEnd, pausedPythonCpuS ?? 0),
      paused_client_python_cpu_s: pausedPythonCpuS,
      rest_burst: cpuFigures(cpuRestStart, cpuRestEnd),
    };

    report.latency_ms = { all: summarize(samples.latencyMs), by_class: {} };
    samples.classNames.forEach((name, k) => {
      report.latency_ms.by_class[name] = summarize(samples.latencyMs.filter((_, i) => samples.cls[i] === k));
    });

    // Frames per reading client in one window: made after the last open (and its margin),
    // up to the stop.
    const windowFromMs = Number(lastOpenNs + kCountWindowMarginNs - sessionStartNs) / kNsPerMs;
    const windowToMs = Number(stopNs - sessionStartNs) / kNsPerMs;
    const inWindow = new Array(o.clients).fill(0);
    for (let i = 0; i < samples.madeMs.length; i++) {
      const m = madeSessionMs(i);
      if (m > windowFromMs && m <= windowToMs) inWindow[samples.client[i]] += 1;
    }
    report.clients = clients.map((c) => ({ index: c.index, frames: c.total, frames_in_window: inWindow[c.index],
      catch_up_frames: c.catchUp, by_class: c.byClass, dropped_reports: c.dropped, closed_early: c.closedEarly, error: c.error }));
    const minFrames = Math.min(...inWindow);
    const maxFrames = Math.max(...inWindow);
    report.frames_per_client = { window_from_s: windowFromMs / kMsPerS, window_to_s: windowToMs / kMsPerS,
      min: minFrames, max: maxFrames, min_total: Math.min(...clients.map((c) => c.total)),
      max_total: Math.max(...clients.map((c) => c.total)) };
    if (minFrames !== maxFrames) failures.push(`the reading clients got ${minFrames} to ${maxFrames} frames in the same window: some lost frames`);
    for (const c of clients) {
      if (c.total === 0 || inWindow[c.index] === 0) failures.push(`watch client ${c.index} got no frames`);
      if (c.dropped.length) failures.push(`watch client ${c.index} got dropped reports: ${JSON.stringify(c.dropped)}`);
      if (c.closedEarly !== null) failures.push(`watch client ${c.index} was closed by the daemon (code ${c.closedEarly}${c.error ? `, ${c.error}` : ''})`);
    }

    // Exports.
    const byPath = {};
    for (const path of kExportPaths) {
      const runs = rounds.map((r) => r.results.find((x) => x.path === path));
      byPath[path] = { ms: summarize(runs.map((x) => x.ms)), last_bytes: runs.length ? runs[runs.length - 1].bytes : null,
        statuses: runs.map((x) => x.status) };
      runs.forEach((x, k) => {
        if (x.status !== 200) failures.push(`export ${path} (round ${k + 1}) answered ${x.status}${x.error ? `: ${x.error}` : ''}`);
      });
    }
    report.exports = { every_s: o.exportsEveryS, rounds: rounds.length, skipped_rounds: skippedRounds,
      round_ms: summarize(rounds.map((r) => r.ms)), rounds_at_s: rounds.map((r) => ({ at_s: r.at_s, ms: r.ms })), by_path: byPath };

    // RSS.
    const rssKb = rss.map((r) => r.kb).filter((v) => v !== null);
    report.daemon_rss_kb = { start: rssKb[0], max: Math.max(...rssKb), end: rssKb[rssKb.length - 1], samples: rssKb.length };

    // The paused client, and the others' p99 before it joined and while it was connected.
    const p99Between = (fromS, toS2) => summarize(samples.latencyMs.filter((_, i) => {
      const m = madeSessionMs(i) / kMsPerS;
      return m >= fromS && m < toS2;
    }));
    if (paused) {
      const e = paused.events;
      const joinS = e.open ? toS(BigInt(e.open.t_ns)) : null;
      const closeS = e.closed_by_daemon ? toS(BigInt(e.closed_by_daemon.t_ns)) : null;
      const duringTo = closeS ?? windowToMs / kMsPerS;
      const lengthS = joinS === null ? 0 : duringTo - joinS;
      const beforeFrom = Math.max(0, joinS - lengthS);
      const before = joinS === null ? null : p99Between(beforeFrom, joinS);
      const during = joinS === null ? null : p99Between(joinS, duringTo);
      const rssDuring = rss.filter((r) => joinS !== null && toS(r.t_ns) >= joinS && toS(r.t_ns) <= duringTo + 1)
        .map((r) => r.kb).filter((v) => v !== null);
      report.paused = {
        joined_at_s: joinS,
        closed_by_daemon_after_s: closeS === null ? null : closeS - joinS,
        buffers_filled_after_s: e.closed_by_daemon ? toS(BigInt(e.closed_by_daemon.filled_ns)) - joinS : null,
        daemon_state_seen: e.closed_by_daemon?.daemon_state ?? null,
        max_daemon_send_queue_bytes: e.closed_by_daemon?.max_daemon_tx_bytes ?? e.not_closed?.max_daemon_tx_bytes ?? null,
        max_own_receive_queue_bytes: e.closed_by_daemon?.max_own_rx_bytes ?? e.not_closed?.max_own_rx_bytes ?? null,
        receive_buffer_bytes: e.open?.rcvbuf_bytes ?? null,
        end_seen: e.end_seen ?? null,
        daemon_log_line: daemon.stallLine,
        daemon_log_line_after_s: daemon.stallSeenNs === null || joinS === null ? null : toS(daemon.stallSeenNs) - joinS,
        python_stderr: paused.stderr || null,
        others_before: before === null ? null : { from_s: beforeFrom, to_s: joinS, ...before },
        others_during: during === null ? null : { from_s: joinS, to_s: duringTo, ...during },
        others_p99_ratio_during_to_before: before?.p99 && during?.p99 ? during.p99 / before.p99 : null,
        daemon_rss_kb_during: rssDuring.length ? { first: rssDuring[0], max: Math.max(...rssDuring), last: rssDuring[rssDuring.length - 1] } : null,
      };
      if (!e.open) failures.push(`the paused client did not connect: ${paused.stderr || JSON.stringify(e)}`);
      const longEnough = o.durationS >= kPausedJoinS + kPausedCloseDeadlineS;
      if (longEnough && (!e.closed_by_daemon || report.paused.closed_by_daemon_after_s > kPausedCloseDeadlineS)) {
        failures.push(`the paused client was not closed by the daemon within ${kPausedCloseDeadlineS} s`);
      }
      if (e.end_seen && e.end_seen.how === 'timeout') failures.push('the paused client saw no end of the connection after the daemon had closed it');
    } else {
      report.paused = null;
    }

    if (rest) {
      report.rest = rest;
      if (rest.non_200 > 0) failures.push(`the REST burst got ${rest.non_200} answers other than 200: ${JSON.stringify(rest.statuses)}`);
    }
    report.session = { id: sessionId, stop_status: stopStatus, stopped_at_s: toS(stopNs) };
  } catch (e) {
    failures.push(`could not run: ${e.message}`);
    report.aborted = true;
  } finally {
    if (rssTimer) clearInterval(rssTimer);
    if (worker) await worker.terminate();
    for (const c of clients) c.ws?.terminate();
    if (paused && paused.exited === null) paused.child.kill('SIGKILL');
    if (!daemon.exited) {
      daemon.child.kill('SIGTERM');
      await withTimeout(daemon.exitedPromise, kDaemonExitTimeoutMs, 'physiod SIGTERM').catch(() => daemon.child.kill('SIGKILL'));
    }
    rmSync(dir, { recursive: true, force: true });
  }
  report.daemon = { binary: o.physiod, exit: daemon.exited, log_warnings_errors: daemon.log.split('\n').filter((l) => /^<[0-4]>/.test(l)) };
  if (daemon.exited && !daemon.exited.error && daemon.exited.signal !== 'SIGTERM' && daemon.exited.code !== 0) failures.push(`physiod ended with ${JSON.stringify(daemon.exited)}`);
  report.machine.loadavg_end = loadavg();
  report.failures = failures;
  printReport(report);
  if (failures.length) console.log(`physiod's log (tail):\n${daemon.log.slice(-kLogTailChars)}`);
  if (o.json) writeFileSync(o.json, `${JSON.stringify(report, null, 2)}\n`);
  if (report.aborted) return 2;
  return failures.length ? 1 : 0;
}

function printReport(r) {
  const o = r.options;
  const out = [];
  out.push(`watch load: ${o.clients} clients, ${o.durationS} s of session at real speed, paused client ${o.paused ? 'yes' : 'no'}, ` +
    `exports every ${o.exportsEveryS} s; ${r.machine.cores} cores, load average ${r.machine.loadavg_start.map((v) => v.toFixed(2)).join(' ')} at the start`);
  if (r.latency_ms) {
    out.push(`latency made_ns -> client, all frames: ${fmtStats(r.latency_ms.all)} (goal p99 < 50 ms)`);
    for (const [name, s] of Object.entries(r.latency_ms.by_class)) out.push(`  ${name.padEnd(8)} ${fmtStats(s)}`);
  }
  if (r.frames_per_client) {
    const f = r.frames_per_client;
    const dropped = r.clients.reduce((n, c) => n + c.dropped_reports.length, 0);
    out.push(`frames per client made in ${fixed(f.window_from_s)} .. ${fixed(f.window_to_s)} s: min ${f.min}, max ${f.max}; ` +
      `all received: ${f.min_total} .. ${f.max_total}; dropped reports: ${dropped}`);
  }
  if (r.paused) {
    const p = r.paused;
    out.push(`paused client (SO_RCVBUF ${kPausedReceiveBufferBytes}, kernel ${p.receive_buffer_bytes} bytes): joined at ${fixed(p.joined_at_s)} s, ` +
      `buffers full after ${fixed(p.buffers_filled_after_s)} s (daemon send queue ${p.max_daemon_send_queue_bytes} B, own receive queue ${p.max_own_receive_queue_bytes} B), ` +
      `closed by the daemon after ${fixed(p.closed_by_daemon_after_s)} s (its side ${p.daemon_state_seen}; end read: ${p.end_seen ? `${p.end_seen.how} after ${p.end_seen.drained_bytes} B` : 'n/a'})`);
    out.push(`  daemon log ${p.daemon_log_line_after_s === null ? '(not seen)' : `after ${fixed(p.daemon_log_line_after_s)} s`}: ${p.daemon_log_line ?? 'none'}`);
    if (p.others_before && p.others_during) {
      out.push(`  others before it joined (${fixed(p.others_before.from_s)} .. ${fixed(p.others_before.to_s)} s): ${fmtStats(p.others_before)}`);
      out.push(`  others while it was connected (${fixed(p.others_during.from_s)} .. ${fixed(p.others_during.to_s)} s): ${fmtStats(p.others_during)}`);
      out.push(`  p99 ratio while connected / before: ${fixed(p.others_p99_ratio_during_to_before, 2)} (goal <= 1.5)`);
    }
    if (p.daemon_rss_kb_during) out.push(`  daemon VmRSS while it was connected: ${p.daemon_rss_kb_during.first} kB first, ${p.daemon_rss_kb_during.max} kB max, ${p.daemon_rss_kb_during.last} kB last`);
  }
  if (r.daemon_rss_kb) out.push(`daemon VmRSS: start ${r.daemon_rss_kb.start} kB, max ${r.daemon_rss_kb.max} kB, end ${r.daemon_rss_kb.end} kB (${r.daemon_rss_kb.samples} samples)`);
  if (r.cpu) {
    const w = r.cpu.watch_phase;
    out.push(`CPU, watch phase (${fixed(w.wall_s)} s): daemon ${fixed(w.daemon_cpu_s, 2)} s (${fixed(w.daemon_pct_of_one_core)} % of one core), ` +
      `generator ${fixed(w.generator_cpu_s, 2)} s (${fixed(w.generator_pct_of_one_core)} %${r.cpu.paused_client_python_cpu_s === null ? '' : `, with the paused client's ${fixed(r.cpu.paused_client_python_cpu_s, 2)} s`})`);
    const b = r.cpu.rest_burst;
    out.push(`CPU, REST burst (${fixed(b.wall_s)} s): daemon ${fixed(b.daemon_cpu_s, 2)} s (${fixed(b.daemon_pct_of_one_core)} %), generator ${fixed(b.generator_cpu_s, 2)} s (${fixed(b.generator_pct_of_one_core)} %)`);
  }
  if (r.exports) {
    const e = r.exports;
    out.push(`exports: ${e.rounds} rounds (${e.skipped_rounds} skipped: the last still running), round ${fixed(e.round_ms.p50)} ms p50, ${fixed(e.round_ms.max)} ms max`);
    for (const [path, x] of Object.entries(e.by_path)) out.push(`  ${path.padEnd(18)} p50 ${fixed(x.ms.p50)} ms, max ${fixed(x.ms.max)} ms, last ${x.last_bytes} bytes`);
  }
  if (r.rest) {
    out.push(`REST burst GET /api/v1/sessions: ${r.rest.clients} clients for ${r.rest.seconds} s: ${r.rest.requests} requests, ` +
      `${fixed(r.rest.requests_per_s)} requests/s, p50 ${fixed(r.rest.latency_ms.p50, 2)} ms, p99 ${fixed(r.rest.latency_ms.p99, 2)} ms, max ${fixed(r.rest.latency_ms.max, 2)} ms, not 200: ${r.rest.non_200}`);
  }
  out.push(r.failures.length ? `FAILED:\n  ${r.failures.join('\n  ')}` : 'functional checks: all held');
  console.log(out.join('\n'));
}

if (isMainThread) {
  main().then((code) => process.exit(code), (e) => { console.error(e); process.exit(2); });
} else {
  exportWorker();
}
