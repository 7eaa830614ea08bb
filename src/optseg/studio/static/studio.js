// The studio page: set up or resume a session, explain the primitives (training) or give the task
// (test), and record each primitive a person performs on the tabletop. The table stays locked while
// an action is on its way: the next one can start only once the server has committed this one.

import { onConnection, persist, request } from "./api.js";
import { Analysis } from "./analysis.js";
import { Tabletop } from "./tabletop.js";

const DESCRIPTIONS = {
  "Stacking(BlueBlock1)": "Drag blue block 1 onto block 3.",
  "Stacking(BlueBlock2)": "Drag blue block 2 onto the stack (block 3, or block 1 on block 3).",
  "Unstacking(BlueBlock1)": "Drag blue block 1 off block 3 onto the table.",
  "Unstacking(BlueBlock2)": "Drag blue block 2 off the stack onto the table.",
  "Moving(BlueBlock1)": "Drag blue block 1 to another place on the table.",
  "Moving(BlueBlock2)": "Drag blue block 2 to another place on the table.",
  "Moving(BlueBlock3)": "Drag blue block 3 (with nothing on it) to another place on the table.",
  "Hanging(GreenSquare)": "Drag the green square onto the hook.",
  "Hanging(GreenCircle)": "Drag the green circle onto the hook.",
  "Unhanging(GreenSquare)": "Drag the green square off the hook onto the table.",
  "Unhanging(GreenCircle)": "Drag the green circle off the hook onto the table.",
  "Moving(GreenSquare)": "Drag the green square to another place on the table.",
  "Moving(GreenCircle)": "Drag the green circle to another place on the table.",
  "Uncovering(PinkSquare)": "Drag the pink square off the pink button.",
  "Pushing(PinkButton)": "Click the uncovered pink button: it lights up (click again to turn it off).",
  "Covering(PinkSquare)": "Drag the pink square onto the pink button.",
  "Moving(PinkSquare)": "Drag the pink square (off the button) to another place on the table.",
};
const $ = (id) => document.getElementById(id);

let domain, tabletop, analysis;
let session = null;          // the session as the server last described it
let events = [];             // its acknowledged events
let instruction = 0;         // how many primitives have been explained (training)
let clockBase = 0;           // performance.now() when session.elapsed_s was read
let busy = false;

const running = () => session && session.started !== null && session.ended === null && remaining() > 0;

function remaining() {
  if (!session || session.duration_s === null || session.started === null) return Infinity;
  const elapsed = session.elapsed_s + (session.ended === null ? (performance.now() - clockBase) / 1000 : 0);
  return session.duration_s - elapsed;
}

function adopt(described) {
  session = described;
  events = described.events;
  clockBase = performance.now();
}

function stateText(state) {
  return domain.states[state].split("|").join(" | ");
}

function showAction(name, reason) {
  const node = $("last-action");
  node.textContent = name;
  node.classList.remove("flash");
  void node.offsetWidth;     // restart the animation
  node.classList.add("flash");
  $("reason").textContent = reason || "";
}

function draw() {
  tabletop.render(session.state, tabletop.positions(events));
  tabletop.lock(busy || !running());
  $("state").textContent = stateText(session.state);
  $("state").dataset.state = session.state;
  $("count").textContent = events.length;
  const list = $("sequence");
  list.replaceChildren();
  for (const e of events) {
    const li = document.createElement("li");
    li.textContent = `${e.action_id} ${e.action}` + (e.reason ? ` (${e.reason})` : "");
    li.dataset.action = e.action;
    if (e.action === "NonMotion") li.className = "nonmotion";
    list.appendChild(li);
  }
  list.scrollTop = list.scrollHeight;
  $("session-info").textContent = `#${session.id} · ${session.participant} · ${session.kind}`;
  drawPhase();
  tick();
}

function button(id, text, onClick) {
  const b = document.createElement("button");
  b.id = id;
  b.type = "button";
  b.textContent = text;
  b.addEventListener("click", onClick);
  return b;
}

function drawPhase() {
  const card = $("phase");
  card.replaceChildren();
  const p = (text) => { const node = document.createElement("p"); node.textContent = text; card.appendChild(node); return node; };
  if (session.ended !== null || remaining() <= 0) {
    p("This session has ended. Thank you!");
  } else if (session.started === null && session.kind === "training") {
    const order = session.instruction_order;
    if (instruction < order.length) {
      p(`Primitive ${instruction + 1} of ${order.length}`);
      const name = p(order[instruction]);
      name.id = "instruction-name";
      name.className = "last-action";
      p(DESCRIPTIONS[order[instruction]]);
      card.appendChild(button("next-instruction", "Next", () => { instruction += 1; drawPhase(); }));
    } else {
      p(`All ${order.length} primitives explained. Now demonstrate them in any order you like for ${Math.round(session.duration_s / 60)} minutes.`);
      card.appendChild(button("begin", "Start demonstrating", begin));
    }
  } else if (session.started === null) {
    p(`Perform each of these twice, in any order: ${domain.test_tasks.join(", ")}.`);
    card.appendChild(button("begin", "Begin", begin));
  } else {
    p(session.kind === "training" ? "Demonstrate freely: any primitive, in any order."
      : `Perform each of these twice, in any order: ${domain.test_tasks.join(", ")}.`);
    card.appendChild(button("finish", "End session", finish));
  }
}

function tick() {
  const left = remaining();
  if (!session || left === Infinity) { $("timer").textContent = ""; return; }
  const s = Math.max(0, Math.ceil(left));
  $("timer").textContent = `${String(Math.floor(s / 60)).padStart(2, "0")}:${String(s % 60).padStart(2, "0")} left`;
  if (left <= 0 && session.ended === null && !busy) finish();
}

async function begin() {
  const answer = await persist("POST", `/api/sessions/${session.id}/start`);
  if (answer.status === 200) adopt(answer.data);
  draw();
}

async function finish() {
  busy = true;
  const answer = await persist("POST", `/api/sessions/${session.id}/end`);
  busy = false;
  if (answer.status === 200) adopt(answer.data);
  draw();
}

async function perform(action, point) {
  if (busy || !running()) return;
  busy = true;
  tabletop.lock(true);
  const code = domain.actions.indexOf(action);
  const applicable = domain.next_state[session.state][code] >= 0;
  showAction(applicable ? action : "NonMotion", applicable ? "" : `${action} is not applicable here: snapped back`);
  $("save-status").textContent = "saving…";
  const step = events.length;
  const answer = await persist("POST", "/api/events", { session: session.id, step, action, x: point.x, y: point.y });
  if (answer.status === 200 || answer.status === 201) {
    const e = answer.data.event;
    events.push(e);
    session.state = answer.data.state;
    showAction(e.action, e.reason);
    $("save-status").textContent = `saved step ${e.step}`;
  } else {
    $("save-status").textContent = `not recorded: ${answer.data ? answer.data.error : answer.status}`;
    const fresh = await persist("GET", `/api/sessions/${session.id}`);
    if (fresh.status === 200) adopt(fresh.data);
  }
  busy = false;
  draw();
  analysis.refresh();
}

async function open(id) {
  const answer = await persist("GET", `/api/sessions/${id}`);
  if (answer.status !== 200) { $("setup-error").textContent = answer.data.error; return; }
  adopt(answer.data);
  instruction = 0;
  history.replaceState(null, "", `?session=${id}`);
  $("setup").hidden = true;
  $("workspace").hidden = false;
  const last = events[events.length - 1];
  if (last) showAction(last.action, last.reason);
  draw();
  analysis.focus(session);
}

async function listSessions() {
  const answer = await request("GET", "/api/sessions");
  const list = $("session-list");
  list.replaceChildren();
  for (const s of answer.data) {
    const li = document.createElement("li");
    li.textContent = `#${s.id} ${s.participant} · ${s.kind} · ${s.n_events} events${s.ended !== null ? " · ended" : ""} `;
    li.appendChild(button(`open-${s.id}`, "Open", () => open(s.id)));
    list.appendChild(li);
  }
}

async function create(event) {
  event.preventDefault();
  const answer = await persist("POST", "/api/sessions", { participant: $("participant").value.trim(), kind: $("kind").value });
  if (answer.status !== 201) { $("setup-error").textContent = answer.data.error; return; }
  await open(answer.data.id);
}

async function main() {
  onConnection((up) => {
    $("conn").textContent = up ? "connected" : "server unreachable: retrying";
    $("conn").className = `conn ${up ? "ok" : "down"}`;
    if (!up && busy) $("save-status").textContent = "server unreachable: waiting to save…";
  });
  domain = (await persist("GET", "/api/domain")).data;
  tabletop = new Tabletop($("table"), domain.scene, perform);
  analysis = new Analysis(domain);
  $("new-session").addEventListener("submit", create);
  setInterval(tick, 1000);
  const id = new URLSearchParams(location.search).get("session");
  if (id && /^\d+$/.test(id)) await open(Number(id));
  else { await listSessions(); analysis.refresh(); }
}

main();
