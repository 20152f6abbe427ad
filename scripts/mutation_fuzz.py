#!/usr/bin/env python3
"""Single-token mutation fuzz of the program's JSON inputs: no crash, hang or internal error.

    scripts/mutation_fuzz.py BAFFLEBENCH [--count 500] [--timeout 10] [--seed 1]

For each target (a scene file, and each of experiments/catalog.json, fidelity.json and
tradeoff/ladders.json) it makes --count copies with one token changed (a number, string, literal
or bracket replaced, deleted or repeated) and runs the command that reads it:
- the scene: `bafflebench scene FILE --out OUT --threads 1`;
- an experiments file: a copy of experiments/ with the mutated file, named by
  $BAFFLEBENCH_EXPERIMENTS_DIR, read by `list --json` and `sweep --set quick --dry-run`
  (the ladders by `tradeoff --list`).
Each run is one of: ok (exit 0), refused (exit 1 or 2: a user error, the program's answer to bad
input), internal (exit 3, "internal error", or "terminate called"), crash (killed by a signal),
hang (past --timeout seconds). It prints the counts per target and exits 1 if any run was
internal, crash or hang (a scene that is valid and simply runs longer than the timeout counts as
a hang: the scene targets are small enough that a valid one ends well inside it).
"""
import argparse
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?|true|false|null|[{}\[\]:,]')
REPLACEMENTS = ['0', '-1', '1e400', '-1e400', '1e-300', '1e20', 'nan', '""', '"x"', 'null', 'true',
                '[]', '{}', '{', '[', '}', ']', ',', ':', '0.5', '3', '-0', '"quick"', '1e308']


def mutate(text, rng):
    toks = [m for m in TOKEN.finditer(text)]
    t = rng.choice(toks)
    kind = rng.random()
    if kind < 0.15:
        new = ''                      # delete
    elif kind < 0.25:
        new = t.group(0) * 2          # repeat
    else:
        new = rng.choice(REPLACEMENTS)
    return text[:t.start()] + new + text[t.end():], f'{t.group(0)!r} -> {new!r} at {t.start()}'


def classify(cmd, env, timeout):
    try:
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return 'hang', ''
    err = p.stderr + p.stdout
    if p.returncode < 0:
        return 'crash', err[-300:]
    if p.returncode == 3 or 'internal error' in err or 'terminate called' in err:
        return 'internal', err[-300:]
    if p.returncode == 0:
        return 'ok', ''
    if p.returncode in (1, 2):
        return 'refused', ''
    return 'crash', f'exit {p.returncode}: ' + err[-300:]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('binary')
    ap.add_argument('--count', type=int, default=500)
    ap.add_argument('--timeout', type=float, default=10)
    ap.add_argument('--seed', type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix='bb_fuzz_')
    bad = []
    totals = {}
    try:
        targets = [('scene', os.path.join(ROOT, 'engine/scenes/two_spheres_impact.json'))]
        for f in ('catalog.json', 'fidelity.json', 'tradeoff/ladders.json'):
            targets.append(('experiments', f))
        for kind, target in targets:
            counts = {k: 0 for k in ('ok', 'refused', 'internal', 'crash', 'hang')}
            src = target if kind == 'scene' else os.path.join(ROOT, 'experiments', target)
            text = open(src, encoding='utf-8').read()
            # Run 0 is the file as it is: it must pass, or every "refused" below means nothing.
            for i in range(a.count + 1):
                mutated, what = (text, 'unmutated') if i == 0 else mutate(text, rng)
                env = dict(os.environ)
                if kind == 'scene':
                    f = os.path.join(work, 'scene.json')
                    open(f, 'w', encoding='utf-8').write(mutated)
                    cmds = [[a.binary, 'scene', f, '--out', os.path.join(work, 'out.h5'),
                             '--threads', '1']]
                else:
                    exp = os.path.join(work, 'experiments')
                    shutil.rmtree(exp, ignore_errors=True)
                    shutil.copytree(os.path.join(ROOT, 'experiments'), exp,
                                    ignore=shutil.ignore_patterns('src', 'metrics'))
                    open(os.path.join(exp, target), 'w', encoding='utf-8').write(mutated)
                    env['BAFFLEBENCH_EXPERIMENTS_DIR'] = exp
                    cmds = [[a.binary, 'list', '--json'],
                            [a.binary, 'sweep', '--set', 'quick', '--fidelity', 'quick',
                             '--dry-run', '--out', os.path.join(work, 'results')]]
                    if target.startswith('tradeoff/'):  # the ladders are read by tradeoff alone
                        cmds = [[a.binary, 'tradeoff', '--list', '--out',
                                 os.path.join(work, 'trade')]]
                worst = 'ok'
                rank = ['ok', 'refused', 'internal', 'crash', 'hang']
                for cmd in cmds:
                    verdict, detail = classify(cmd, env, a.timeout)
                    if rank.index(verdict) > rank.index(worst):
                        worst = verdict
                    if verdict in ('internal', 'crash', 'hang'):
                        bad.append(f'{target}: {what}: {verdict} in {cmd[1]}: {detail.strip()}')
                if i == 0:
                    if worst != 'ok':
                        print(f'{target}: the unmutated file does not pass: {worst}', flush=True)
                        return 2
                    continue
                counts[worst] += 1
            totals[target] = counts
            print(f'{os.path.relpath(src, ROOT)}: ' +
                  ', '.join(f'{v} {k}' for k, v in counts.items()), flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for b in bad[:40]:
        print('  ' + b)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
