// iDog's live view: the state over a WebSocket (/ws), the controls, the tuning. Everything the
// server sends is put on the page as text, never as markup.
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  let ws = null;
  let nextId = 1;
  let lastState = null;
  let pictureUrl = null;
  let retry = 500;
  const pending = new Map();  // id -> what was asked, for the reply line.

  const fmt = (v, digits, unit) => (typeof v === 'number' ? v.toFixed(digits) + unit : '–');

  function say(where, text) {
    // Live regions announce a change of their text: clear, then set.
    const el = $(where);
    el.textContent = '';
    window.setTimeout(() => { el.textContent = text; }, 50);
  }

  function send(message) {
    if (!ws || ws.readyState !== WebSocket.OPEN) {
      $('reply').textContent = 'Not connected to iDog: nothing was sent.';
      return null;
    }
    const id = nextId++;
    message.id = id;
    ws.send(JSON.stringify(message));
    return id;
  }

  function command(name) {
    const id = send({ type: 'command', command: name });
    if (id !== null) pending.set(id, name.charAt(0).toUpperCase() + name.slice(1));
  }

  function addItem(list, text, most) {
    const li = document.createElement('li');
    li.textContent = text;
    const el = $(list);
    el.appendChild(li);
    while (el.children.length > most) el.removeChild(el.firstChild);
    el.scrollTop = el.scrollHeight;
  }

  function showState(s) {
    const state = s.state || 'unknown';
    $('state').textContent = state;
    $('reason').textContent = s.reason ? '(' + s.reason + ')' : '';
    $('speed').textContent = fmt(s.speed_mps, 2, ' m/s');
    $('set-speed').textContent = fmt(s.set_speed_mps, 2, ' m/s');
    if (s.base) {
      const b = s.base;
      $('battery').textContent = typeof b.battery_percent === 'number' ? b.battery_percent + ' %' : 'unknown';
      const hazards = [b.bump && 'bumper pressed', b.cliff && 'cliff', b.wheel_drop && 'wheel lifted']
        .filter(Boolean);
      $('base').textContent = (b.ready ? 'ready' : 'not ready') + (b.simulated ? ' (simulated)' : '') +
        (hazards.length ? '; ' + hazards.join(', ') : '') +
        '; at ' + b.x_m.toFixed(2) + ', ' + b.y_m.toFixed(2) + ' m, heading ' + b.yaw_deg.toFixed(0) + '°';
    }
    if (s.vision) {
      const v = s.vision;
      $('vision').textContent = (v.found ? 'vanishing point found' : 'no vanishing point' +
        (v.why ? ': ' + v.why : '')) + (typeof v.deviation === 'number' ? '; deviation ' + v.deviation : '') +
        '; ' + v.ms.toFixed(1) + ' ms a frame';
    }
    if (s.handle) {
      $('handle').textContent = s.handle.connected ? 'connected' + (s.handle.device ? ' (' + s.handle.device + ')' : '')
        : 'not connected';
    }
    const tbody = $('streams');
    tbody.textContent = '';
    for (const st of s.streams || []) {
      const tr = document.createElement('tr');
      const cells = [st.name, st.stale ? 'STALE' : 'fresh',
        typeof st.age_s === 'number' ? st.age_s.toFixed(2) + ' s ago' : 'never',
        String(st.returns), String(st.messages)];
      cells.forEach((c, i) => {
        const td = document.createElement(i === 0 ? 'th' : 'td');
        if (i === 0) td.scope = 'row';
        td.textContent = c;
        tr.appendChild(td);
      });
      tbody.appendChild(tr);
    }
    const link = s.link || {};
    const names = Object.keys(link);
    $('link').textContent = names.length ? 'Bus link: ' + names.map((k) => k + ' ' + link[k]).join(', ')
      : 'Bus link: one process (nothing to drop or forge).';
    if (s.view) {
      const r = s.view.refused || {};
      const refused = Object.keys(r).filter((k) => r[k] > 0 && k !== 'connections' && k !== 'requests')
        .map((k) => k.replace(/_/g, ' ') + ' ' + r[k]);
      $('view-counts').textContent = 'Viewers: ' + s.view.viewers + '. Refused by the view: ' +
        (refused.length ? refused.join(', ') : 'nothing') + '.';
    }
    if (lastState !== null && lastState !== state) {
      const text = 'State: ' + state + (s.reason ? ', ' + s.reason : '');
      const stopped = (state === 'paused' || state === 'fault' || state === 'idle') &&
        (lastState === 'guiding' || lastState === 'avoiding');
      say(stopped ? 'assertive' : 'polite', stopped ? 'Stopped. ' + text : text);
    }
    lastState = state;
  }

  function showScan(scan) {
    const c = $('scan');
    const g = c.getContext('2d');
    const W = c.width, H = c.height;
    const scale = H / 4.4;  // 4 m ahead, 2.2 m each side.
    const ox = W / 2, oy = H - 0.3 * scale;
    const X = (p) => ox - p[1] * scale, Y = (p) => oy - p[0] * scale;
    g.fillStyle = '#fff';
    g.fillRect(0, 0, W, H);
    g.strokeStyle = '#bbb';
    g.lineWidth = 1;
    for (let m = 1; m <= 4; ++m) {
      g.beginPath();
      g.arc(ox, oy, m * scale, Math.PI, 2 * Math.PI);
      g.stroke();
    }
    const e = scan.envelope || { length_m: 0, half_width_m: 0 };
    g.strokeStyle = '#000';
    g.lineWidth = 3;
    g.setLineDash([8, 4]);
    g.strokeRect(ox - e.half_width_m * scale, oy - e.length_m * scale, 2 * e.half_width_m * scale,
      e.length_m * scale);
    g.setLineDash([]);
    for (const p of scan.points || []) {
      const x = X(p), y = Y(p);
      if (p[2]) {
        g.strokeStyle = '#b00000';
        g.lineWidth = 2;
        g.beginPath();
        g.moveTo(x - 4, y - 4); g.lineTo(x + 4, y + 4);
        g.moveTo(x + 4, y - 4); g.lineTo(x - 4, y + 4);
        g.stroke();
      } else {
        g.fillStyle = '#003a8c';
        g.fillRect(x - 1.5, y - 1.5, 3, 3);
      }
    }
    g.fillStyle = '#000';
    g.beginPath();
    g.moveTo(ox, oy - 12); g.lineTo(ox - 9, oy + 8); g.lineTo(ox + 9, oy + 8);
    g.closePath();
    g.fill();
    const n = (scan.points || []).length;
    const summary = n + ' laser returns; ' + scan.inside + ' inside the envelope (' +
      e.length_m.toFixed(2) + ' m ahead, ' + (2 * e.half_width_m).toFixed(2) + ' m wide)' +
      (typeof scan.nearest_ahead_m === 'number' ? '; nearest ahead ' + scan.nearest_ahead_m.toFixed(2) + ' m' : '') + '.';
    $('scan-summary').textContent = summary;
    c.setAttribute('aria-label', 'The laser scan from above: ' + summary);
  }

  function showTunables(list) {
    const form = $('tuning');
    form.textContent = '';
    for (const t of list) {
      const row = document.createElement('div');
      row.className = 'tune';
      const id = 'tune-' + t.name.replace(/\W/g, '-');
      const label = document.createElement('label');
      label.htmlFor = id;
      label.textContent = t.name + ': ' + t.what + ' (' + t.min + ' to ' + t.max + ')';
      const input = document.createElement('input');
      input.type = 'number';
      input.id = id;
      input.min = String(t.min);
      input.max = String(t.max);
      input.step = t.integer ? '1' : 'any';
      input.value = String(t.value);
      const button = document.createElement('button');
      button.type = 'button';
      button.textContent = 'Apply';
      button.setAttribute('aria-label', 'Apply ' + t.name);
      button.addEventListener('click', () => {
        const value = Number(input.value);
        const rid = send({ type: 'tune', name: t.name, value });
        if (rid !== null) pending.set(rid, t.name + ' = ' + value);
        tuneLines.set(t.name, { section: t.section, key: t.key, value, rid });
      });
      row.append(label, input, button);
      form.appendChild(row);
    }
  }

  const tuneLines = new Map();
  function showConfigLines() {
    const bySection = new Map();
    for (const [, t] of tuneLines) {
      if (!t.applied) continue;
      if (!bySection.has(t.section)) bySection.set(t.section, []);
      bySection.get(t.section).push(t.key + ' = ' + t.value);
    }
    let text = '';
    for (const [section, lines] of bySection) text += '[' + section + ']\n' + lines.join('\n') + '\n';
    $('config-lines').textContent = text || 'Nothing changed yet.';
  }

  function onReply(r) {
    // Only what the person asked for is answered on the page (not the camera switch).
    if (!pending.has(r.id)) return;
    const what = pending.get(r.id);
    pending.delete(r.id);
    for (const [, t] of tuneLines) if (t.rid === r.id && r.ok) t.applied = true;
    showConfigLines();
    const text = r.ok ? what + ': done.' : what + ': refused: ' + r.error + '.';
    $('reply').textContent = text;
    if (what === 'Stop' && r.ok) say('assertive', 'Stop sent.');
  }

  function onMessage(ev) {
    if (typeof ev.data !== 'string') {
      const img = $('camera');
      const url = URL.createObjectURL(new Blob([ev.data], { type: 'image/jpeg' }));
      img.onload = () => { if (pictureUrl) URL.revokeObjectURL(pictureUrl); pictureUrl = url; };
      img.src = url;
      img.alt = 'The camera\'s picture with the vanishing point and the lines drawn on it.';
      return;
    }
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { return; }
    switch (m.type) {
      case 'hello':
        $('speech').textContent = '';
        $('changes').textContent = '';
        $('log').textContent = '';
        for (const s of m.speech || []) addItem('speech', s.t_s.toFixed(1) + ' s: ' + s.text, 40);
        for (const c of m.changes || []) addItem('changes', c.t_s.toFixed(1) + ' s: ' + c.from + ' → ' + c.to + ' (' + c.reason + ')', 20);
        for (const l of m.log || []) addItem('log', l.t_s.toFixed(1) + ' s ' + l.module + ': ' + l.text, 40);
        showTunables(m.tunables || []);
        if (m.pictures_available === false) {
          $('pictures').disabled = true;
          $('camera-note').textContent = 'The camera is not shown here: iDog runs as separate ' +
            'processes, and pictures do not travel over its bus.';
        }
        showConfigLines();
        if (m.scan) showScan(m.scan);
        showState(m);
        if ($('pictures').checked) send({ type: 'pictures', on: true });
        break;
      case 'state': showState(m); break;
      case 'scan': showScan(m); break;
      case 'speech': addItem('speech', m.t_s.toFixed(1) + ' s: ' + m.text, 40); break;
      case 'change': addItem('changes', m.t_s.toFixed(1) + ' s: ' + m.from + ' → ' + m.to + ' (' + m.reason + ')', 20); break;
      case 'log': addItem('log', m.t_s.toFixed(1) + ' s ' + m.module + ': ' + m.text, 40); break;
      case 'reply': onReply(m); break;
      default: break;
    }
  }

  function connect() {
    ws = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws');
    ws.binaryType = 'arraybuffer';
    ws.onopen = () => {
      retry = 500;
      $('connection').textContent = 'Connected to iDog.';
      const token = $('token').value.trim().toLowerCase();
      if (token) send({ type: 'auth', token });
    };
    ws.onmessage = onMessage;
    ws.onclose = (ev) => {
      $('connection').textContent = 'Not connected to iDog' + (ev.reason ? ' (' + ev.reason + ')' : '') +
        '; trying again.';
      window.setTimeout(connect, retry);
      retry = Math.min(retry * 2, 5000);
    };
  }

  document.addEventListener('DOMContentLoaded', () => {
    $('stop').addEventListener('click', () => command('stop'));
    for (const b of document.querySelectorAll('button[data-command]')) {
      b.addEventListener('click', () => command(b.dataset.command));
    }
    $('auth-form').addEventListener('submit', (ev) => {
      ev.preventDefault();
      const token = $('token').value.trim().toLowerCase();
      const id = send({ type: 'auth', token });
      if (id !== null) pending.set(id, 'Unlock');
    });
    $('pictures').addEventListener('change', (ev) => {
      const on = ev.target.checked;
      $('camera').hidden = !on;
      send({ type: 'pictures', on });
    });
    connect();
  });
})();
