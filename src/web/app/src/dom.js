// Tiny DOM helpers: the page is plain DOM (no framework), built once, then updated in place.

/** h("div.cls", {attr: v, onclick: f}, child, ...) → element. */
export function h(tag, attrs, ...children) {
  const [name, ...classes] = tag.split(".");
  const el = document.createElement(name || "div");
  if (classes.length) el.className = classes.join(" ");
  if (attrs) {
    for (const [k, v] of Object.entries(attrs)) {
      if (v == null || v === false) continue;
      if (k.startsWith("on")) el.addEventListener(k.slice(2), v);
      else if (k === "text") el.textContent = v;
      else if (k === "testid") el.dataset.testid = v;
      else el.setAttribute(k, v === true ? "" : String(v));
    }
  }
  for (const c of children.flat()) {
    if (c == null || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return el;
}

/** Set textContent only when it changes (avoids layout work at 40 Hz). */
export function setText(el, s) {
  if (el.textContent !== s) el.textContent = s;
}

export function setAttr(el, name, value) {
  if (el.getAttribute(name) !== value) el.setAttribute(name, value);
}

export function fmt(v, digits = 1) {
  return v == null || !Number.isFinite(v) ? "—" : v.toFixed(digits);
}

/** Wall clock in ms, the clock the contract's stamps are compared with. */
export function wallMs() {
  return performance.timeOrigin + performance.now();
}

/** ns stamp (BigInt or decimal string) → ms since the epoch as a Number. */
export function nsToMs(ns) {
  if (ns == null || ns === "") return NaN;
  const b = typeof ns === "bigint" ? ns : BigInt(ns);
  return Number(b / 1000n) / 1000;
}
