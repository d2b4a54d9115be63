// posmoor operator console: hand-written canvas drawing (no library, nothing fetched).
"use strict";
(function () {
  const $ = (id) => document.getElementById(id);
  const token = new URLSearchParams(location.search).get("token");
  const wsUrl = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws" +
    (token ? "?token=" + encodeURIComponent(token) : "");
  let info = null, state = null, ws = null, lastLists = "", weatherFilled = false;
  const trail = [], hist = [];
  const MODES = ["passive", "damping", "positioning", "reliability", "dp-assist"];

  function send(obj) {
    if (ws && ws.readyState === 1) ws.send(JSON.stringify(obj));
  }

  function button(parent, id, text, cmd) {
    const b = document.createElement("button");
    b.id = id; b.textContent = text; b.onclick = () => send(cmd);
    parent.appendChild(b);
  }

  function setup() {
    $("scenario").textContent = info.scenario;
    const lim = info.limits;
    $("modes").innerHTML = "";
    lim.modes.forEach((m) => button($("modes"), "mode-" + m, m, { type: "mode", mode: m }));
    if (!lim.modes.length) $("modes").textContent = "no operator modes in this scenario";
    $("faults").innerHTML = "";
    for (let i = 1; i <= lim.n_lines; i++)
      button($("faults"), "break-line-" + i, "break line " + i, { type: "break_line", line: i });
    for (let i = 1; i <= (lim.n_thrusters || 0); i++)
      button($("faults"), "fail-thruster-" + i, "fail thruster " + i, { type: "fail_thruster", thruster: i });
    if (lim.position_reference) {
      const d = document.createElement("div"); d.textContent = "position reference: ";
      button(d, "posref-freeze", "freeze", { type: "position_reference", action: "freeze" });
      button(d, "posref-drift", "drift 5 cm/s north", { type: "position_reference", action: "drift", north_rate: 0.05, east_rate: 0 });
      button(d, "posref-normal", "normal", { type: "position_reference", action: "normal" });
      $("faults").appendChild(d);
    }
    $("sp-n").value = lim.origin[0]; $("sp-e").value = lim.origin[1];
    $("supervisor-row").hidden = !lim.supervisor;
    const wf = lim.weather || [];
    $("weather-row").hidden = !wf.length;
    [["w-hs", "hs"], ["w-tp", "tp"], ["w-wind", "wind_speed"], ["w-cur", "current_speed"]].forEach(([id, k]) => {
      $(id).disabled = !wf.includes(k); $(id).title = wf.includes(k) ? "" : lim.weather_refused;
    });
    (info.history || []).forEach(addHist);
  }

  function addHist(h) {
    hist.push(h); if (hist.length > 1200) hist.shift();
    trail.push([h.x, h.y]); if (trail.length > 2000) trail.shift();
  }

  function colour(r) { return r > info.tension_alarm ? "#f33" : r > 0.3 ? "#fa3" : "#4c4"; }

  function drawPlan() {
    const c = $("plan"), g = c.getContext("2d"), W = c.width, H = c.height;
    g.clearRect(0, 0, W, H);
    const eta = state.eta, sp = state.setpoint;
    let R = 1.2 * info.watch_circles[1];
    info.anchors.forEach((a) => { R = Math.max(R, Math.hypot(a[0], a[1]) * 1.05); });
    // two scales: anchors far, rig near -> plot the rig region enlarged in an inset circle
    const s = (W / 2) / R;
    const P = (n, e) => [W / 2 + e * s, H / 2 - n * s];
    const psi = eta[5] || 0, cp = Math.cos(psi), spsi = Math.sin(psi);
    const body = (x, y) => [eta[0] + cp * x - spsi * y, eta[1] + spsi * x + cp * y];
    // lines (anchor to fairlead), coloured by utilisation
    info.anchors.forEach((a, i) => {
      const f = body(info.fairleads[i][0], info.fairleads[i][1]);
      const r = (state.line_tension[i] || 0) / info.mbl[i];
      const broken = state.line_active.length && state.line_active[i] < 0.5;
      g.strokeStyle = broken ? "#666" : colour(r); g.setLineDash(broken ? [4, 4] : []);
      g.lineWidth = 2; g.beginPath(); g.moveTo(...P(a[0], a[1])); g.lineTo(...P(f[0], f[1])); g.stroke();
      g.setLineDash([]); g.fillStyle = "#ccc"; const q = P(a[0], a[1]);
      g.fillRect(q[0] - 3, q[1] - 3, 6, 6); g.fillText(String(i + 1), q[0] + 5, q[1] - 5);
    });
    // enlarged inset about the setpoint: watch circles, trail, rig, thrust
    const r2 = info.watch_circles[1] * 1.6, s2 = (W * 0.22) / r2, cx = W / 2, cy = H / 2;
    const Q = (n, e) => [cx + (e - sp[1]) * s2, cy - (n - sp[0]) * s2];
    g.fillStyle = "rgba(10,15,20,0.85)"; g.beginPath(); g.arc(cx, cy, W * 0.22, 0, 7); g.fill();
    [[info.watch_circles[0], "#cc3"], [info.watch_circles[1], "#e33"]].forEach(([rr, col]) => {
      g.strokeStyle = col; g.lineWidth = 1; g.beginPath(); g.arc(cx, cy, rr * s2, 0, 7); g.stroke();
    });
    g.strokeStyle = "#68a"; g.beginPath();
    trail.forEach((p, k) => { const q = Q(p[0], p[1]); k ? g.lineTo(...q) : g.moveTo(...q); }); g.stroke();
    g.strokeStyle = "#fff"; g.beginPath(); g.moveTo(cx - 6, cy); g.lineTo(cx + 6, cy);
    g.moveTo(cx, cy - 6); g.lineTo(cx, cy + 6); g.stroke();
    // rig outline (square hull, 40 m) and heading arrow, drawn at the inset's scale
    const hull = [[40, 40], [40, -40], [-40, -40], [-40, 40]].map(([x, y]) => {
      const p = body(x * 0.1 * info.watch_circles[1] / 10, y * 0.1 * info.watch_circles[1] / 10);
      return Q(p[0], p[1]);
    });
    g.strokeStyle = "#9cf"; g.lineWidth = 2; g.beginPath(); hull.forEach((q, k) => (k ? g.lineTo(...q) : g.moveTo(...q)));
    g.closePath(); g.stroke();
    const hd = body(0.8 * info.watch_circles[1], 0), c0 = Q(eta[0], eta[1]), h1 = Q(hd[0], hd[1]);
    g.beginPath(); g.moveTo(...c0); g.lineTo(...h1); g.stroke();
    // thrust vectors: each thruster's force (azimuth from body x) at its body position
    const tmax = Math.max(1, ...state.thrust.map((v) => Math.abs(v || 0)));
    info.thrusters.forEach((tp, i) => {
      if (i >= state.thrust.length) return;
      const T = state.thrust[i] || 0, al = state.azimuth[i] || 0;
      const p = body(tp[0] * 0.1 * info.watch_circles[1] / 10, tp[1] * 0.1 * info.watch_circles[1] / 10);
      const L = 0.4 * info.watch_circles[1] * T / tmax;
      const e = body(0, 0), dx = Math.cos(psi + al) * L, dy = Math.sin(psi + al) * L;
      const a0 = Q(p[0], p[1]), a1 = Q(p[0] + dx, p[1] + dy);
      g.strokeStyle = "#f8f"; g.lineWidth = 1.5; g.beginPath(); g.moveTo(...a0); g.lineTo(...a1); g.stroke();
      void e;
    });
    g.fillStyle = "#aab";
    g.fillText("offset " + state.offset.toFixed(1) + " m  heading " + (psi * 180 / Math.PI).toFixed(1) + " deg", 8, 14);
    c.dataset.frames = String(Number(c.dataset.frames) + 1);
  }

  function chart(id, series, colours, lo, hi, refs) {
    const c = $(id), g = c.getContext("2d"), W = c.width, H = c.height;
    g.clearRect(0, 0, W, H);
    if (hist.length < 2) return;
    const t0 = hist[0].t, t1 = hist[hist.length - 1].t || 1;
    let mx = hi;
    if (mx === null) { mx = 1e-9; series.forEach((f) => hist.forEach((h) => { const v = f(h); if (v > mx) mx = v; })); mx *= 1.1; }
    const X = (t) => ((t - t0) / Math.max(t1 - t0, 1e-9)) * (W - 40) + 35, Y = (v) => H - 4 - ((v - lo) / (mx - lo)) * (H - 8);
    (refs || []).forEach(([v, col]) => { g.strokeStyle = col; g.beginPath(); g.moveTo(35, Y(v)); g.lineTo(W, Y(v)); g.stroke(); });
    series.forEach((f, k) => {
      g.strokeStyle = colours[k % colours.length]; g.lineWidth = 1; g.beginPath();
      hist.forEach((h, j) => { const v = f(h); const p = [X(h.t), Y(v === null ? 0 : v)]; j ? g.lineTo(...p) : g.moveTo(...p); });
      g.stroke();
    });
    g.fillStyle = "#99a"; g.fillText(mx.toPrecision(3), 2, 10); g.fillText(String(lo), 2, H - 4);
    c.dataset.frames = String(Number(c.dataset.frames || 0) + 1);
  }

  function drawCharts() {
    const wc = info.watch_circles;
    chart("c-offset", [(h) => h.offset], ["#6af"], 0, null, [[wc[0], "#cc3"], [wc[1], "#e33"]]);
    const n = info.mbl.length, cols = ["#4c4", "#6af", "#fa3", "#f6f", "#ff6", "#6ff", "#f66", "#aaa"];
    chart("c-tension", [...Array(n).keys()].map((i) => (h) => h.tension[i]), cols, 0, 1.0, [[info.tension_alarm, "#e33"]]);
    chart("c-thrust", [(h) => h.thrust / 1e3], ["#f8f"], 0, null);
    chart("c-power", [(h) => h.power / 1e3], ["#fc6"], 0, null);
    chart("c-mode", [(h) => MODES.indexOf(h.mode)], ["#9cf"], 0, 4.5);
    chart("c-weather", [(h) => h.hs, (h) => h.wind], ["#6af", "#aaa"], 0, null);
  }

  function render() {
    $("time").textContent = state.t.toFixed(1);
    $("mode").textContent = state.mode;
    $("speed").textContent = state.paused ? "paused" : state.speed > 0 ? state.speed + "x" : "full";
    $("pause").textContent = state.paused ? "resume" : "pause";
    if (state.supervisor !== null && state.supervisor !== undefined) {
      // the supervisor chooses the mode while it is on: the mode selector is greyed
      $("supervisor-state").textContent = state.supervisor ? "on" : "off";
      $("supervisor-go").textContent = state.supervisor ? "switch off" : "switch on";
      info.limits.modes.forEach((m) => { $("mode-" + m).disabled = state.supervisor; });
    }
    const w = state.weather || {};
    if (!weatherFilled && w.hs !== undefined) {  // the present weather, once: then the operator's
      weatherFilled = true;
      [["w-hs", "hs"], ["w-tp", "tp"], ["w-wind", "wind_speed"], ["w-cur", "current_speed"]].forEach(([id, k]) => {
        if (w[k] !== undefined) $(id).value = String(Math.round(w[k] * 100) / 100);
      });
    }
    if (state.behind) $("status").textContent = state.behind;
    const key = JSON.stringify([state.alarms, state.events]);
    if (key !== lastLists) { lastLists = key; renderLists(); }
    drawPlan(); drawCharts();
  }

  // the lists are rebuilt only when they change (a button must survive a click)
  function renderLists() {
    const al = $("alarms"); al.innerHTML = "";
    state.alarms.forEach((a) => {
      const li = document.createElement("li");
      li.className = "alarm " + a.kind + (a.acked ? " acked" : "") + (a.active ? "" : " cleared");
      li.dataset.kind = a.kind; li.textContent = a.text + " ";
      if (!a.acked) { const b = document.createElement("button"); b.textContent = "ack"; b.onclick = () => send({ type: "ack", id: a.id }); li.appendChild(b); }
      al.appendChild(li);
    });
    const ev = $("events"); ev.innerHTML = "";
    state.events.slice().reverse().forEach(([t, txt]) => {
      const li = document.createElement("li"); li.textContent = t.toFixed(1) + " s  " + txt; ev.appendChild(li);
    });
  }

  function connect() {
    ws = new WebSocket(wsUrl);
    ws.onopen = () => { $("status").textContent = "connected"; $("status").className = "status ok"; };
    ws.onclose = () => { $("status").textContent = "disconnected"; $("status").className = "status"; };
    ws.onmessage = (m) => {
      const msg = JSON.parse(m.data);
      if (msg.type === "info") { info = msg; setup(); }
      else if (msg.type === "state" && info) {
        const last = hist.length ? hist[hist.length - 1].t : -1;
        if (msg.t > last) addHist({ t: msg.t, x: msg.eta[0], y: msg.eta[1], offset: msg.offset,
          tension: msg.line_tension.map((v, i) => (v || 0) / info.mbl[i]),
          thrust: msg.thrust.reduce((a, v) => a + Math.abs(v || 0), 0), power: msg.power, mode: msg.mode,
          hs: (msg.weather || {}).hs, wind: (msg.weather || {}).wind_speed });
        state = msg; render();
      } else if (msg.type === "reply") {
        $("reply").textContent = msg.ok ? "ok: " + msg.text : "refused: " + msg.error;
      }
    };
  }

  $("ack-all").onclick = () => send({ type: "ack" });
  $("sp-go").onclick = () => send({ type: "setpoint", north: Number($("sp-n").value), east: Number($("sp-e").value), heading_deg: Number($("sp-h").value) });
  $("speed-go").onclick = () => send({ type: "speed", speed: Number($("speed-in").value) });
  $("pause").onclick = () => send({ type: "pause", paused: !(state && state.paused) });
  $("stop").onclick = () => send({ type: "stop" });
  $("supervisor-go").onclick = () => send({ type: "supervisor", on: !(state && state.supervisor) });
  $("weather-go").onclick = () => {
    // only the fields the operator changed from the present weather are sent
    const w = (state && state.weather) || {}, cmd = { type: "weather", ramp_time: Number($("w-ramp").value) };
    [["w-hs", "hs", "hs"], ["w-tp", "tp", "tp"], ["w-wind", "wind_speed", "wind_speed"], ["w-cur", "current_speed", "current_speed"]].forEach(([id, k, s]) => {
      const el = $(id); if (el.disabled || el.value === "") return;
      // (compared with the value as filled in, rounded to 0.01)
      const v = Number(el.value); if (w[s] === undefined || Math.abs(v - Math.round(w[s] * 100) / 100) > 1e-9) cmd[k] = v;
    });
    send(cmd);
  };
  connect();
})();
