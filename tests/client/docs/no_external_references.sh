#!/bin/sh
# Fails (exit 1) and lists file:line for every tracked file, except this one, that names one of the
# documents kept outside the repository. Usage: no_external_references.sh SOURCE_DIR [GIT]
src=${1:?source directory}
git=${2:-git}
self=tests/client/docs/no_external_references.sh
if ! "$git" -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "not a git checkout: $src (no tracked-file list to check)" >&2
  exit 77
fi
hits=$(cd "$src" && "$git" ls-files -z | grep -zv "^$self\$" | xargs -0 grep -nI -e 'MODEL\.md' -e 'DESIGN\.md' -- 2>/dev/null)
if [ -n "$hits" ]; then
  echo "references to documents outside the repository (use docs/physics.md, docs/*.md or ARCHITECTURE.md):" >&2
  echo "$hits" >&2
  exit 1
fi
echo "no tracked file refers to MODEL.md or DESIGN.md"
