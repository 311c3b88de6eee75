// Frame-rate and sample → pixels latency bookkeeping for the `perf()` test hook.
const N = 4096;

function median(a, n) {
  if (n === 0) return null;
  const s = Array.from(a.subarray(0, n)).sort((x, y) => x - y);
  return s[Math.floor(n / 2)];
}
function quantile(a, n, q) {
  if (n === 0) return null;
  const s = Array.from(a.subarray(0, n)).sort((x, y) => x - y);
  return s[Math.min(n - 1, Math.floor(q * n))];
}

export function createPerf() {
  const intervals = new Float64Array(N), work = new Float64Array(N), lat = new Float64Array(N);
  let ni = 0, nw = 0, nl = 0, frames = 0, renders = 0, lastT = null;
  let bucketStart = null, bucketCount = 0, minPerSec = null;
  return {
    /** Called at the top of every animation frame with its timestamp. */
    tick(t) {
      frames++;
      if (lastT != null) intervals[ni++ % N] = t - lastT;
      lastT = t;
      if (bucketStart == null) bucketStart = t;
      if (t - bucketStart >= 1000) {
        // a full second: how many frames it held (a long stall counts as its seconds at 0–1 fps)
        const perSec = (bucketCount * 1000) / (t - bucketStart);
        minPerSec = minPerSec == null ? perSec : Math.min(minPerSec, perSec);
        bucketStart = t;
        bucketCount = 0;
      }
      bucketCount++;
    },
    work(ms, rendered) {
      work[nw++ % N] = ms;
      if (rendered) renders++;
    },
    latency(ms) {
      lat[nl++ % N] = ms;
    },
    report() {
      const mi = median(intervals, Math.min(ni, N));
      return {
        frames, renders,
        fps_p50: mi ? 1000 / mi : null,
        fps_min_1s: minPerSec,
        render_ms_p50: median(work, Math.min(nw, N)),
        render_ms_p99: quantile(work, Math.min(nw, N), 0.99),
        latency_ms: { p50: median(lat, Math.min(nl, N)), p99: quantile(lat, Math.min(nl, N), 0.99), n: nl },
      };
    },
    reset() {
      ni = nw = nl = frames = renders = 0;
      lastT = null;
      bucketStart = null;
      bucketCount = 0;
      minPerSec = null;
    },
  };
}
