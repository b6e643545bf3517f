#!/usr/bin/env bash
# Rebuild planner/viz/assets/three.min.js (the viewer's three.js, inlined into every page
# `mcdpr view` writes) from the npm registry: three.js at THREE_VERSION with its
# OrbitControls, only the classes the viewer uses (tree-shaken), as one minified script
# that defines the global THREE. Needs node and npm; writes nothing else in the checkout.
#   bash scripts/vendor_three.sh            # then: git diff --stat planner/viz/assets
set -euo pipefail
THREE_VERSION=${THREE_VERSION:-0.187.0}
ESBUILD_VERSION=${ESBUILD_VERSION:-0.28.2}
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y >/dev/null
npm install --silent --no-audit --no-fund "three@$THREE_VERSION" "esbuild@$ESBUILD_VERSION"
cat > entry.js <<'JS'
export {
  ArrowHelper, BoxGeometry, BufferGeometry, CanvasTexture, Color, CylinderGeometry, DirectionalLight,
  ExtrudeGeometry, GridHelper, Group, HemisphereLight, Line, LineBasicMaterial, Mesh, MeshBasicMaterial,
  MeshLambertMaterial, OctahedronGeometry, PerspectiveCamera, PlaneGeometry, Quaternion, Scene, Shape,
  SphereGeometry, Sprite, SpriteMaterial, SRGBColorSpace, Vector2, Vector3, WebGLRenderer,
} from 'three';
export { OrbitControls } from 'three/addons/controls/OrbitControls.js';
JS
node_modules/.bin/esbuild entry.js --bundle --minify --format=iife --global-name=THREE --legal-comments=none \
  --outfile=three.min.js --log-level=warning
out="$here/planner/viz/assets"
{ echo "/* three.js $THREE_VERSION (npm three@$THREE_VERSION) with OrbitControls, tree-shaken for the mcdpr viewer by scripts/vendor_three.sh; MIT licence: three.LICENSE */"; cat three.min.js; } > "$out/three.min.js"
cp node_modules/three/LICENSE "$out/three.LICENSE"
echo "wrote $out/three.min.js ($(wc -c < "$out/three.min.js") bytes) and three.LICENSE"
