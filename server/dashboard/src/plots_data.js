// The requests of the plots and map pages. The map page's are asked for by the router before map.js
// and Plotly (1 MB of script, a second or more to load on a slow machine) are loaded, so the answers
// come while it loads; the plots page asks as it starts (its script is part of the first page's).
import { getJSON } from './api.js';

const quiet = (p) => { p.catch(() => {}); return p; }; // handled where they are read; no unhandled rejection meanwhile

export function askPlotData() {
  return {
    points: quiet(getJSON('/v1/points')), // φ(Ad) and Z(Ad): the depositions grouped by (r_p, w, Ad), in columns
    phase: quiet(getJSON('/v1/phase-diagram')),
    mlp: quiet(getJSON('/v1/mlp')),
  };
}

// Lattice nodes per axis the map page asks of the daemon: 30 × 30 = 900 markers a panel.
export const MAP_POINTS = 30;

// GET /v1/material-map: a map group's runs and its surfaces on points × points nodes; without a
// group, the daemon's group with the most runs.
export function askMapData(group, points = MAP_POINTS) {
  const q = new URLSearchParams({ points: String(points) });
  if (group) q.set('group', group);
  return quiet(getJSON('/v1/material-map?' + q));
}
