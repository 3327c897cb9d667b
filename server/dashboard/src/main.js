// The dashboard's shell: the token form, and a hash router (#/queue, #/submit, #/results,
// #/plots, #/map, #/map/GROUP, #/run/ID). Each page renders into <main> and returns a function
// that stops its timers and streams when the user leaves it. The map and the viewer load their
// libraries (Plotly, three.js) on demand; the plots page needs none (chart.js draws on a canvas),
// so it is part of this script: no chunk to wait for before its requests are read.
import { errorNotice, explain, setToken, token } from './api.js';
import { askMapData } from './plots_data.js';
import * as plots from './plots.js';
import * as queue from './queue.js';
import * as results from './results.js';
import * as submit from './submit.js';

const pages = {
  queue: queue.render,
  submit: submit.render,
  results: results.render,
  plots: plots.render,
  map: async (view, arg) => {
    let group;
    try {
      group = arg ? decodeURIComponent(arg) : undefined;
    } catch {
      group = arg; // not percent-encoded: the name as typed
    }
    const asked = askMapData(group); // while Plotly loads
    return (await import('./map.js')).render(view, group, asked);
  },
  run: async (view, id) => (await import('./run.js')).render(view, id),
};

let leave = null;
let generation = 0;

async function show() {
  const [, name = 'queue', arg] = (location.hash || '#/queue').split('/');
  const render = pages[name] || pages.queue;
  if (leave) leave();
  leave = null;
  const mine = ++generation;
  for (const a of document.querySelectorAll('header nav a')) {
    if (a.dataset.page === name) a.setAttribute('aria-current', 'page');
    else a.removeAttribute('aria-current');
  }
  const view = document.getElementById('view');
  view.replaceChildren();
  view.dataset.page = name;
  try {
    const stop = await render(view, arg);
    if (mine === generation) leave = stop || null;
    else if (stop) stop();
  } catch (e) {
    view.append(errorNotice('This page failed to load: ' + explain(e), e));
  }
}

function tokenForm() {
  const input = document.getElementById('token-input');
  const state = document.getElementById('token-state');
  const paint = () => {
    state.textContent = token() ? 'token set for this tab' : 'no token';
  };
  document.getElementById('token-form').addEventListener('submit', (e) => {
    e.preventDefault();
    setToken(input.value.trim());
    input.value = '';
    paint();
    // Pages that write as the user edits (the submit form's prediction) ask again with it.
    window.dispatchEvent(new Event('adhpack:token'));
    // A page whose read was refused for want of a token reads again with it (it kept saying
    // so until the user left the page and came back); a refused write's notice goes, and the
    // user acts again (a reload would drop what the submit form holds).
    const view = document.getElementById('view');
    if (view.querySelector('[data-token-error="read"]')) show();
    else for (const el of view.querySelectorAll('[data-token-error]')) el.remove();
  });
  document.getElementById('token-forget').addEventListener('click', () => {
    setToken('');
    paint();
  });
  paint();
}

tokenForm();
window.addEventListener('hashchange', show);
show();
