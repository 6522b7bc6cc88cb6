"""render_mode="rgb_array": uint8 H×W×3 frames that show the state."""

import numpy as np
import pytest

import lookahead


@pytest.mark.parametrize(
    "id,shape", [("Pendulum-v1", (500, 500, 3)), ("CartPole-v1", (400, 600, 3)), ("FrozenLake-v1", (256, 256, 3)),
                 ("FrozenLake8x8-v1", (512, 512, 3))]
)
def test_frames_have_gymnasium_shape_and_content(id, shape):
    env = lookahead.make(id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == shape
    background = np.all(frame == 255, axis=2).mean()
    assert background < 0.995, "something is drawn"
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) >= 3


def test_frames_follow_the_state():
    env = lookahead.make("Pendulum-v1", render_mode="rgb_array")
    env.reset(seed=0)
    env.unwrapped.state = [0.0, 0.0]  # upright: the rod is above the pivot
    up = env.render()
    env.unwrapped.state = [np.pi, 0.0]
    down = env.render()
    red = lambda f: np.all(f == (204, 77, 77), axis=2)  # noqa: E731
    assert red(up)[:250].sum() > 1000 and red(up)[265:].sum() == 0
    assert red(down)[260:].sum() > 1000 and red(down)[:235].sum() == 0
    lake = lookahead.make("FrozenLake-v1", is_slippery=False, render_mode="rgb_array")
    lake.reset(seed=0)
    before = lake.render()
    lake.step(2)
    assert not np.array_equal(before, lake.render())


def test_human_mode_is_refused_and_none_warns():
    with pytest.raises(lookahead.Error, match="render_mode='human' is not supported"):
        lookahead.make("CartPole-v1", render_mode="human")
    with pytest.raises(lookahead.Error, match="unknown render_mode 'video'"):
        lookahead.make("CartPole-v1", render_mode="video")
    env = lookahead.make("CartPole-v1")
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
