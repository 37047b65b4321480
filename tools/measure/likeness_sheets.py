#!/usr/bin/env python3
"""Contact sheets for docs/img from a likeness run (issue #17, item 7).

For each person: the real three-quarter photo beside the model's three-quarter
render, and the real smile beside the rendered smile; and a turn of the head
from -90 to +90 degrees, rendered with `mimic render` from models built with
`mimic build`. A measuring/documentation tool (needs Pillow), not part of the
product.

    python3 tools/measure/likeness_sheets.py --set ../shared/reference/faces/london_frll_dev \
        --renders LIKENESS_OUT --mimic target/release/mimic --ids 066,067,081,090,094,101 \
        --out docs/img
"""
import argparse, os, subprocess, tempfile
from PIL import Image

TILE = 256


def tile(path, crop_to_face=False):
    im = Image.open(path).convert('RGB')
    if crop_to_face:
        # The studio photos are 1350 px square with the head in the middle.
        w, h = im.size
        im = im.crop((int(0.18 * w), int(0.08 * h), int(0.82 * w), int(0.72 * h)))
    im.thumbnail((TILE, TILE))
    out = Image.new('RGB', (TILE, TILE), (32, 34, 40))
    out.paste(im, ((TILE - im.width) // 2, (TILE - im.height) // 2))
    return out


def sheet(rows, path):
    cols = max(len(r) for r in rows)
    out = Image.new('RGB', (cols * TILE, len(rows) * TILE), (32, 34, 40))
    for y, row in enumerate(rows):
        for x, im in enumerate(row):
            out.paste(im, (x * TILE, y * TILE))
    out.save(path, optimize=True)
    print('wrote', path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--set', required=True)
    ap.add_argument('--renders', required=True, help='likeness.py --out folder')
    ap.add_argument('--mimic', required=True)
    ap.add_argument('--ids', required=True)
    ap.add_argument('--turn-ids', help='people for the turn (default: the first two)')
    ap.add_argument('--out', required=True)
    a = ap.parse_args()
    ids = a.ids.split(',')
    rows = []
    for i in ids:
        rows.append([
            tile(os.path.join(a.set, f'{i}_04.jpg'), True),
            tile(os.path.join(a.renders, f'{i}_3q.png')),
            tile(os.path.join(a.set, f'{i}_08.jpg'), True),
            tile(os.path.join(a.renders, f'{i}_smile.png')),
        ])
    sheet(rows, os.path.join(a.out, 'likeness_dev_sheet.png'))
    turn_ids = (a.turn_ids or ','.join(ids[:2])).split(',')
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in turn_ids:
            model = os.path.join(tmp, i)
            subprocess.run([a.mimic, 'build', '--front', os.path.join(a.set, f'{i}_03.jpg'),
                            '--profile', os.path.join(a.set, f'{i}_05.jpg'), '--out', model],
                           check=True, capture_output=True)
            row = []
            for yaw in range(-90, 91, 30):
                png = os.path.join(tmp, f'{i}_{yaw}.png')
                subprocess.run([a.mimic, 'render', '--model', model, '--mode', 'textured',
                                '--yaw', str(yaw), '--size', f'{TILE}x{TILE}', '--out', png],
                               check=True, capture_output=True)
                row.append(tile(png))
            rows.append(row)
    sheet(rows, os.path.join(a.out, 'head_turn.png'))


if __name__ == '__main__':
    main()
