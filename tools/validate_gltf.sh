#!/usr/bin/env bash
# Runs the Khronos glTF-Validator on the given .glb/.gltf files (tools/validate_gltf.js).
# The npm package is looked up in tools/node/ (installed by tools/setup.sh), then in
# $GLTF_VALIDATOR_NODE_PATH, then in node's default paths. Exit 0 only when every file has
# no errors and no warnings; 2 when node or the validator is missing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v node >/dev/null 2>&1; then
  echo "validate_gltf: node is not installed (run tools/setup.sh)" >&2
  exit 2
fi
export NODE_PATH="$here/node/node_modules${GLTF_VALIDATOR_NODE_PATH:+:$GLTF_VALIDATOR_NODE_PATH}${NODE_PATH:+:$NODE_PATH}"
exec node "$here/validate_gltf.js" "$@"
