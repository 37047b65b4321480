"""Writes tests/golden/facemesh_reference.json: what facemesh_reference.py finds
in a few photos, trimmed for a test fixture (detections in full, landmarks as
x, y to 0.01 px; the 2-pass mesh as in the reference). Each argument is
NAME=PATH: the key in the JSON (the photo's file name, which the test decodes
itself) and the image to run on. Feed it the PNGs the Rust decoder makes
(examples/photo_png.rs), not the JPEGs: Pillow's and the image crate's JPEG
decoders differ by a few levels, which moves profile landmarks by pixels.

    D=../shared/reference/faces/london_frll
    cargo run --release --example photo_png -- $D/001_03.jpg /tmp/001_03.png $D/001_05.jpg /tmp/001_05.png
    python tools/measure/facemesh_golden.py 001_03.jpg=/tmp/001_03.png 001_05.jpg=/tmp/001_05.png \\
        > tests/golden/facemesh_reference.json
"""
import json, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import facemesh_reference as ref  # noqa: E402


def r2(v):
    return round(float(v), 2)


out = {}
for arg in sys.argv[1:]:
    name, path = arg.split('=', 1)
    mesh, dets = ref.run(path)
    out[name] = dict(
        detections=[dict(score=round(d['score'], 4), center=[r2(d['cx']), r2(d['cy'])],
                         size=[r2(d['w']), r2(d['h'])],
                         keypoints=[[r2(x), r2(y)] for x, y in d['kps']]) for d in dets],
        face_score=None if mesh is None else round(mesh[1], 4),
        points=None if mesh is None else [[r2(p[0]), r2(p[1])] for p in mesh[0]],
    )
json.dump(out, sys.stdout, separators=(',', ':'))
print()
