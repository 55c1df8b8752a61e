import gymnasium as gym
import numpy as np
import pytest

from bsc_gym.human_models import make_operator, record_demonstration
from bsc_gym.shared_control import Demonstration, learn_subgoals

ENV_ID = "bsc/ExcavatorTrenchLoad-v0"


@pytest.fixture(scope="module")
def skilled_demo():
    env = gym.make(ENV_ID)
    demo = record_demonstration(env, make_operator("skilled"), 3, seed=42)
    return demo, env.unwrapped.plan()


def test_demonstration_records_t_q_u_and_events(skilled_demo, tmp_path):
    demo, _ = skilled_demo
    assert demo.q.shape[1] == 4 and demo.u.shape == demo.q.shape
    assert np.all(np.abs(demo.q) <= 1.0)
    joined = ";".join(demo.events)
    assert joined.count("cycle_complete") == 3 and "dig" in joined
    path = tmp_path / "demo.parquet"
    demo.to_parquet(path)
    back = Demonstration.from_parquet(path)
    assert back.events == demo.events
    np.testing.assert_array_equal(back.u, demo.u)


def test_skilled_demonstration_learns_the_plan(skilled_demo):
    """MCV + BNPC/TO on a skilled 3-cycle demonstration recovers the task's subgoals."""
    demo, plan = skilled_demo
    model = learn_subgoals(demo, window=10, gamma=0.3, min_size=5)
    dist = np.linalg.norm(plan.q_norm[:, None, :] - model.means[None], axis=2)
    nearest = dist.argmin(axis=1)
    # every ground-truth subgoal has a learned one within 0.12 (normalized) ...
    assert np.all(dist.min(axis=1) < 0.12), dist.min(axis=1)
    # ... matched in the plan's temporal order, with at most a few extra subgoals
    assert list(nearest) == sorted(nearest)
    assert len(plan.names) <= model.n_subgoals <= len(plan.names) + 3


def test_minari_export(tmp_path, monkeypatch):
    minari = pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    env = gym.make(ENV_ID)
    demo = record_demonstration(env, make_operator("skilled"), 1, seed=3,
                                minari_dataset_id="bsc/excavator-skilled-v0")
    dataset = minari.load_dataset("bsc/excavator-skilled-v0")
    episode = next(iter(dataset.iterate_episodes()))
    assert dataset.total_episodes == 1
    np.testing.assert_allclose(episode.actions, demo.u.astype(np.float32))
