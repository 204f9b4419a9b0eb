"""``uavrelay benchmark``: a trained run on benchmark suites against the oracle and
the baselines (uavrelay.benchmark), or ``--build-suite`` to write a suite."""
from __future__ import annotations

from .common import INT, SEED, UsageError, add_config_args, check_at_least, floats


def add_parser(sub):
    b = sub.add_parser("benchmark", help="a trained run on fixed suites of scenarios",
                       description="Greedy episodes of a trained policy on the scenarios of "
                                   "one or more suites: the share within 3 dB of the oracle's "
                                   "weakest-user power, the median and 90th-percentile gap, "
                                   "the share worse than hovering, the return over the oracle "
                                   "flight's and the decision time (docs/generalisation.md). "
                                   "With --build-suite, draw a suite and store the oracle's "
                                   "answers instead; a configuration with moving users, "
                                   "several relays or noisy user positions builds a suite of "
                                   "that setting, with its baselines.")
    b.add_argument("run", nargs="*", metavar="RUN",
                   help="a run folder or a checkpoint file; several (e.g. one per training "
                        "seed) add a table of the mean and 95%% t-interval over runs")
    b.add_argument("--suite", action="append", default=[], metavar="NAME|PATH",
                   help="a shipped suite's name or a suite file (repeatable)")
    b.add_argument("--baseline", metavar="RUN", help="another run flown on the same scenarios "
                                                     "(e.g. a policy trained on one scenario)")
    b.add_argument("--per-relay", choices=("team", "cell", "group"), metavar="VIEW",
                   help="fly each RUN (trained with one relay) on every relay of the suite's "
                        "team, from each relay's own view: 'team' (every user, the team's "
                        "power), 'cell' (the users nearest the relay) or 'group' (the relay's "
                        "group of a k-means split of the users); uavrelay.PerRelayPolicy")
    b.add_argument("--no-shield", action="store_true",
                   help="with --per-relay: fly the relays' actions as they are, without the "
                        "separation shield (uavrelay.shield), so the environment holds moves "
                        "that would break env.uavs.min_separation_m")
    b.add_argument("--json", metavar="PATH", help="write the results (JSON) to PATH")
    b.add_argument("--plot", metavar="PATH", help="write the CDF plot of the gaps (PNG)")
    g = b.add_argument_group("building a suite")
    g.add_argument("--build-suite", metavar="NAME", help="build the suite NAME into --out")
    add_config_args(g)
    g.add_argument("--count", type=INT, default=30, help="scenarios (default 30)")
    g.add_argument("--first-seed", type=SEED, default=0,
                   help="reset seed of scenario 0; scenario i has first-seed + i (default 0)")
    g.add_argument("--terrain-seed", type=SEED, action="append", default=[], metavar="S",
                   help="synthetic terrain seed of the scenarios, cycled (repeatable)")
    g.add_argument("--dem-center", action="append", default=[], metavar="X,Y",
                   help="a tile of the configured DEM centred at X,Y, cycled (repeatable)")
    g.add_argument("--description", default="", help="the suite's description")
    g.add_argument("--out", metavar="PATH", help="the suite file to write (.json or .json.gz)")
    b.set_defaults(func=run)


def _build(args):
    from ..benchmark import build_suite
    from ..benchmark.build import terrain_refs
    from .common import config_from_args

    if args.run or args.suite or args.baseline:
        raise UsageError("uavrelay benchmark: error: --build-suite takes no RUN, --suite or "
                         "--baseline")
    if not args.out:
        raise UsageError("uavrelay benchmark: error: --build-suite needs --out PATH")
    check_at_least("--count", args.count, 1)
    check_at_least("--first-seed", args.first_seed, 0)
    cfg = config_from_args(args)
    centers = [floats(c, 2, "--dem-center") for c in args.dem_center]
    doc = build_suite(args.build_suite, cfg, count=args.count, first_seed=args.first_seed,
                      terrains=terrain_refs(cfg, args.terrain_seed, centers) or None,
                      description=args.description, out=args.out)
    print(f"suite {doc['name']}: {len(doc['scenarios'])} scenarios written to {doc['path']} "
          f"(setting {doc['setting']})")
    return 0


def run(args) -> int:
    import json

    if args.build_suite:
        return _build(args)
    if args.config or args.overrides or args.terrain_seed or args.dem_center or args.out:
        raise UsageError("uavrelay benchmark: error: --config, --set, --terrain-seed, "
                         "--dem-center and --out apply to --build-suite only")
    if not args.run:
        raise UsageError("uavrelay benchmark: error: give a RUN (or --build-suite NAME)")
    if not args.suite:
        raise UsageError("uavrelay benchmark: error: give at least one --suite NAME|PATH")
    from .. import benchmark as bench

    policies = list(args.run)
    if args.per_relay:
        from ..per_relay import PerRelayPolicy

        policies = [PerRelayPolicy(run, view=args.per_relay, shield=not args.no_shield)
                    for run in args.run]
    elif args.no_shield:
        raise UsageError("uavrelay benchmark: error: --no-shield needs --per-relay VIEW")
    docs = [bench.benchmark(p, args.suite, baseline=args.baseline) for p in policies]
    for run, doc in zip(args.run, docs):
        if len(docs) > 1:
            print(f"run {run}")
        print(bench.format_table(doc), end="")
    out = docs[0]
    if len(docs) > 1:
        out = {"format": "uavrelay-benchmark-runs", "version": 1, "runs": docs,
               "across_runs": bench.across_runs(docs)}
        print()
        print(bench.format_seed_table(out["across_runs"]), end="")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(out, f, indent=1, allow_nan=False)
        print(f"results: {args.json}")
    if args.plot:
        bench.cdf_plot(docs[0], args.plot)
        print(f"CDF plot: {args.plot}" + (f" (of {args.run[0]})" if len(docs) > 1 else ""))
    return 0
