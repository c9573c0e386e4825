#!/usr/bin/env bash
# Builds the documentation site (mkdocs.yml, docs/) with `mkdocs build --strict`: a broken link,
# a missing image or a page missing from the nav fails it (mkdocs 1.4, Debian 12's, reports a
# page outside the nav only as INFO, so that is checked here). Usage: scripts/docs_build.sh [SITE_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
site=${1:-$root/build/site}
command -v mkdocs >/dev/null || { echo "docs_build: mkdocs not found (scripts/install-deps.sh installs Debian's mkdocs)" >&2; exit 1; }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
mkdocs build --strict -f "$root/mkdocs.yml" -d "$site" >"$log" 2>&1 || status=$?
cat "$log"
if grep -q 'not included in the "nav"' "$log"; then
  echo "docs_build: the pages above are not in the nav of mkdocs.yml" >&2
  exit 1
fi
exit "$status"
