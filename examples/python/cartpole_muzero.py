"""MuZero on CartPole-v1, from Python.

Trains with the example configuration (examples/configs/muzero_cartpole.toml,
the settings of ``lookahead muzero train``) and seed 103 until a greedy
evaluation averages 475 (CartPole-v1's threshold), then loads the run back
and balances the pole for one greedy episode in a Gymnasium loop. Run from
the repository root after scripts/build (a few seconds on two cores):

    PYTHONPATH=build/release/python python3 examples/python/cartpole_muzero.py
"""

import pathlib
import sys
import tempfile

import numpy as np

import lookahead

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "configs" / "muzero_cartpole.toml"

with tempfile.TemporaryDirectory() as out:
    run = lookahead.muzero.train(CONFIG, env="cartpole", seed=103, out=out, stop_when_solved=True)
    log = run["log"]
    evaluated = ~np.isnan(log["eval_mean"])
    for steps, mean in zip(log["env_steps"][evaluated], log["eval_mean"][evaluated]):
        print(f"env steps {steps:6d}  greedy eval mean return {mean:6.1f}")
    if run["env_steps_to_solve"] is None:
        print(f"not solved within {run['env_steps']} env steps ({run['status']})")
        sys.exit(1)
    print(f"solved after {run['env_steps_to_solve']} env steps, "
          f"{run['episodes_to_solve']} episodes, {run['wall_seconds_to_solve']:.1f} s")

    # The trained agent in a Gymnasium loop: plan with the learned model, act.
    agent = lookahead.muzero.load(out)
    env = lookahead.make(agent.env_id)
    obs, info = env.reset(seed=0)
    agent.reset(seed=0)
    length, done = 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(agent.act(obs))
        length += 1
        done = terminated or truncated
    print(f"greedy episode: {length} steps ({'truncated at the limit' if truncated else 'fell'})")
