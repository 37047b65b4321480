"""Builds the statistical shape models of the encoder's plausibility check
(src/encoder/shape_model.json) from the truth files of the TUNING set only
(../shared/reference/faces/london_frll/truth, 12 people; CC BY 4.0, Face
Research Lab London Set, DeBruine & Jones 2017): per view, the mean shape after
a similarity (Procrustes) alignment, in units of the view's normaliser (pupil
distance frontally, nasion 9.12 to chin 2.1 in profile), and the first
principal modes of the people's deviation from it, scaled by their standard
deviation. Points listed as hidden or uncertain in a truth file are left out of
that file's shape; a point missing from more than a third of the people is not
in the model.

    python tools/measure/shape_model.py --shared ../shared --out src/encoder/shape_model.json
"""
import argparse, glob, json, os
import numpy as np

MODES = 4


def similarity(src, dst):
    """Least-squares similarity taking src (n x 2) onto dst."""
    ms, md = src.mean(0), dst.mean(0)
    a, b = src - ms, dst - md
    den = (a ** 2).sum()
    c = (a * b).sum() / den
    s = (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]).sum() / den
    R = np.array([[c, -s], [s, c]])
    return lambda p: (p - ms) @ R.T + md


def build(files, norm_ids):
    shapes = []
    for f in files:
        t = json.load(open(f))
        skip = set(t.get('hidden', [])) | set(t.get('uncertain', []))
        shapes.append({k: np.array(v, float) for k, v in t['points'].items() if k not in skip})
    counts = {}
    for s in shapes:
        for k in s:
            counts[k] = counts.get(k, 0) + 1
    ids = sorted([k for k, c in counts.items() if c >= len(shapes) * 2 / 3],
                 key=lambda k: tuple(int(x) if x.isdigit() else 99 for x in k.split('.')))
    # normalise each shape: normaliser distance 1, centred
    norm = []
    for s in shapes:
        d = np.linalg.norm(s[norm_ids[0]] - s[norm_ids[1]])
        norm.append({k: v / d for k, v in s.items()})
    mean = {k: np.mean([s[k] for s in norm if k in s], 0) for k in ids}
    for _ in range(10):
        aligned = []
        for s in norm:
            common = [k for k in ids if k in s]
            T = similarity(np.array([s[k] for k in common]), np.array([mean[k] for k in common]))
            aligned.append({k: T(s[k][None])[0] for k in common})
        mean = {k: np.mean([a[k] for a in aligned if k in a], 0) for k in ids}
        c = np.mean([mean[k] for k in ids], 0)
        mean = {k: v - c for k, v in mean.items()}
        d = np.linalg.norm(mean[norm_ids[0]] - mean[norm_ids[1]])
        mean = {k: v / d for k, v in mean.items()}
    X = np.array([np.concatenate([(a.get(k, mean[k]) - mean[k]) for k in ids]) for a in aligned])
    U, S, Vt = np.linalg.svd(X, full_matrices=False)
    sd = S / np.sqrt(len(X))
    modes = [(Vt[i] * sd[i]).reshape(-1, 2) for i in range(MODES)]
    return dict(normaliser=norm_ids, ids=ids,
                mean=[[round(float(v), 5) for v in mean[k]] for k in ids],
                modes=[[[round(float(v), 5) for v in p] for p in m] for m in modes],
                people=len(shapes))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--shared', default='../shared')
    ap.add_argument('--out', required=True)
    a = ap.parse_args()
    truth = os.path.join(a.shared, 'reference/faces/london_frll/truth')
    model = {
        'source': 'tools/measure/shape_model.py from the 12 truth files of london_frll '
                  '(Face Research Lab London Set, DeBruine & Jones 2017, CC BY 4.0)',
        'front': build(sorted(glob.glob(f'{truth}/*_front.json')), ['3.5', '3.6']),
        'profile': build(sorted(glob.glob(f'{truth}/*_profile.json')), ['9.12', '2.1']),
    }
    json.dump(model, open(a.out, 'w'), indent=1)


if __name__ == '__main__':
    main()
