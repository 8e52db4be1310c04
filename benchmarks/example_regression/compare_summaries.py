#!/usr/bin/env python3
"""Compares the summary.json of every example in two run_examples.sh folders, number by number.

    python3 benchmarks/example_regression/compare_summaries.py BEFORE AFTER

Prints, per example, the largest relative difference over every numeric field (and the field), and
the text fields that differ. Timings, dates, hashes and resource estimates are left out: they are
not results. Exit 0 always: it reports, it does not judge.
"""
import json
import os
import re
import sys

NOT_RESULTS = re.compile(
    r'(step_ns|synthesis_s|solve_s|fit_time_s|evaluation_time_s|wall|elapsed|seconds|per_second|created|sha256'
    r'|job_file|cpu|timing|threads|resources|version|linear_solver_time|total_time|_ms$)', re.I)


def leaves(x, path=''):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from leaves(v, path + '/' + k)
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from leaves(v, f'{path}[{i}]')
    else:
        yield path, x


def main(before, after):
    for name in sorted(os.listdir(before)):
        b = os.path.join(before, name, 'summary.json')
        a = os.path.join(after, name, 'summary.json')
        if not os.path.isfile(b):
            continue
        if not os.path.isfile(a):
            print(f'{name}: no summary.json after')
            continue
        old, new = dict(leaves(json.load(open(b)))), dict(leaves(json.load(open(a))))
        worst, where, texts = 0.0, '', []
        for key, v in old.items():
            if NOT_RESULTS.search(key) or key not in new:
                continue
            w = new[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not isinstance(w, (int, float)):
                if v != w:
                    texts.append(key)
                continue
            if v != w:
                d = abs(v - w) / max(abs(v), abs(w))
                if d > worst:
                    worst, where = d, f'{key} ({v} -> {w})'
        gone = [k for k in old if k not in new and not NOT_RESULTS.search(k)]
        line = f'{name}: largest relative difference {worst:.2e}' + (f' at {where}' if where else '')
        if texts:
            line += f'; {len(texts)} text fields differ, e.g. {texts[0]}'
        if gone:
            line += f'; {len(gone)} fields gone, e.g. {gone[0]}'
        print(line)


if __name__ == '__main__':
    main(sys.argv[1], sys.argv[2])
