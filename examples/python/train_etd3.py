"""Train E-TD3 (or TD3, TD3-PCA) on a small configuration and evaluate it.

    python examples/python/train_etd3.py --episodes 50 --out runs/example-etd3
    python examples/python/train_etd3.py --algo td3 --seed 1 --out runs/example-td3
    python examples/python/train_etd3.py --config configs/paper.yaml --episodes 500 --out runs/paper

Trains with uavrelay.train (the C++ training loop of docs/training.md), which
writes the run folder (episodes.csv, run.json, checkpoint.bin); then loads the
trained agent, evaluates its greedy policy against the scenario oracle
(uavrelay.Agent.evaluate) and writes the learning curve to
OUT/learning_curve.png. --set KEY=VALUE overrides configuration keys
(docs/config.md), e.g. --set env.grid.cells=8 for a run of seconds.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import uavrelay

DEFAULT_CONFIG = Path(__file__).resolve().parents[2] / "configs" / "quick.yaml"


def plot_history(history, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(history["episode"], history["return"], alpha=0.4, label="training return")
    ax.plot(history["episode"], history["return"].rolling(10, min_periods=1).mean(),
            label="10-episode average")
    evals = history.dropna(subset=["eval_return"])
    ax.plot(evals["episode"], evals["eval_return"], "o-", label="greedy evaluation")
    ax.set_xlabel("episode")
    ax.set_ylabel("return")
    ax.set_title(f"{history.attrs['algorithm']}, seed {history.attrs['seed']}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(DEFAULT_CONFIG),
                        help="YAML configuration (default: configs/quick.yaml)")
    parser.add_argument("--algo", default="etd3", choices=uavrelay.ALGORITHMS)
    parser.add_argument("--episodes", type=int, default=None,
                        help="training episodes (default: the config's train.episodes)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE", help="override a configuration key (repeatable)")
    parser.add_argument("--eval-episodes", type=int, default=3)
    parser.add_argument("--out", required=True, help="the run folder (must not hold a run)")
    args = parser.parse_args(argv)

    try:
        config = uavrelay.load_config(args.config, overrides=args.overrides)
        history = uavrelay.train(config, algo=args.algo, seed=args.seed,
                                 episodes=args.episodes, out=args.out, progress="lines")
        agent = uavrelay.Agent.load(args.out)
        results = agent.evaluate(episodes=args.eval_episodes)
    except ValueError as e:
        print(f"train_etd3.py: {e}", file=sys.stderr)
        return 2
    except uavrelay.Error as e:
        print(f"train_etd3.py: {e}", file=sys.stderr)
        return 1

    last = history.iloc[-1]
    print(f"trained {args.algo} (seed {args.seed}) for {len(history)} episodes in "
          f"{last['wall_time_s']:.1f} s; last return {last['return']:.3f}, "
          f"weakest user {last['min_user_power_dbm']:.1f} dBm")
    a = results.attrs
    print(f"evaluation over {a['episodes']} episodes: return {a['mean_return']:.3f}, "
          f"{a['mean_oracle_fraction']:.1%} of the oracle's hover reward, "
          f"weakest user {a['mean_min_power_gap_db']:.1f} dB below the oracle's position")
    png = Path(args.out) / "learning_curve.png"
    plot_history(history, png)
    print(f"wrote {args.out} (episodes.csv, run.json, checkpoint.bin, {png.name})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
