// Placeholder dashboard: shows the daemon's health JSON.
fetch('/api/v1/health')
  .then((r) => r.json())
  .then((h) => { document.getElementById('health').textContent = JSON.stringify(h, null, 2); })
  .catch((e) => { document.getElementById('health').textContent = 'cannot reach physiod: ' + e; });
