// Bundles the dashboard with esbuild into a flat folder (argv[2]) that adhpackd serves:
// index.html, app.css, app.js and the chunks it loads on demand (three.js for the viewer,
// Plotly for the plots), so the first page does not wait for either library.
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, readdirSync, rmSync } from 'node:fs';
import { join } from 'node:path';

const out = process.argv[2];
if (!out) {
  console.error('usage: node build.mjs OUTPUT_DIR');
  process.exit(2);
}
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
await build({
  entryPoints: { app: 'src/main.js' },
  bundle: true,
  splitting: true,
  format: 'esm',
  minify: true,
  target: ['es2020'],
  outdir: out,
  entryNames: '[name]',
  chunkNames: 'chunk-[hash]',
  legalComments: 'linked',
  logLevel: 'warning',
});
for (const f of ['index.html', 'app.css']) copyFileSync(join('src', f), join(out, f));
console.log('dashboard bundled into ' + out + ': ' + readdirSync(out).join(' '));
