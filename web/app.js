// The stair-session dashboard: a client of physiod's WebSocket watch (GET /api/v1/watch,
// one JSON object per frame with a "class": version, status, imu, phase, breath). It
// keeps what the frames say and draws it; it holds no logic of its own beyond that.
// A lost connection is retried with backoff (0.5 s doubling to 5 s) and shown.
// The API token comes in the page's URL (/?token=..., which `physio token` prints and its
// QR code holds): it is kept for the tab in sessionStorage, taken out of the address bar
// (not left in screenshots and shared links), and sent as ?token= on the watch (a
// browser cannot set a header on a WebSocket) and as "Authorization: Bearer" on REST
// calls (RFC 6750 section 2.1; apiFetch).
'use strict';

const kBreathWindowS = 600;  // the VO2 / HR trace: last 10 min of breaths
const kImuWindowS = 20;      // the |a| trace: last 20 s of imu frames (10 Hz)

const state = {
  phase: null,       // {phase, since_s}
  lastImuT: null,    // session time of the newest imu frame (the daemon's clock)
  breaths: [],       // {t_s, vo2, hr}
  imu: [],           // {t_s, a}
};

const $ = (id) => document.getElementById(id);

const kTokenKey = 'physiod.token';

// The token of this page's URL, kept; else the one kept for this tab; null without either.
function takeToken() {
  const url = new URL(location.href);
  const fromUrl = url.searchParams.get('token');
  if (fromUrl) {
    sessionStorage.setItem(kTokenKey, fromUrl);
    url.searchParams.delete('token');
    history.replaceState(null, '', url.pathname + url.search + url.hash);
  }
  return sessionStorage.getItem(kTokenKey);
}

const token = takeToken();

// A REST call of the API with the token (none: the daemon answers 401 where it needs one).
function apiFetch(path, init = {}) {
  const headers = new Headers(init.headers || {});
  if (token) headers.set('Authorization', `Bearer ${token}`);
  return fetch(path, { ...init, headers });
}

// The watch's URL; the token as a query parameter, which physiod never logs.
function watchUrl() {
  const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
  const query = token ? `?token=${encodeURIComponent(token)}` : '';
  return `${scheme}://${location.host}/api/v1/watch${query}`;
}

function fixed(v, digits) {
  return typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '\u2013';
}

function clock(s) {
  const m = Math.floor(s / 60);
  const r = Math.floor(s % 60);
  return `${m}:${String(r).padStart(2, '0')}`;
}

function setLink(text, linkState) {
  const el = $('link');
  el.textContent = text;
  el.dataset.state = linkState;
}

function onStatus(f) {
  const el = $(`dev-${f.device}`);
  if (!el) return;
  el.dataset.state = f.state;
  el.querySelector('.state').textContent = f.state;
  el.querySelector('.message').textContent = f.message || '';
}

function onPhase(f) {
  state.phase = { phase: f.phase, since_s: f.since_s };
  $('phase-tile').dataset.phase = f.phase;
  $('phase').textContent = f.phase;
}

function onImu(f) {
  const [x, y, z] = f.accel_mps2;
  state.imu.push({ t_s: f.t_s, a: Math.hypot(x, y, z) });
  state.lastImuT = f.t_s;
  while (state.imu.length && state.imu[0].t_s < f.t_s - kImuWindowS) state.imu.shift();
  // Until the detector reports a change, the phase is the one it starts in.
  if (!state.phase) onPhase({ phase: 'rest', since_s: 0 });
  $('phase-since').textContent = `for ${clock(Math.max(0, f.t_s - state.phase.since_s))}`;
}

function onBreath(f) {
  $('hr').textContent = fixed(f.hr_bpm, 0);
  $('vo2').textContent = fixed(f.vo2_ml_min, 0);
  $('vco2').textContent = fixed(f.vco2_ml_min, 0);
  $('rer').textContent = fixed(f.rer ?? f.vco2_ml_min / f.vo2_ml_min, 2);
  state.breaths.push({ t_s: f.t_s, vo2: f.vo2_ml_min, hr: f.hr_bpm });
  while (state.breaths.length && state.breaths[0].t_s < f.t_s - kBreathWindowS) state.breaths.shift();
}

const handlers = {
  version: (f) => { $('version').textContent = `physiod ${f.release}, watch protocol ${f.proto_major}.${f.proto_minor}`; },
  status: onStatus,
  phase: onPhase,
  imu: onImu,
  breath: onBreath,
};

// One line per series on a canvas: points {t, v}, time axis [t1 - span, t1].
function drawSeries(ctx, points, t1, span, lo, hi, colour) {
  const { width, height } = ctx.canvas;
  ctx.strokeStyle = colour;
  ctx.lineWidth = 2;
  ctx.beginPath();
  points.forEach((p, i) => {
    const x = ((p.t - (t1 - span)) / span) * width;
    const y = height - ((p.v - lo) / (hi - lo)) * height;
    if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
  });
  ctx.stroke();
}

function range(values, pad) {
  const lo = Math.min(...values);
  const hi = Math.max(...values);
  return hi - lo < 1e-9 ? [lo - pad, hi + pad] : [lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)];
}

function draw() {
  const b = $('breath-trace').getContext('2d');
  b.clearRect(0, 0, b.canvas.width, b.canvas.height);
  if (state.breaths.length > 1) {
    const t1 = state.breaths[state.breaths.length - 1].t_s;
    const vo2 = state.breaths.filter((p) => Number.isFinite(p.vo2)).map((p) => ({ t: p.t_s, v: p.vo2 }));
    const hr = state.breaths.filter((p) => Number.isFinite(p.hr)).map((p) => ({ t: p.t_s, v: p.hr }));
    if (vo2.length > 1) drawSeries(b, vo2, t1, kBreathWindowS, ...range(vo2.map((p) => p.v), 50), '#4fc3f7');
    if (hr.length > 1) drawSeries(b, hr, t1, kBreathWindowS, ...range(hr.map((p) => p.v), 5), '#ef5350');
  }
  const m = $('imu-trace').getContext('2d');
  m.clearRect(0, 0, m.canvas.width, m.canvas.height);
  if (state.imu.length > 1) {
    const pts = state.imu.map((p) => ({ t: p.t_s, v: p.a }));
    drawSeries(m, pts, state.lastImuT, kImuWindowS, 0, 40, '#aed581');
  }
  requestAnimationFrame(draw);
}

let backoffMs = 500;

function connect() {
  const ws = new WebSocket(watchUrl());
  ws.onopen = () => { backoffMs = 500; setLink('live', 'live'); };
  ws.onmessage = (event) => {
    let frame;
    try { frame = JSON.parse(event.data); } catch { return; }
    const handle = handlers[frame.class];
    if (handle) handle(frame);
  };
  ws.onclose = () => {
    setLink(`reconnecting in ${(backoffMs / 1000).toFixed(1)} s`, 'down');
    explainRefusal();
    setTimeout(connect, backoffMs);
    backoffMs = Math.min(2 * backoffMs, 5000);
  };
}

// A browser does not say why a WebSocket handshake failed; health answers by the same rule
// as the watch (api/access.h), so a 401 there means the token is missing or wrong.
function explainRefusal() {
  apiFetch('/api/v1/health', { method: 'HEAD' })
    .then((r) => {
      if (r.status === 401) setLink('token refused: open the address `physio token` prints', 'down');
    })
    .catch(() => {});  // the daemon is away: "reconnecting" says it
}

connect();
requestAnimationFrame(draw);
