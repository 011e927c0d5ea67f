"""What the environment tests share: one seeded episode as rows."""

import numpy as np


def episode(env, seed, actions):
    """[first observation, then (observation, reward, terminated, truncated) per step] of the
    episode of ``seed`` under ``actions``, up to its end."""
    obs, _ = env.reset(seed=seed)
    rows = [obs]
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        rows.append(np.append(obs, [r, term, trunc]))
        if term or trunc:
            break
    return rows
