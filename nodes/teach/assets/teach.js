// braco teach: the page polls /api/state ten times a second and posts its actions to /api/*.
// Every action goes to the arm through the Zenoh keys a Python script uses (see the crate docs).
"use strict";

const params = new URLSearchParams(location.search);
const ns = params.get("ns");
// `?viewer=off`: no 3D view (a slow PC: rendering it in software takes the page's CPU).
const withViewer = params.get("viewer") !== "off";
const page = Math.random().toString(36).slice(2);
const DEG = 180 / Math.PI;
let robot = null;
let boot = null;
let dragging = new Set(); // joints whose slider the user holds: not overwritten by the measured value
let lastSent = {};        // joint -> time of the last slider command (ms)
let online = false;

const $ = (id) => document.getElementById(id);
const api = (path) => "api/" + path + (ns ? (path.includes("?") ? "&" : "?") + "ns=" + encodeURIComponent(ns) : "");
const fmt = (x, n = 3) => (x === null || x === undefined || Number.isNaN(x)) ? "–" : Number(x).toFixed(n);

function say(text, error = false) {
  const m = $("message");
  m.textContent = text;
  m.classList.toggle("error", error);
}

async function post(action, body) {
  try {
    const r = await fetch(api(action), { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body || {}) });
    const v = await r.json();
    if (!r.ok) { say(v.error || ("HTTP " + r.status), true); return null; }
    return v;
  } catch (e) {
    say("braco does not answer (" + e.message + "); the page retries by itself", true);
    return null;
  }
}

function unit(j) { return j.kind === "prismatic" ? "m" : "rad"; }

function buildJoints() {
  const body = $("joints").querySelector("tbody");
  body.innerHTML = "";
  robot.joints.forEach((j, i) => {
    const tr = document.createElement("tr");
    const step = j.kind === "prismatic" ? 0.001 : 0.005;
    tr.innerHTML =
      `<td>${j.name}</td>` +
      `<td><input id="joint-${i}" type="range" min="${j.lower}" max="${j.upper}" step="${step}" value="0" data-joint="${j.name}">` +
      `<div class="muted">[${fmt(j.lower, 2)}, ${fmt(j.upper, 2)}] ${unit(j)}${j.continuous ? " (continuous)" : ""}</div></td>` +
      `<td id="measured-${i}">–</td>` +
      `<td><input id="value-${i}" type="number" step="0.01" title="${unit(j)}"></td>`;
    body.appendChild(tr);
    const slider = tr.querySelector("input[type=range]");
    if (!j.controller && !j.trajectory) {
      slider.disabled = true;
      slider.title = j.name + " has no position or trajectory controller in this launch";
    } else if (!j.controller) {
      slider.title = "moves through " + j.trajectory + " (a one-point trajectory at half the velocity limit)";
    }
    slider.addEventListener("pointerdown", () => dragging.add(i));
    slider.addEventListener("pointerup", () => setTimeout(() => dragging.delete(i), 800));
    slider.addEventListener("input", () => sendJoint(i, Number(slider.value)));
    slider.addEventListener("change", () => { sendJoint(i, Number(slider.value), true); setTimeout(() => dragging.delete(i), 800); });
    const field = tr.querySelector("input[type=number]");
    field.addEventListener("input", () => checkField(i));
  });
}

function checkField(i) {
  const j = robot.joints[i], f = $("value-" + i);
  if (f.value === "") { f.classList.remove("bad"); return true; }
  const v = Number(f.value);
  const ok = Number.isFinite(v) && (j.continuous || (v >= j.lower - 1e-9 && v <= j.upper + 1e-9));
  f.classList.toggle("bad", !ok);
  return ok;
}

// A slider sends at most every 50 ms while dragged, and its last value always.
function sendJoint(i, value, last = false) {
  const now = Date.now(), j = robot.joints[i];
  if (!last && lastSent[i] && now - lastSent[i] < 50) return;
  lastSent[i] = now;
  post("joint", { name: j.name, position: value }).then((v) => v && say(`sent ${fmt(value)} ${unit(j)} on ${v.sent}`));
}

function buildGrippers() {
  const box = $("grippers");
  box.innerHTML = "";
  $("gripper-box").classList.toggle("hidden", robot.grippers.length === 0);
  robot.grippers.forEach((g, i) => {
    const div = document.createElement("div");
    div.innerHTML = `<label>${g.controller} (${g.joint}) <input id="gripper-${i}" type="range" min="${g.lower}" max="${g.upper}" step="0.0005"></label> ` +
      `<button id="gripper-open-${i}">open</button> <button id="gripper-close-${i}">close</button> <span id="gripper-value-${i}">–</span>`;
    box.appendChild(div);
    const send = (v) => post("gripper", { controller: g.controller, position: v }).then((r) => r && say(`sent ${fmt(v, 4)} on ${r.sent}`));
    div.querySelector("input").addEventListener("change", (e) => send(Number(e.target.value)));
    $("gripper-open-" + i).addEventListener("click", () => send(Math.abs(g.upper) >= Math.abs(g.lower) ? g.upper : g.lower));
    $("gripper-close-" + i).addEventListener("click", () => send(Math.abs(g.upper) >= Math.abs(g.lower) ? g.lower : g.upper));
  });
}

function buildDh() {
  const body = $("dh").querySelector("tbody");
  body.innerHTML = robot.dh.map((r) => `<tr><td>${r.joint}</td><td>${fmt(r.a, 4)}</td><td>${fmt(r.alpha, 4)}</td><td>${fmt(r.d, 4)}</td><td>${fmt(r.theta, 4)}</td></tr>`).join("");
}

function target() {
  const p = ["x", "y", "z"].map((a) => Number($("target-" + a).value));
  if ($("target-x").value === "" || p.some((v) => !Number.isFinite(v))) { say("type the target's x, y and z (m) first", true); return null; }
  const body = { position: p };
  if (robot.dof >= 6 && $("use-rpy").checked) body.rpy = ["r", "p", "y"].map((a) => Number($("rpy-" + a).value) / DEG);
  return body;
}

function showBranches(v) {
  const body = $("branches").querySelector("tbody");
  body.innerHTML = "";
  v.solutions.forEach((s, i) => {
    const tr = document.createElement("tr");
    tr.className = "branch";
    tr.innerHTML = `<td>${i + 1}${i === 0 ? " (nearest)" : ""}</td><td>${s.position.map((x) => fmt(x)).join(", ")}</td>` +
      `<td>${s.fk.map((x) => fmt(x)).join(", ")}</td><td>${fmt(s.fk_error * 1000, 3)} mm</td>` +
      `<td><button class="branch-move" ${s.within_limits ? "" : "disabled title='outside a joint limit'"}>move here</button></td>`;
    tr.querySelector("button").addEventListener("click", () =>
      post("branch", { position: s.position }).then((r) => r && say(`branch ${i + 1}: sent ${r.sent} (${r.id})`)));
    body.appendChild(tr);
  });
  $("branches").classList.remove("hidden");
  $("solver").textContent = `${v.solutions.length} branch(es) — ${v.message || ""} — solver: ${v.solver}`;
}

/// The typed joint values (a slider's where a field is empty), or null after saying which is
/// out of its limits.
function typed() {
  const q = [];
  for (let i = 0; i < robot.joints.length; i++) {
    const f = $("value-" + i);
    if (!checkField(i)) { say(`${robot.joints[i].name}: ${f.value} ${unit(robot.joints[i])} is outside [${fmt(robot.joints[i].lower)}, ${fmt(robot.joints[i].upper)}]; nothing was sent`, true); return null; }
    q.push(f.value === "" ? Number($("joint-" + i).value) : Number(f.value));
  }
  return q;
}

function wire() {
  $("go").addEventListener("click", () => {
    const q = typed();
    if (q) post("move", { position: q }).then((v) => v && say(`sent ${v.sent} (${v.id}): ${q.map((x) => fmt(x)).join(", ")}`));
  });
  $("plan").addEventListener("click", () => {
    const q = typed();
    if (q) post("plan", { position: q }).then((v) => v && say(`planning around the scene: sent ${v.sent} (${v.id})`));
  });
  $("home").addEventListener("click", () => post("home").then((v) => v && say(`home: sent ${v.sent} (${v.id})`)));
  $("solve").addEventListener("click", () => {
    const t = target();
    if (!t) return;
    say("solving…");
    post("solve", t).then((v) => v && (showBranches(v), say(`${v.solutions.length} branch(es) for (${t.position.map((x) => fmt(x)).join(", ")})`)));
  });
  $("plan-to").addEventListener("click", () => {
    const t = target();
    if (t) post("plan_to", t).then((v) => v && say(`planning around the scene: sent ${v.sent} (${v.id})`));
  });
  $("move-to").addEventListener("click", () => {
    const t = target();
    if (t) post("move_to", t).then((v) => v && say(`sent ${v.sent} (${v.id})`));
  });
  $("tip-to-target").addEventListener("click", () => {
    if (!lastState || !lastState.tip) return;
    ["x", "y", "z"].forEach((a, i) => ($("target-" + a).value = lastState.tip.position[i].toFixed(4)));
    ["r", "p", "y"].forEach((a, i) => ($("rpy-" + a).value = (lastState.tip.rpy[i] * DEG).toFixed(2)));
  });
  $("estop").addEventListener("click", () => {
    const engage = !$("estop").classList.contains("engaged");
    post("estop", { engaged: engage }).then((v) => v && say(engage ? "emergency stop engaged: the arm holds where it is" : "emergency stop released"));
  });
}

let lastState = null;

function show(s) {
  lastState = s;
  $("stamp").textContent = s.stamp === null ? "–" : fmt(s.stamp, 2) + " s";
  if (s.position) {
    s.position.forEach((q, i) => {
      const j = robot.joints[i];
      $("measured-" + i).textContent = j.kind === "prismatic" ? `${fmt(q, 4)} m` : `${fmt(q)} rad (${fmt(q * DEG, 1)}°)`;
      if (!dragging.has(i) && document.activeElement !== $("joint-" + i)) $("joint-" + i).value = q;
    });
  }
  if (s.tip) {
    $("tip").textContent = s.tip.position.map((x) => fmt(x)).join(", ") + " m";
    $("tip-rpy").textContent = s.tip.rpy.map((x) => fmt(x * DEG, 1)).join(", ") + " °";
  }
  $("manip").textContent = fmt(s.manipulability, 4);
  robot.grippers.forEach((g, i) => {
    const v = s.grippers[g.controller];
    $("gripper-value-" + i).textContent = v === undefined ? "–" : fmt(v, 4);
  });
  $("goal").textContent = s.last_goal ? `${s.last_goal.kind}/goal ${s.last_goal.id || ""}: ${(s.last_goal.position || []).map((x) => fmt(x)).join(", ")}` : "–";
  const r = s.last_result;
  $("result").textContent = !r ? "–" : r.kind === "plan"
    ? `plan ${r.id}: ${r.status}${r.time_to_settle !== null ? ", " + fmt(r.time_to_settle, 2) + " s of motion" : ""}${r.message ? " — " + r.message : ""}`
    : `${r.kind} ${r.id}: ${r.status}, error ${fmt(r.position_error * 1000, 3)} mm, settled in ${fmt(r.time_to_settle, 2)} s${r.message ? " — " + r.message : ""}`;
  $("result").className = r && r.status !== "succeeded" ? "warn" : "";
  $("nodes").textContent = s.nodes.length ? s.nodes.join(", ") : "none: is the robot running?";
  const e = $("estop");
  e.classList.toggle("engaged", s.estop);
  e.textContent = s.estop ? "EMERGENCY STOP ENGAGED — click to release" : "EMERGENCY STOP";
  $("pages").classList.toggle("hidden", s.pages < 2);
  $("pages").textContent = `${s.pages} pages drive this arm`;
  $("log").innerHTML = s.log.map((l) => `<li class="${l.level}">[${fmt(l.stamp, 2)}] ${l.node}: ${l.msg.replace(/</g, "&lt;")}</li>`).join("");
  const st = $("status");
  st.textContent = s.moving_data ? "live" : "connected, no joint states (is the simulator running?)";
  st.className = "status " + (s.moving_data ? "ok" : "warn");
}

function startViewer() {
  const frame = $("viewer");
  if (!robot.viewer_grpc_port || !withViewer) {
    frame.classList.add("hidden");
    $("no-viewer").textContent = robot.viewer_grpc_port ? "3D view off (?viewer=off): open the page without it to see the arm." : "No 3D view: this braco runs without the logger.";
    $("no-viewer").classList.remove("hidden");
    return;
  }
  // The recording, through the page itself (same origin, so over HTTPS too, with the token).
  const source = `rerun+${location.protocol === "https:" ? "https" : "http"}://${location.host}/proxy`;
  frame.src = `viewer/index.html?url=${encodeURIComponent(source)}&hide_welcome_screen&renderer=webgl`;
}

async function loadRobot() {
  const r = await fetch(api("robot"));
  const v = await r.json();
  if (!r.ok) throw new Error(v.error);
  robot = v;
  boot = v.boot;
  $("robot-name").textContent = v.robot;
  $("namespace").textContent = v.namespace;
  $("readonly").classList.toggle("hidden", v.drives);
  document.querySelectorAll("#panel button, #panel input").forEach((el) => (el.disabled = !v.drives));
  $("orientation-box").classList.toggle("hidden", v.dof < 6);
  $("solver").textContent = "IK solver: " + v.solver;
  buildJoints();
  buildGrippers();
  buildDh();
  if (!v.drives) document.querySelectorAll("#panel button, #panel input").forEach((el) => (el.disabled = true));
  startViewer();
}

async function poll() {
  try {
    const r = await fetch(api("state?page=" + page), { cache: "no-store" });
    const s = await r.json();
    if (!r.ok) throw new Error(s.error);
    if (s.boot !== boot) { await loadRobot(); say("braco restarted: the page reconnected"); }
    online = true;
    show(s);
  } catch (e) {
    online = false;
    const st = $("status");
    st.textContent = "connection lost, reconnecting…";
    st.className = "status bad";
  }
  setTimeout(poll, online ? 100 : 1000);
}

async function arms() {
  try {
    const r = await fetch("api/arms", { cache: "no-store" });
    const v = await r.json();
    $("report-link").classList.toggle("hidden", !v.report);
    $("arm-list").querySelector("tbody").innerHTML = v.arms.map((a) =>
      `<tr class="arm"><td>${a.namespace}</td><td>${a.alive ? "yes" : "no"}</td>` +
      `<td>${a.last_goal ? a.last_goal.kind + " " + (a.last_goal.id || "") : "–"}</td>` +
      `<td>${a.last_result ? a.last_result.status + " (" + fmt(a.last_result.position_error * 1000, 2) + " mm)" : "–"}</td>` +
      `<td><a href="?ns=${encodeURIComponent(a.namespace)}${withViewer ? "" : "&viewer=off"}">open</a></td></tr>`).join("");
    $("status").textContent = "live";
    $("status").className = "status ok";
  } catch (e) {
    $("status").textContent = "connection lost, reconnecting…";
    $("status").className = "status bad";
  }
  setTimeout(arms, 1000);
}

async function start() {
  try {
    await loadRobot();
  } catch (e) {
    $("status").textContent = "braco does not answer; retrying…";
    $("status").className = "status bad";
    setTimeout(start, 1000);
    return;
  }
  if (robot.teacher && !ns) {
    document.querySelector("main").classList.add("hidden");
    $("arms").classList.remove("hidden");
    arms();
    return;
  }
  wire();
  poll();
}

start();
