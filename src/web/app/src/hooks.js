// window.twistmocap: the page's state for the browser tests (tests/dashboard), as the contract
// lists it. Everything returns plain data (stamps as decimal strings).
import { plain } from "./decode.js";
import { store } from "./store.js";

export function installHooks({ avatar, plots, health, calibration, perf, focus }) {
  window.twistmocap = {
    get connected() { return store.conn.connected; },
    get operator() { return store.conn.operator; },
    subjects: () => store.order.slice(),
    latestSkeleton: (id) => { const s = store.subjects.get(id)?.skeleton; return s ? plain(s) : null; },
    plotted: (id) => plots.plotted(id),
    avatarSegment: (id, i) => avatar?.segment(id, i) ?? null,
    sensorState: (id, sensor) => health.state(id, sensor),
    sensorStaleAt: (id, sensor) => health.staleAt(id, sensor),
    calibration: (id) => calibration.shownFor(id),
    events: () => store.events.map(plain),
    perf: () => perf.report(),
    resetPerf: () => perf.reset(),
    // extras (not in the contract): pick what the curves show, focus a subject, WebGL in use
    selectPlots: (bases, planes) => plots.select(bases, planes),
    focus: (id) => focus(id),
    get webgl() { return avatar ? avatar.webgl : null; },
  };
}
