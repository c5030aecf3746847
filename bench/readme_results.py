#!/usr/bin/env python3
"""README's "Results in brief" table from bench/real_accuracy.sh's results (results.jsonl): the seen
error of each scene at defaults and in the other configurations, the defaults' wall time, the
largest |bias| and the equal-time path tracer's errors. Called by real_accuracy.sh --write-docs."""
import json
import sys

NAMES = {'cornell-original': 'CornellBox-Original', 'cornell-sphere': 'CornellBox-Sphere', 'mori-knob': 'Mori knob',
         'sponza': 'Sponza, sky + sun', 'sibenik': 'Sibenik, sky + sun', 'furnished-room': 'furnished room (generated)'}
COLUMNS = [('direct photons', '`--direct photons`'), ('pilot radius', '`--radius-rule pilot`'),
           ('no contact split', '`--no-contact-split`'), ('moment fit', '`--moment-fit`')]


def main(results, readme):
    by = {}
    for line in open(results):
        d = json.loads(line)
        scene, run = d['label'].split(': ')
        by.setdefault(scene, {})[run] = d
    if not all('defaults' in v and all(c in v for c, _ in COLUMNS) for v in by.values()):
        sys.exit("readme_results.py: README's table needs the defaults and the " +
                 ", ".join(c for c, _ in COLUMNS) + " configurations")
    pct = lambda d: f"{100 * d['all']['seen']:.1f}%"
    rows = [f"| {NAMES.get(k, k)} | **{pct(v['defaults'])}** | " + ' | '.join(pct(v[c]) for c, _ in COLUMNS) +
            f" | {v['defaults']['wall_seconds']:.1f} |" for k, v in by.items()]
    pt = ', '.join(f"{100 * v['defaults']['all']['path_tracer']:.1f}" for v in by.values())
    bias = max(abs(v['defaults']['all']['bias']) for v in by.values())
    # Where the discs, which share their photons between vertices, read less than the path tracer.
    lose = [NAMES.get(k, k) for k, v in by.items() if v['defaults']['all']['seen'] >= v['defaults']['all']['path_tracer']]
    wins = f"the discs, which share their photons between vertices, read less on {len(by) - len(lose)} of the {len(by)} scenes" + \
        (f", all but {', '.join(lose)}" if lose else "") + ".\n\n"
    table = ("| scene | defaults | " + ' | '.join(h for _, h in COLUMNS) + " | wall s (defaults) |\n|" +
             "---|" * (len(COLUMNS) + 3) + "\n" +
             '\n'.join(rows) +
             f"\n\nThe bias is within ±{100 * bias:.1f}% everywhere. At the same vertices and wall time the reference path\n"
             f"tracer itself reads {pt}%: {wins}")
    s = open(readme).read()
    i = s.index("| scene | defaults | `--direct photons` |")
    j = s.index("- **Exact scenes**", i)
    open(readme, 'w').write(s[:i] + table + s[j:])


if __name__ == '__main__':
    main(sys.argv[1], sys.argv[2])
