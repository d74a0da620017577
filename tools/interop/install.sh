#!/usr/bin/env bash
# Installs node-mavlink, the independent MAVLink implementation of the interop tests, into
# DIR/node_modules with npm (versions pinned in tools/interop/package.json; nothing global).
# Does nothing when DIR already holds those versions, so it works offline once installed.
#
#   tools/interop/install.sh DIR        e.g. build/interop (what tools/test.sh uses)
set -euo pipefail
if [[ $# -ne 1 || "$1" == -* ]]; then
  echo "usage: tools/interop/install.sh DIR" >&2
  exit 2
fi
dir="$1"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
for tool in node npm; do
  command -v "$tool" >/dev/null || { echo "install.sh: $tool is not installed (tools/install-deps.sh)" >&2; exit 1; }
done

version_of() {  # version_of FILE.json [dependency]: a package's version, or the pinned one
  node -e 'const p = require(process.argv[1]);
           console.log(process.argv[2] ? p.dependencies[process.argv[2]] : p.version)' "$@" 2>/dev/null || true
}

installed=1
for pkg in node-mavlink mavlink-mappings; do
  want="$(version_of "$here/package.json" "$pkg")"
  have="$(version_of "$(realpath -m "$dir")/node_modules/$pkg/package.json")"
  [[ -n "$want" && "$have" == "$want" ]] || installed=0
done
if [[ $installed -eq 1 ]]; then
  echo "install.sh: node-mavlink already installed in $dir"
  exit 0
fi

mkdir -p "$dir"
cp "$here/package.json" "$dir/package.json"
npm install --prefix "$dir" --no-audit --no-fund --no-package-lock --omit=dev --loglevel=error
echo "install.sh: node-mavlink $(version_of "$(realpath "$dir")/node_modules/node-mavlink/package.json") installed in $dir"
