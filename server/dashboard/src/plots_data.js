// The plots page's three requests, asked for by the router before plots.js and Plotly (1 MB of
// script, a second or more to load on a slow machine) are loaded, so the answers come while it
// loads. Small, so it is part of the first page's script.
import { getJSON, getText } from './api.js';

export function askPlotData() {
  const quiet = (p) => { p.catch(() => {}); return p; }; // handled where they are read; no unhandled rejection meanwhile
  return {
    results: quiet(getText('/v1/results?format=csv&scene=deposition')),
    phase: quiet(getJSON('/v1/phase-diagram')),
    mlp: quiet(getJSON('/v1/mlp')),
  };
}
