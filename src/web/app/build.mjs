// Bundle the dashboard page: node src/web/app/build.mjs --out DIR → DIR/index.html, app.js,
// app.css (minified, no source maps, nothing fetched at run time). Offline once
// `npm ci --prefix src/web/app` has run; the output depends only on the sources and the lock file.
import { build } from "esbuild";
import { copyFile, mkdir, readdir, rm } from "node:fs/promises";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const at = args.indexOf("--out");
if (at < 0 || !args[at + 1]) {
  console.error("usage: node build.mjs --out DIR");
  process.exit(2);
}
const out = resolve(args[at + 1]);
await mkdir(out, { recursive: true });
for (const f of await readdir(out)) if (/^app\.(js|css)(\.map)?$/.test(f)) await rm(join(out, f));

const common = {
  absWorkingDir: here,
  bundle: true,
  minify: true,
  sourcemap: false,
  legalComments: "eof", // keep the MIT notices of three.js, uPlot and the Foxglove packages
  target: ["es2020", "chrome100", "firefox100", "safari15"],
  logLevel: "warning",
  charset: "utf8",
};
await build({
  ...common,
  entryPoints: [join(here, "src/main.js")],
  outfile: join(out, "app.js"),
  format: "iife",
  platform: "browser",
  define: { "process.env.NODE_ENV": '"production"', global: "globalThis" },
});
await build({ ...common, entryPoints: [join(here, "app.css")], outfile: join(out, "app.css") });
await copyFile(join(here, "index.html"), join(out, "index.html"));
const files = await readdir(out);
console.log(`dashboard app → ${out}: ${files.sort().join(", ")}`);
