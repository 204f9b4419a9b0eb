"""``PerRelayPolicy``: one trained single-relay policy flying every relay of a
team, each from its own view (parameter sharing, no training).

    policy = uavrelay.PerRelayPolicy("runs/generalist", view="cell")
    uavrelay.benchmark(policy, ["relays", "relays-3"])

The wrapped policy was trained with one relay and the relative vector
(``env.observation.vector: relative``, docs/env.md): the BS and the users as
offsets from the relay, users weakest first with their powers. For relay u
of a team the same frame is written from u's position, so one network
serves any number of relays (zero-shot to team sizes never trained on):

- ``view="team"``: every user, with the team's best-server power (what the
  environment's own vector shows relay 0);
- ``view="cell"``: the users nearest to u (horizontal distance, the
  positions the observation shows; all users when none is), with the power
  u alone gives them: each relay serves its own cell, as in Voronoi-based
  coverage control;
- ``view="group"``: the users split into one group per relay by k-means on
  their positions (``uavrelay.partition``), each group matched to the
  relay nearest its centre at the episode's first step and to its previous
  centre after, with the power u alone gives them: the joint problem split
  into one single-relay problem per group (docs/generalisation.md).

The joint action goes through the separation shield (``uavrelay.shield``;
``shield=False`` to fly it as it is): relays that would end a step closer
than ``env.uavs.min_separation_m`` turn or shorten their move instead of
being held by the environment.

The map is passed through unchanged, so the wrapped network must not read
it (``agent.conv_channels: []``), and it must not stack previous vectors
(``env.observation.vector_history: 0``) nor read the oracle's hint
(``env.observation.oracle_hint: false``).
"""
from __future__ import annotations

import os

import numpy as np

from .shield import Shield

VIEWS = ("team", "cell", "group")
# The suite keys a team policy takes from the suite (the wrapped run has one relay).
TEAM_KEYS = ("env.uavs.count", "env.uavs.min_separation_m")


def _load(agent):
    from .agent import Agent

    if isinstance(agent, Agent):
        return agent
    if isinstance(agent, (str, os.PathLike)):
        return Agent.load(agent)
    raise TypeError(f"agent: expected a uavrelay.Agent or a run folder, got "
                    f"{type(agent).__name__}")


class PerRelayPolicy:
    """A single-relay Agent applied to each relay of a team (see the module)."""

    def __init__(self, agent, view="team", shield=True):
        if view not in VIEWS:
            raise ValueError(f"view: must be one of {', '.join(VIEWS)}, got {view!r}")
        self.agent = _load(agent)
        c = self.agent.config
        problems = []
        if self.agent.num_uavs != 1:
            problems.append(f"env.uavs.count is {self.agent.num_uavs} (need 1)")
        if c.get("env.observation.vector") != "relative":
            problems.append(f"env.observation.vector is {c.get('env.observation.vector')!r} "
                            "(need 'relative')")
        if c.get("env.observation.vector_history") != 0:
            problems.append("env.observation.vector_history is "
                            f"{c.get('env.observation.vector_history')} (need 0)")
        if c.get("env.observation.oracle_hint"):
            problems.append("env.observation.oracle_hint is on (need off: a view has no hint)")
        if list(self.agent.agent_options.get("conv_channels", [])):
            problems.append("agent.conv_channels is not [] (the network reads the map)")
        if problems:
            raise ValueError(f"PerRelayPolicy: {self.agent.source}: " + "; ".join(problems))
        self.view = view
        self.shield = bool(shield)

    # The attributes uavrelay.benchmark describes a policy by.
    @property
    def source(self):
        return self.agent.source

    @property
    def algorithm(self):
        shield = "" if self.shield else ", no shield"
        return f"{self.agent.algorithm} per relay ({self.view} view{shield})"

    @property
    def seed(self):
        return self.agent.seed

    @property
    def episodes_trained(self):
        return self.agent.episodes_trained

    @property
    def config(self):
        return self.agent.config

    def config_for(self, suite):
        """The wrapped run's configuration with the suite's team keys."""
        team = {k: v for k, v in suite["overrides"].items() if k in TEAM_KEYS}
        return self.agent.config.with_overrides(team)

    def bind(self, env):
        """``act(obs) -> action`` for every relay of ``env`` (a UavRelayEnv)."""
        core = env.core
        params = ViewParams(env.config)
        shield = Shield(env) if self.shield else None
        groups = _Groups()

        def act(obs):
            info = core.info
            scenario = core.scenario
            members = groups.update(scenario, info) if self.view == "group" else None
            out = []
            for u in range(core.num_uavs):
                vector = relay_vector(params, core, scenario, info, u, self.view,
                                      None if members is None else members[u])
                out.append(self.agent.act({"map": obs["map"], "vector": vector}))
            action = np.concatenate(out).astype(np.float32)
            return action if shield is None else shield(action)
        return act


class ViewParams:
    """The configuration values a relay's view reads (read once: a Config
    lookup costs more than the view)."""

    def __init__(self, cfg):
        self.min_dbm = float(cfg.get("env.observation.min_dbm"))
        self.max_dbm = float(cfg.get("env.observation.max_dbm"))
        self.max_height_m = float(cfg.get("env.uavs.max_height_m"))
        self.user_slots = int(cfg.get("env.users.count"))

    def scaled(self, dbm):
        span = self.max_dbm - self.min_dbm
        return np.clip((np.asarray(dbm, float) - self.min_dbm) / span, 0.0, 1.0)


def _cell(scenario, u):
    """Indices of the users nearest (horizontally) to relay u; all when none."""
    users = np.asarray(scenario["observed_users"], float)[:, :2]
    uavs = np.asarray(scenario["uavs"], float)[:, :2]
    d = np.linalg.norm(users[:, None, :] - uavs[None, :, :], axis=2)
    mine = np.flatnonzero(np.argmin(d, axis=1) == u)
    return mine if mine.size else np.arange(users.shape[0])


class _Groups:
    """The group view's split of one environment's episode, kept consistent
    from step to step: each relay keeps the group whose centre is nearest
    its group's previous centre."""

    def __init__(self):
        self._users = None
        self._centres = None   # (n_uavs, 2): relay u's group centre
        self._members = None

    def update(self, scenario, info):
        """The users' indices of each relay's group (a list of arrays)."""
        from .partition import kmeans, match

        users = np.asarray(scenario["observed_users"], float)[:, :2]
        uavs = np.asarray(scenario["uavs"], float)[:, :2]
        first = int(info["step"]) == 0 or self._centres is None
        if not first and self._users is not None and np.array_equal(users, self._users):
            return self._members
        labels, centres = kmeans(users, len(uavs))
        owner = match(centres, uavs if first else self._centres)
        relay_centres = np.empty_like(centres)
        members = [np.arange(users.shape[0])] * len(uavs)
        for j, u in enumerate(owner):
            relay_centres[u] = centres[j]
            mine = np.flatnonzero(labels == j)
            members[u] = mine if mine.size else np.arange(users.shape[0])
        self._users, self._centres, self._members = users, relay_centres, members
        return members


def relay_vector(params, core, scenario, info, u, view, group=None):
    """The single-relay relative vector (docs/env.md) written from relay u
    (``params``: the env's ViewParams; ``group``: relay u's users, for the
    group view)."""
    area = core.terrain.size_m
    zmax = params.max_height_m
    me = np.asarray(scenario["uavs"], float)[u]
    bs = np.asarray(scenario["bs"], float)
    seen = np.asarray(scenario["observed_users"], float)
    if view == "team":
        chosen = np.arange(seen.shape[0])
        power = np.asarray(info["user_power_dbm"], float)
    else:
        chosen = _cell(scenario, u) if group is None else np.asarray(group, int)
        power = np.asarray(core.evaluate_power(me[None, :])["user_power_dbm"], float)
    # Weakest first, ties by index (a stable sort, as the environment's).
    order = chosen[np.argsort(power[chosen], kind="stable")]
    count = params.user_slots
    slots = order[np.arange(count) % order.size]

    def offset(p):
        return np.clip((p[..., :2] - me[:2]) / area, -1.0, 1.0)

    v = np.empty((2 + count, 3))
    v[0, :2] = offset(bs)
    v[0, 2] = params.scaled(info["backhaul_power_dbm"][u])
    v[1] = np.clip([me[0] / area, me[1] / area, me[2] / zmax], 0.0, 1.0)
    v[2:, :2] = offset(seen[slots])
    v[2:, 2] = params.scaled(power[slots])
    return v.reshape(-1).astype(np.float32)
