"""dlib 68-point landmarks scored on the London frontal truth (measuring tool only).

This is a yardstick, not part of Mimic: it runs dlib's HOG frontal face detector
(upsample 1, largest face) and its 68-point (iBUG 300-W) shape predictor on each
person's frontal photo `NNN_03.jpg`, maps the 68 points to the 28 MPEG-4 FDP points
that dlib can give, and scores them with the same normalised mean error as our
encoder (see `<faces>/london_frll/truth/README.md`, "Scoring"):

  error of a point = |predicted - truth| / |truth 3.5 - truth 3.6|   (not capped)
  a point the prediction lacks (no face found) counts 1.0
  points listed in the truth's `hidden` or `uncertain` are not scored
  a person's NME = mean over their scored points; a set's NME = mean over its people

Sets: `london_frll` (12 people) and `london_frll_dev` (30 people); a person is
scored when `truth/NNN_front.json` exists (pixels of the 1350x1350 `NNN_03.jpg`).

Install (into a throw-away virtualenv; dlib compiles C++ from source, needs a C++
compiler and cmake; about 10 min with -j1 on this 2-core machine):

    python3 -m venv /work/tmp/dlibenv
    /work/tmp/dlibenv/bin/pip install cmake numpy pillow face-recognition-models
    nice -n 19 env MAKEFLAGS=-j1 CMAKE_BUILD_PARALLEL_LEVEL=1 \\
        /work/tmp/dlibenv/bin/pip install dlib

The 68-point predictor file `shape_predictor_68_face_landmarks.dat` ships inside the
PyPI package `face-recognition-models`; the HOG face detector is built into dlib.

Run (from the repository root; the faces folder defaults to
`../shared/reference/faces` next to the repository):

    /work/tmp/dlibenv/bin/python tools/measure/dlib_nme.py [--faces DIR] [--json OUT]

It prints a per-person table, the mean and median NME per set, per-point means, and
the seconds per photo (wall and CPU, `time.process_time`) of detection + landmarks
(image decoding not included).

Mapping from iBUG-68 (0-based indices; iBUG numbers points in the *image*: 36-41 is
the eye on the image's left = the subject's right). MPEG-4 left/right are the
subject's, so a "left" FDP point lies in the image's right half. Fixed from the two
schemes' definitions before any scoring; not tuned on either set's errors.

| FDP  | meaning (truth)                       | iBUG-68            | why |
|------|---------------------------------------|--------------------|-----|
| 3.5  | left pupil                            | mean 42..47        | centre of the 6-point left-eye contour |
| 3.6  | right pupil                           | mean 36..41        | centre of the 6-point right-eye contour |
| 3.7  | left eye outer corner                 | 45                 | direct |
| 3.8  | right eye outer corner                | 36                 | direct |
| 3.11 | left eye inner corner                 | 42                 | direct |
| 3.12 | right eye inner corner                | 39                 | direct |
| 3.1  | left upper lid, middle                | mean 43, 44        | the two upper-lid points straddle the middle |
| 3.2  | right upper lid, middle               | mean 37, 38        | as 3.1 |
| 3.3  | left lower lid, middle                | mean 46, 47        | the two lower-lid points straddle the middle |
| 3.4  | right lower lid, middle               | mean 40, 41        | as 3.3 |
| 4.1  | left brow inner end                   | 22                 | direct (inner end of the brow line) |
| 4.2  | right brow inner end                  | 21                 | direct |
| 4.3  | left brow top (middle, upper edge)    | 24                 | middle of the 5 brow points, on the upper edge |
| 4.4  | right brow top                        | 19                 | as 4.3 |
| 4.5  | left brow outer end                   | 26                 | direct |
| 4.6  | right brow outer end                  | 17                 | direct |
| 8.1  | upper lip top, middle (bow dip)       | 51                 | direct |
| 8.2  | lower lip bottom, middle              | 57                 | direct |
| 8.3  | left mouth corner                     | 54                 | outer-contour corner (the truth is the mouth corner on the lip outline) |
| 8.4  | right mouth corner                    | 48                 | as 8.3 |
| 8.9  | Cupid's bow, right peak (image left)  | 50                 | direct (FRL 89 "left point of upper lip") |
| 8.10 | Cupid's bow, left peak (image right)  | 52                 | direct (FRL 91 "right point of upper lip") |
| 2.2  | inner upper lip, middle               | 62                 | direct |
| 2.3  | inner lower lip, middle               | 66                 | direct |
| 9.3  | nose tip                              | 30                 | direct (lowest point of the bridge line = tip) |
| 9.15 | nose base, middle (subnasale)         | 33                 | direct (middle of the nostril-base line) |
| 9.12 | nose bridge, midline at pupil level   | 27                 | top of the bridge line, between the eyes at about eye level |
| 2.1  | chin bottom                           | 8                  | direct (middle of the jaw line) |
"""
import argparse
import glob
import json
import os
import statistics
import sys
import time

import numpy as np
from PIL import Image

SETS = ['london_frll', 'london_frll_dev']

# FDP id -> iBUG-68 indices (0-based); a list of several means their mean.
FDP_FROM_IBUG = {
    '3.5': [42, 43, 44, 45, 46, 47],
    '3.6': [36, 37, 38, 39, 40, 41],
    '3.7': [45],
    '3.8': [36],
    '3.11': [42],
    '3.12': [39],
    '3.1': [43, 44],
    '3.2': [37, 38],
    '3.3': [46, 47],
    '3.4': [40, 41],
    '4.1': [22],
    '4.2': [21],
    '4.3': [24],
    '4.4': [19],
    '4.5': [26],
    '4.6': [17],
    '8.1': [51],
    '8.2': [57],
    '8.3': [54],
    '8.4': [48],
    '8.9': [50],
    '8.10': [52],
    '2.2': [62],
    '2.3': [66],
    '9.3': [30],
    '9.15': [33],
    '9.12': [27],
    '2.1': [8],
}
POINTS = ['3.7', '3.8', '3.11', '3.12', '3.1', '3.2', '3.3', '3.4', '3.5', '3.6',
          '4.1', '4.2', '4.3', '4.4', '4.5', '4.6', '8.1', '8.2', '8.3', '8.4',
          '8.9', '8.10', '2.2', '2.3', '9.3', '9.15', '9.12', '2.1']
assert sorted(POINTS) == sorted(FDP_FROM_IBUG) and len(POINTS) == 28


def predictor_path(given):
    if given:
        return given
    try:
        import face_recognition_models
        return face_recognition_models.pose_predictor_model_location()
    except Exception:  # old package imports pkg_resources, which may be absent
        import importlib.util
        spec = importlib.util.find_spec('face_recognition_models')
        if spec is None or not spec.submodule_search_locations:
            raise
        base = list(spec.submodule_search_locations)[0]
        return os.path.join(base, 'models', 'shape_predictor_68_face_landmarks.dat')


def to_fdp(shape68):
    """shape68: 68x2 array -> {fdp: [x, y]}"""
    return {k: shape68[idx].mean(axis=0).tolist() for k, idx in FDP_FROM_IBUG.items()}


def score(pred, truth):
    """pred: {fdp: [x, y]} or None; truth: parsed NNN_front.json.
    Returns (nme, {fdp: error}) over the 28 points that the truth has and does not
    mark hidden/uncertain."""
    pts = truth['points']
    skip = set(truth.get('hidden', [])) | set(truth.get('uncertain', []))
    norm = float(np.hypot(*(np.array(pts['3.5']) - np.array(pts['3.6']))))
    errs = {}
    for k in POINTS:
        if k not in pts or k in skip:
            continue
        p = None if pred is None else pred.get(k)
        if p is None or len(p) != 2 or not all(np.isfinite(p)):
            errs[k] = 1.0
        else:
            errs[k] = float(np.hypot(p[0] - pts[k][0], p[1] - pts[k][1]) / norm)
    return (float(np.mean(list(errs.values()))) if errs else float('nan')), errs


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default_faces = os.path.normpath(os.path.join(here, '..', '..', '..', 'shared', 'reference', 'faces'))
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--faces', default=default_faces,
                    help='faces folder (default: ../shared/reference/faces beside the repository)')
    ap.add_argument('--json', help='write per-person, per-point errors and predictions here')
    ap.add_argument('--predictor', help='shape_predictor_68_face_landmarks.dat (default: from face-recognition-models)')
    ap.add_argument('--sets', nargs='+', default=SETS)
    args = ap.parse_args()

    import dlib
    detector = dlib.get_frontal_face_detector()
    sp_path = predictor_path(args.predictor)
    predictor = dlib.shape_predictor(sp_path)
    print(f'dlib {dlib.__version__}, predictor {sp_path}', file=sys.stderr)

    rows, out = [], {'dlib_version': dlib.__version__, 'predictor': os.path.basename(sp_path),
                     'detector': 'HOG frontal, upsample 1, largest face',
                     'mapping': FDP_FROM_IBUG, 'points': POINTS, 'sets': {}}
    walls, cpus = [], []
    for s in args.sets:
        out['sets'][s] = {'people': {}}
        for tf in sorted(glob.glob(os.path.join(args.faces, s, 'truth', '*_front.json'))):
            person = os.path.basename(tf).split('_')[0]
            truth = json.load(open(tf))
            img = np.asarray(Image.open(os.path.join(args.faces, s, f'{person}_03.jpg')).convert('RGB'))
            w0, c0 = time.perf_counter(), time.process_time()
            dets = detector(img, 1)
            shape68 = None
            if len(dets):
                r = max(dets, key=lambda d: d.width() * d.height())
                sh = predictor(img, r)
                shape68 = np.array([[sh.part(i).x, sh.part(i).y] for i in range(68)], float)
            w1, c1 = time.perf_counter(), time.process_time()
            walls.append(w1 - w0)
            cpus.append(c1 - c0)
            pred = to_fdp(shape68) if shape68 is not None else None
            nme, errs = score(pred, truth)
            rows.append((s, person, nme, len(errs), len(dets)))
            out['sets'][s]['people'][person] = {
                'nme': nme, 'faces_found': len(dets), 'errors': errs,
                'pred': pred, 'ibug68': None if shape68 is None else shape68.tolist(),
                'wall_s': w1 - w0, 'cpu_s': c1 - c0}

    print(f'{"person":>6} {"set":<16} {"NME":>7} {"pts":>4} {"faces":>5}')
    for s, person, nme, n, nf in rows:
        print(f'{person:>6} {s:<16} {nme:7.4f} {n:4d} {nf:5d}')
    print()
    for s in args.sets:
        people = out['sets'][s]['people']
        v = [p['nme'] for p in people.values()]
        if not v:
            print(f'{s}: no people found')
            continue
        mean, med = statistics.mean(v), statistics.median(v)
        out['sets'][s].update(mean=mean, median=med, n=len(v))
        per_point = {k: statistics.mean(p['errors'][k] for p in people.values() if k in p['errors'])
                     for k in POINTS}
        out['sets'][s]['per_point_mean'] = per_point
        print(f'{s}: n={len(v)} mean NME {mean:.4f} median {med:.4f}')
        print('  per point: ' + ' '.join(f'{k}={e:.3f}' for k, e in per_point.items()))
    h, w = img.shape[:2]
    timing = {'photos': len(walls), 'size': f'{w}x{h}',
              'wall_s_mean': statistics.mean(walls), 'wall_s_median': statistics.median(walls),
              'cpu_s_mean': statistics.mean(cpus), 'cpu_s_median': statistics.median(cpus)}
    out['timing'] = timing
    print(f'\ndetection + landmarks on {len(walls)} photos ({w}x{h}): '
          f'wall {timing["wall_s_mean"]:.3f} s/photo (median {timing["wall_s_median"]:.3f}), '
          f'CPU {timing["cpu_s_mean"]:.3f} s/photo (median {timing["cpu_s_median"]:.3f})')
    if args.json:
        with open(args.json, 'w') as f:
            json.dump(out, f, indent=1)


if __name__ == '__main__':
    main()
