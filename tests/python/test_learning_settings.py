"""Learning regression of the three settings beyond one static relay (moving
users, two relays, users known roughly): E-TD3 on the tiny preset of
test_learning.py with each setting on top must beat hovering at the start on
every one of three seeds, by the margins of test_learning.py (10% of the way
from hovering to the oracle flight on each seed, 40% on average). Two relays
(six action values) get 60 episodes instead of 40: at 40 one seed's share
was 12%, at 60 the three were 73%, 145% and 88% (the separation penalty
0.1 here, so that a held move does not outweigh a step's power term).

Each setting is the library's (random-waypoint users at vehicle speed, two
relays kept 300 m apart, a 300 m error on the users' positions in the
observation); a change that breaks learning in one of them (the users'
moves, the separation hold, the noise leaking into the reward) drops the
greedy return to hovering's there.
"""
import pytest

import uavrelay
from test_learning import learnable_seeds, share_of_the_way

pytestmark = pytest.mark.skipif(not uavrelay.HAS_RL, reason="built without the agents")

SETTINGS = {
    "moving": {"env.users.mobility": "random_waypoint", "env.users.min_speed_m_s": 10.0,
               "env.users.max_speed_m_s": 20.0, "env.episode.step_duration_s": 10.0},
    "two-relays": {"env.uavs.count": 2, "env.uavs.min_separation_m": 300.0,
                   "env.reward.separation_penalty": 0.1},
    "noisy": {"env.observation.user_noise_m": 300.0},
}
EPISODES = {"moving": 40, "two-relays": 60, "noisy": 40}


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_etd3_beats_hovering_in_the_setting(name, tmp_path, repo_root):
    config = f"{repo_root}/configs/quick.yaml"
    setting = tuple(sorted(SETTINGS[name].items()))
    shares = {seed: share_of_the_way(config, seed, tmp_path, setting, EPISODES[name])
              for seed in learnable_seeds(config, setting=setting)}
    text = f"{name}: " + ", ".join(f"seed {k}: {100 * v:.0f}%" for k, v in shares.items())
    assert min(shares.values()) > 0.1, text
    assert sum(shares.values()) / len(shares) > 0.4, text
