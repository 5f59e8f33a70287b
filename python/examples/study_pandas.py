"""Runs the point-robot study into pandas and prints paired tests of each
scheme against GRD: per space and metric, the median difference and the
Wilcoxon signed-rank p-value over trials (scipy), and McNemar's exact test
on success.

    python study_pandas.py --trials 200 --seed 2018
"""

import argparse

import pandas as pd
from scipy import stats

import intent_disambiguation as idis

METRICS = ["onset", "total_assistance", "accuracy"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=2018)
    ap.add_argument("--spaces", default="r2,r3,se2,se3")
    a = ap.parse_args()
    r = idis.run_study(trials=a.trials, seed=a.seed, spaces=a.spaces.split(","))
    df: pd.DataFrame = r.frame
    print(f"{len(df)} runs: {df['space'].nunique()} spaces x {a.trials} trials x "
          f"{df['scheme'].nunique()} conditions")
    rows = []
    for space, g in df.groupby("space", sort=False):
        wide = g.pivot(index="trial", columns="scheme")
        for scheme in [s for s in g["scheme"].unique() if s != "GRD"]:
            for metric in METRICS:
                d = wide[metric][scheme] - wide[metric]["GRD"]
                p = stats.wilcoxon(d, zero_method="zsplit").pvalue if (d != 0).any() else 1.0
                rows.append((space, scheme, metric, d.median(), p))
            a_ok, b_ok = wide["reached"][scheme], wide["reached"]["GRD"]
            only_scheme, only_grd = int((a_ok & ~b_ok).sum()), int((~a_ok & b_ok).sum())
            n = only_scheme + only_grd
            p = stats.binomtest(only_scheme, n, 0.5).pvalue if n else 1.0
            rows.append((space, scheme, "success", (a_ok.mean() - b_ok.mean()), p))
    out = pd.DataFrame(rows, columns=["space", "scheme", "metric", "difference vs GRD", "p"])
    with pd.option_context("display.width", 120, "display.max_rows", None):
        print(out.to_string(index=False, float_format=lambda x: f"{x:.4g}"))


if __name__ == "__main__":
    main()
