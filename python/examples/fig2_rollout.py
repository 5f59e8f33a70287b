"""Redraws the paper's Fig. 2 from SharedControlEnv rollouts: one R2
trial under every mode-selection scheme, the study's user (PaperUser)
driving, the robot's paths toward the goals, and the probability of the
intended goal over time.

    python fig2_rollout.py --seed 3 --trial 0 --out fig2.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from intent_disambiguation.env import PaperUser, SharedControlEnv  # noqa: E402

COLOURS = {"GRD": "black", "ENT": "#c81e1e", "KL": "#1e3cc8", "HEU": "#148c28", "ADA": "#8c32aa"}


def rollout(condition, seed, trial):
    env = SharedControlEnv("r2", condition=condition)
    obs, info = env.reset(seed=seed, options={"trial": trial})
    user = PaperUser(env)
    intended = info["intended_goal"]
    path, belief = [obs["pose"].copy()], [obs["distribution"][intended]]
    while True:
        obs, _, terminated, truncated, info = env.step(user(obs))
        path.append(obs["pose"].copy())
        belief.append(obs["distribution"][intended])
        if terminated or truncated:
            break
    return env.unwrapped.trial, info, path, belief


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--trial", type=int, default=0)
    ap.add_argument("--out", default="fig2.png")
    a = ap.parse_args()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 5))
    for c, colour in COLOURS.items():
        trial, info, path, belief = rollout(c, a.seed, a.trial)
        m = info["metrics"]
        label = f"{c} ({'reached' if m['reached'] else 'not reached'}, {m['steps']} steps)"
        ax.plot([p[0] for p in path], [p[1] for p in path], color=colour, label=label)
        bx.plot([i * trial.dt for i in range(len(belief))], belief, color=colour, label=c)
    goals = trial.goals
    for i, g in enumerate(goals):
        star = i == info["intended_goal"]
        ax.plot(g[0], g[1], "*" if star else "o", ms=16 if star else 9, color="goldenrod" if star else "grey")
    ax.plot(path[0][0], path[0][1], "ks", ms=7)
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal",
           title=f"R2 trial {a.trial} (seed {a.seed}): {len(goals)} goals")
    ax.legend(fontsize=8)
    bx.set(xlabel="time (s)", ylabel="p(intended goal)", ylim=(0, 1), title="Belief in the intended goal")
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
