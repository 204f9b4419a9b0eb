#!/usr/bin/env python3
"""How well the users' next position can be predicted on a Gauss-Markov
moving-users suite (docs/generalisation.md, "Moving users"): the error of
the constant-velocity prediction the oracle hint's lead makes (each user plus
its last step's displacement), of holding the present position, and, by
simulation of the suite's Gauss-Markov process (env_mobility.cpp, one-second
ticks), of the best predictor given every user's present speed and heading,
which no observation of positions shows: the process's own noise over a step.

    .venv/bin/python bench/studies/prediction_error.py --suite vehicles-validation
"""
from __future__ import annotations

import argparse

import numpy as np

import uavrelay
from uavrelay.benchmark.scenarios import load_suite


def observed_errors(suite):
    """Per user and step (from the second), the errors of holding and of constant velocity."""
    hold, cv = [], []
    for s in suite["scenarios"]:
        t = np.asarray(s["trajectory"], float)[:, :, :2]
        for j in range(1, len(t) - 1):
            hold.append(np.linalg.norm(t[j + 1] - t[j], axis=1))
            cv.append(np.linalg.norm(t[j + 1] - (2 * t[j] - t[j - 1]), axis=1))
    return np.concatenate(hold), np.concatenate(cv)


def state_known_errors(config, n=2000, futures=200, seed=0):
    """Errors of the mean of ``futures`` simulated steps from each of ``n``
    drawn states (speed, heading off the mean), against one more draw."""
    rng = np.random.default_rng(seed)
    g = lambda k: config.get(f"env.users.{k}")  # noqa: E731
    dt_total = config.get("env.episode.step_duration_s")
    ticks = max(1, int(np.ceil(dt_total - 1e-9)))
    dt = dt_total / ticks
    a = g("gauss_markov_alpha") ** dt
    w = np.sqrt(max(0.0, 1 - a * a))
    s_sd, d_sd = g("gauss_markov_speed_std_m_s"), g("gauss_markov_direction_std_rad")

    def step(speed, heading, mean_speed, k):
        x = np.zeros(k)
        y = np.zeros(k)
        for _ in range(ticks):
            speed = a * speed + (1 - a) * mean_speed + w * s_sd * rng.standard_normal(k)
            speed = np.maximum(speed, 0.0)
            heading = a * heading + w * d_sd * rng.standard_normal(k)
            x += speed * dt * np.cos(heading)
            y += speed * dt * np.sin(heading)
        return x, y

    mean = rng.uniform(g("min_speed_m_s"), g("max_speed_m_s"), n)
    heading = rng.normal(0.0, d_sd, n)
    errors = np.empty(n)
    for i in range(n):
        xs, ys = step(np.full(futures + 1, mean[i]), np.full(futures + 1, heading[i]),
                      mean[i], futures + 1)
        errors[i] = np.hypot(xs[0] - xs[1:].mean(), ys[0] - ys[1:].mean())
    return errors


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", required=True, help="a Gauss-Markov moving-users suite")
    args = p.parse_args()
    suite = load_suite(args.suite, verify=False)
    config = uavrelay.default_config().with_overrides(dict(suite["overrides"]))
    if config.get("env.users.mobility") != "gauss_markov":
        p.error(f"--suite: {args.suite}'s users are not on Gauss-Markov courses")
    hold, cv = observed_errors(suite)
    known = state_known_errors(config)
    print(f"suite {suite['name']}: error of the users' next position, m "
          "(median, mean, 90th percentile)")
    for name, e in (("holding the present position (the step's displacement)", hold),
                    ("constant velocity (the last step's displacement again)", cv),
                    ("given the present speed and heading (simulated)", known)):
        print(f"{name}: {np.median(e):.0f}, {e.mean():.0f}, {np.percentile(e, 90):.0f}")


if __name__ == "__main__":
    main()
