// Builds the page into dist/ (index.html, app.js, app.css), which CMake
// embeds into the eostab binary (cmake/serve.cmake). dist/ is committed, so
// building eostab needs no npm; `node build.mjs --check` rebuilds in memory
// and fails if dist/ differs from what the sources give (run by .ci/browser.sh).
import { readFile, writeFile, mkdir } from "node:fs/promises";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import * as esbuild from "esbuild";

const here = dirname(fileURLToPath(import.meta.url));
const dist = join(here, "dist");
const check = process.argv.includes("--check");

const result = await esbuild.build({
  absWorkingDir: here,
  entryPoints: { app: "src/main.js" },
  bundle: true,
  minify: true,
  format: "esm",
  target: ["chrome110", "firefox110", "safari16"],
  outdir: dist,
  write: false,
  legalComments: "eof",
  banner: {
    js: "/*! eostab serve page (docs/serve.md). Bundles uPlot 1.6.32, MIT License, (c) Leon Sorokin: https://github.com/leeoniya/uPlot */",
  },
  logLevel: "warning",
});
const files = new Map(result.outputFiles.map((f) => [f.path, Buffer.from(f.contents)]));
files.set(join(dist, "index.html"), await readFile(join(here, "index.html")));

let stale = [];
for (const [path, bytes] of files) {
  if (check) {
    const old = await readFile(path).catch(() => null);
    if (!old || !old.equals(bytes)) stale.push(path);
  } else {
    await mkdir(dirname(path), { recursive: true });
    await writeFile(path, bytes);
  }
}
if (check && stale.length) {
  console.error(`web/dist is not what web/src builds to (${stale.map((p) => p.slice(here.length + 1)).join(", ")}):`);
  console.error("run `npm --prefix web ci && npm --prefix web run build` and commit web/dist");
  process.exit(1);
}
for (const [path, bytes] of files) console.log(`${check ? "up to date" : "wrote"} ${path.slice(here.length + 1)} (${bytes.length} bytes)`);
