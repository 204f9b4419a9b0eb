"""``uavrelay evaluate``: a trained run against the scenario oracle and the
baselines (uavrelay.evaluate), as text or JSON."""
from __future__ import annotations

import math

from .common import INT, check_at_least


def add_parser(sub):
    ev = sub.add_parser("evaluate", help="evaluate a trained run against the scenario oracle",
                        description="Episodes of a trained policy without exploration noise: "
                                    "reward, final positions and the fraction of the scenario "
                                    "oracle's value.")
    ev.add_argument("--run", required=True, metavar="DIR|FILE",
                    help="a run folder or a checkpoint file")
    ev.add_argument("--episodes", type=INT, default=10, help="default 10")
    ev.add_argument("--redraw", action="store_true",
                    help="draw new users and BS for every episode (env.scenario.redraw: "
                         "per_episode), for a run trained on one scenario (per_run)")
    ev.add_argument("--no-oracle", action="store_true", help="skip the oracle's grid search")
    ev.add_argument("--json", action="store_true", help="print JSON instead of text")
    ev.set_defaults(func=run)


def _num(v):
    """A summary value for text: None (not finite) as NaN."""
    return math.nan if v is None else v


def _finite(v):
    return v is not None and math.isfinite(v)


def _episode_line(e, oracle):
    where = "; ".join(f"UAV {i} at ({_num(x):.0f}, {_num(y):.0f}, {_num(z):.0f}) m"
                      for i, (x, y, z) in enumerate(e["final_uavs"]))
    line = (f"episode {e['episode']} (seed {e['seed']}): return "
            f"{_num(e['return']):.3f}, {where}, min user power "
            f"{_num(e['min_user_power_dbm']):.1f} dBm")
    if oracle:
        if _finite(e["oracle_fraction"]):
            line += f"; {100 * e['oracle_fraction']:.1f}% of the oracle's hover reward "
        else:  # the fraction is defined for a positive oracle value only
            line += "; no fraction of the oracle's hover reward (it is <= 0) "
        line += (f"({_num(e['final_hover_reward']):.3f} / "
                 f"{_num(e['oracle_hover_reward']):.3f}), "
                 f"min power gap {_num(e['min_power_gap_db']):.1f} dB")
    return line


def scenario_note(doc):
    """What the header says of the episodes' scenarios (None: the run redraws per episode)."""
    n = len(doc["episodes"])
    if doc["redraw"]:
        return (f"{n} scenarios redrawn per episode (env.scenario.redraw: per_episode for this "
                "evaluation; the run trained with per_run)"
                if doc["scenario_redraw"] == "per_run" else None)
    if doc["scenario_redraw"] != "per_run":
        return None
    if doc["uav_start"] == "above_bs":
        return (f"the run's one scenario (env.scenario.redraw: per_run) and a start above the BS: "
                f"the {n} seeds give the same episode; --redraw evaluates {n} different "
                "scenarios")
    return (f"the run's one scenario (env.scenario.redraw: per_run): the {n} seeds differ in "
            f"the UAV start only; --redraw evaluates {n} different scenarios")


def print_text(doc):
    """The text form of an evaluation summary (uavrelay.evaluate's dict)."""
    oracle, s = doc["oracle"], doc["summary"]
    note = scenario_note(doc)
    print(f"{doc['algorithm']} (seed {doc['seed']}) after {doc['episodes_trained']} episodes, "
          f"from {doc['checkpoint']}" + (f"; {note}" if note else ""))
    for e in doc["episodes"]:
        print(_episode_line(e, oracle))
    line = f"mean return {_num(s['mean_return']):.3f} over {len(doc['episodes'])} episodes"
    if oracle:
        fraction = s["mean_oracle_fraction"]
        line += (f"; mean fraction of the oracle's value "
                 f"{fraction:.3f}" if _finite(fraction) else
                 "; mean fraction of the oracle's value n/a (oracle hover reward <= 0)")
        line += f", mean min power gap {_num(s['mean_min_power_gap_db']):.1f} dB"
    print(line)
    if oracle:
        b = s["baselines"]
        flight = s["oracle_flight_fraction"]
        print(f"greedy return {_num(s['mean_return']):.3f} against random "
              f"{_num(b['random']['return']):.3f}, hover {_num(b['hover']['return']):.3f}, "
              f"oracle flight {_num(b['oracle_flight']['return']):.3f}: "
              + (f"{100 * flight:.1f}% of the oracle flight" if _finite(flight)
                 else "no fraction of the oracle flight (its return is <= 0)"))


def run(args) -> int:
    import json

    import uavrelay

    check_at_least("--episodes", args.episodes, 1)
    doc = uavrelay.evaluate(args.run, episodes=args.episodes, oracle=not args.no_oracle,
                            redraw=args.redraw)
    if args.json:
        print(json.dumps(doc, indent=2, allow_nan=False))
    else:
        print_text(doc)
    return 0
