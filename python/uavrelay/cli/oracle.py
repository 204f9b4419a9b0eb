"""``uavrelay oracle``: the best relay position for a scenario (grid search)."""
from __future__ import annotations

from .common import INT, SEED, add_config_args, config_from_args


def add_parser(sub):
    orc = sub.add_parser("oracle", help="best relay position for a scenario",
                         description="Grid search (coarse, then refined) for the relay "
                                     "position that maximises the power objective.")
    add_config_args(orc)
    orc.add_argument("--seed", type=SEED, default=0, help="episode seed of the scenario")
    orc.add_argument("--grid-xy", type=INT, default=9)
    orc.add_argument("--grid-z", type=INT, default=5)
    orc.add_argument("--refinements", type=INT, default=3)
    orc.add_argument("--objective", default="min_power", choices=("min_power", "r3", "mean_power"))
    orc.add_argument("--sweeps", type=INT, default=2,
                     help="coordinate-ascent rounds of the sweep for several UAVs (default 2)")
    orc.add_argument("--method", default="sweep", choices=("sweep", "joint"),
                     help="several UAVs: each in turn (sweep), or every pair of grid "
                          "positions for 2 UAVs (joint, exact on its grid)")
    orc.add_argument("--observed-users", action="store_true",
                     help="search for the users' positions as the observation shows them "
                          "(env.observation.user_noise_m); the powers printed are the true "
                          "ones at the answer")
    orc.set_defaults(func=run)


def run(args) -> int:
    import uavrelay

    env = uavrelay.UavRelayEnv(config_from_args(args))
    env.reset(seed=args.seed)
    users = env.scenario["observed_users"] if args.observed_users else None
    r = uavrelay.best_position(env, grid_xy=args.grid_xy, grid_z=args.grid_z,
                               refinements=args.refinements, objective=args.objective,
                               sweeps=args.sweeps, method=args.method, users=users)
    if users is not None:  # the answer's true powers
        r = {**r, **env.evaluate_power(r["uav_xyz"])}
    for i, (x, y, z) in enumerate(r["uav_xyz"]):
        print(f"UAV {i}: x {x:.0f} m, y {y:.0f} m, {z:.0f} m above ground")
    searched = " for the observed users" if users is not None else ""
    print(f"{args.objective}{searched} = {r['objective']:.4f}; r3 {r['r3']:.4f}; min user power "
          f"{r['min_user_power_dbm']:.1f} dBm, mean {r['mean_user_power_dbm']:.1f} dBm; "
          f"hover reward {r['hover_reward']:.4f} per step ({r['evaluations']} evaluations)")
    return 0
