// The virtual tabletop: draws DESIGN.md's seven objects from the domain state plus where objects were
// put down, and turns a drag or a click into the primitive it means. Whether that primitive is
// applicable is the domain table's business (and, finally, the server's), not this file's.

const NS = "http://www.w3.org/2000/svg";
const W = 800, H = 480, MARGIN = 40;
const BLOCK = 64;
const HOOK = { x: 640, y: 140 };          // where a hung shape's centre sits
const BUTTON = { x: 620, y: 390 };
const HOME = {                            // positions on the table before anything is moved
  BlueBlock1: { x: 100, y: 400 }, BlueBlock2: { x: 200, y: 400 }, BlueBlock3: { x: 330, y: 400 },
  GreenSquare: { x: 440, y: 160 }, GreenCircle: { x: 520, y: 170 }, PinkSquare: { x: 500, y: 400 },
};
const COLOURS = { BlueBlock1: "#4f8ef7", BlueBlock2: "#2f6fdb", BlueBlock3: "#1d4fa8", green: "#2e9e4f",
  pink: "#f28cc0", buttonOff: "#9c2f62", buttonOn: "#ff3fa0" };
const CLICK = 6;                          // a pointer that moved less than this (SVG units) clicked

export function parts(state) {
  return { blue: Math.floor(state / 9), green: Math.floor(state / 3) % 3, pink: state % 3 };
}

export function objectOf(actionName) {
  const m = /\((\w+)\)/.exec(actionName);
  return m ? m[1] : null;
}

// Where each movable object was last put down on the table, replayed from the session's events.
export function positionsFromEvents(events) {
  const pos = structuredClone(HOME);
  for (const e of events) {
    const obj = objectOf(e.action);
    if (obj && obj in pos && e.x !== null && e.y !== null && /^(Moving|Unstacking|Unhanging|Uncovering)/.test(e.action)) {
      pos[obj] = { x: e.x, y: e.y };
    }
  }
  return pos;
}

function clamp(p) {
  return { x: Math.min(W - MARGIN, Math.max(MARGIN, p.x)), y: Math.min(H - MARGIN, Math.max(MARGIN, p.y)) };
}

function layout(state, pos) {
  const { blue, green, pink } = parts(state);
  const base = pos.BlueBlock3;
  const level = (k) => ({ x: base.x, y: base.y - k * BLOCK });
  return {
    BlueBlock3: base,
    BlueBlock1: blue === 1 || blue === 3 ? level(1) : pos.BlueBlock1,
    BlueBlock2: blue === 2 ? level(1) : blue === 3 ? level(2) : pos.BlueBlock2,
    GreenSquare: green === 1 ? HOOK : pos.GreenSquare,
    GreenCircle: green === 2 ? HOOK : pos.GreenCircle,
    PinkSquare: pink === 0 ? BUTTON : pos.PinkSquare,
    height: blue === 0 ? 0 : blue === 3 ? 2 : 1,
  };
}

function el(name, attrs, parent) {
  const node = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function overStack(p, at) {
  const top = at.BlueBlock3.y - at.height * BLOCK;
  return Math.abs(p.x - at.BlueBlock3.x) <= BLOCK * 0.8 && p.y >= top - BLOCK && p.y <= at.BlueBlock3.y + BLOCK / 2;
}
const near = (p, q, r) => Math.hypot(p.x - q.x, p.y - q.y) <= r;

// The primitive a drop of `obj` with its centre at `p` (SVG units) means in `state`; null where nothing changed.
export function classify(obj, p, state, at, moved) {
  const { blue, green, pink } = parts(state);
  if (obj === "PinkButton") return moved < CLICK ? "Pushing(PinkButton)" : null;
  if (moved < CLICK) return null;
  if (obj === "BlueBlock3") return "Moving(BlueBlock3)";
  if (obj === "BlueBlock1" || obj === "BlueBlock2") {
    const stacked = obj === "BlueBlock1" ? blue === 1 || blue === 3 : blue === 2 || blue === 3;
    if (overStack(p, at)) return stacked ? null : `Stacking(${obj})`;
    return stacked ? `Unstacking(${obj})` : `Moving(${obj})`;
  }
  if (obj === "GreenSquare" || obj === "GreenCircle") {
    const hung = green === (obj === "GreenSquare" ? 1 : 2);
    if (near(p, HOOK, 60)) return hung ? null : `Hanging(${obj})`;
    return hung ? `Unhanging(${obj})` : `Moving(${obj})`;
  }
  if (obj === "PinkSquare") {
    if (near(p, BUTTON, 55)) return pink === 0 ? null : "Covering(PinkSquare)";
    return pink === 0 ? "Uncovering(PinkSquare)" : "Moving(PinkSquare)";
  }
  return null;
}

export class Tabletop {
  // `onAction(name, point)` is called with the primitive a gesture meant and the drop point.
  constructor(svg, onAction) {
    this.svg = svg;
    this.onAction = onAction;
    this.state = 0;
    this.pos = structuredClone(HOME);
    this.locked = true;
    this.drag = null;
    svg.addEventListener("pointerdown", (ev) => this.down(ev));
    svg.addEventListener("pointermove", (ev) => this.move(ev));
    svg.addEventListener("pointerup", (ev) => this.up(ev));
    svg.addEventListener("pointercancel", () => this.cancel());
  }

  lock(flag) {
    this.locked = flag;
    this.svg.classList.toggle("locked", flag);
  }

  point(ev) {
    const m = this.svg.getScreenCTM().inverse();
    const p = new DOMPoint(ev.clientX, ev.clientY).matrixTransform(m);
    return { x: p.x, y: p.y };
  }

  down(ev) {
    const node = ev.target.closest("[data-obj]");
    if (this.locked || !node || this.drag) return;
    ev.preventDefault();
    this.svg.setPointerCapture(ev.pointerId);
    const start = this.point(ev);
    this.drag = { obj: node.dataset.obj, node, start, last: start };
    if (node.dataset.obj !== "PinkButton") node.parentNode.appendChild(node);   // drawn on top while dragged
  }

  move(ev) {
    if (!this.drag) return;
    const p = this.point(ev);
    this.drag.last = p;
    if (this.drag.obj !== "PinkButton") {
      this.drag.node.setAttribute("transform", `translate(${p.x - this.drag.start.x} ${p.y - this.drag.start.y})`);
    }
  }

  up(ev) {
    if (!this.drag) return;
    const { obj, start } = this.drag;
    const p = this.point(ev);
    this.drag = null;
    const at = layout(this.state, this.pos);
    const centre = at[obj] || BUTTON;
    const dropped = { x: centre.x + p.x - start.x, y: centre.y + p.y - start.y };
    const drop = clamp(dropped);
    const action = classify(obj, dropped, this.state, at, Math.hypot(p.x - start.x, p.y - start.y));
    this.render(this.state, this.pos);       // snap back; the acknowledged state redraws it where it belongs
    if (action) this.onAction(action, { x: Math.round(drop.x * 10) / 10, y: Math.round(drop.y * 10) / 10 });
  }

  cancel() {
    this.drag = null;
    this.render(this.state, this.pos);
  }

  render(state, pos) {
    this.state = state;
    this.pos = pos;
    const at = layout(state, pos);
    const { blue, pink } = parts(state);
    const svg = this.svg;
    svg.replaceChildren();
    el("rect", { x: 0, y: 0, width: W, height: H, rx: 12, fill: "#d7b98e", stroke: "#8d6e4a", "stroke-width": 4 }, svg);
    // The hook: a post from the top edge ending in a curl.
    const hook = el("g", { id: "hook", "data-zone": "hook" }, svg);
    el("rect", { x: HOOK.x - 5, y: 10, width: 10, height: 70, fill: "#6d6d6d" }, hook);
    el("path", { d: `M ${HOOK.x} 80 q 0 24 -18 24`, stroke: "#6d6d6d", "stroke-width": 8, fill: "none" }, hook);
    el("circle", { cx: HOOK.x, cy: HOOK.y, r: 60, fill: "none", stroke: "#8d6e4a", "stroke-dasharray": "4 6" }, hook);
    // The pink button (lit when pushed); clickable when uncovered.
    const lit = pink === 2;
    const button = el("g", { "data-obj": "PinkButton", id: "PinkButton", class: lit ? "lit" : "" }, svg);
    el("circle", { cx: BUTTON.x, cy: BUTTON.y, r: 34, fill: lit ? "#fff176" : "#7a7a7a" }, button);
    el("circle", { cx: BUTTON.x, cy: BUTTON.y, r: 26, fill: lit ? COLOURS.buttonOn : COLOURS.buttonOff }, button);
    // Blue blocks: base first, then what sits on it, so the stack draws bottom-up.
    const order = ["BlueBlock3", ...(blue === 2 ? ["BlueBlock2", "BlueBlock1"] : ["BlueBlock1", "BlueBlock2"])];
    for (const obj of order) {
      const c = at[obj];
      const g = el("g", { "data-obj": obj, id: obj }, svg);
      el("rect", { x: c.x - BLOCK / 2, y: c.y - BLOCK / 2, width: BLOCK, height: BLOCK, rx: 4, fill: COLOURS[obj],
        stroke: "#0d2b5e", "stroke-width": 2 }, g);
      const label = el("text", { x: c.x, y: c.y + 7, "text-anchor": "middle", fill: "#fff", "font-size": 22,
        "font-weight": "bold", "pointer-events": "none" }, g);
      label.textContent = obj.slice(-1);
    }
    const sq = at.GreenSquare, ci = at.GreenCircle, ps = at.PinkSquare;
    const gs = el("g", { "data-obj": "GreenSquare", id: "GreenSquare" }, svg);
    el("rect", { x: sq.x - 30, y: sq.y - 30, width: 60, height: 60, fill: COLOURS.green, stroke: "#1b5e20", "stroke-width": 2 }, gs);
    const gc = el("g", { "data-obj": "GreenCircle", id: "GreenCircle" }, svg);
    el("circle", { cx: ci.x, cy: ci.y, r: 30, fill: COLOURS.green, stroke: "#1b5e20", "stroke-width": 2 }, gc);
    const pk = el("g", { "data-obj": "PinkSquare", id: "PinkSquare" }, svg);
    el("rect", { x: ps.x - 40, y: ps.y - 40, width: 80, height: 80, rx: 4, fill: COLOURS.pink, stroke: "#ad1457", "stroke-width": 2 }, pk);
    svg.dataset.state = String(state);
  }
}
