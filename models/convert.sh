#!/usr/bin/env bash
# One-time conversion of MediaPipe Face Mesh's two TFLite models to the ONNX
# files beside this script (they are committed; nothing here runs in CI or at
# build time). Needs npm and Python 3.11; installs tensorflow-cpu and tf2onnx
# into a throw-away virtual environment.
#
#   bash models/convert.sh            # writes models/*.onnx, prints checksums
#
# Source: npm package @mediapipe/face_mesh 0.4.1657299874 (Apache-2.0). Its
# face_mesh_solution_packed_assets.data holds the .tflite files back to back;
# face_mesh_solution_packed_assets_loader.js gives each file's byte range.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
npm pack --silent @mediapipe/face_mesh@0.4.1657299874 >/dev/null
tar xzf mediapipe-face_mesh-0.4.1657299874.tgz
python3 -m venv venv
venv/bin/pip install -q tensorflow-cpu==2.22.0 tf2onnx==1.17.0
venv/bin/python - <<'PY'
import json, re
loader = open("package/face_mesh_solution_packed_assets_loader.js").read()
data = open("package/face_mesh_solution_packed_assets.data", "rb").read()
files = re.findall(r'"filename":\s*"([^"]+)",\s*"start":\s*(\d+),\s*"end":\s*(\d+)', loader)
wanted = {"face_landmark.tflite", "face_detection_short_range.tflite"}
for name, start, end in files:
    base = name.rsplit("/", 1)[-1]
    if base in wanted:
        open(base, "wb").write(data[int(start):int(end)])
        print(f"extracted {base}: {int(end) - int(start)} bytes")
PY
for m in face_landmark face_detection_short_range; do
    venv/bin/python -m tf2onnx.convert --tflite "$m.tflite" --output "$here/$m.onnx" --opset 13
done
sha256sum "$here"/*.onnx
