import json

import numpy as np
import pandas as pd
import pytest

from bsc_gym.shared_control.learning import Demonstration, SubgoalModel


def make_demo(with_u=True):
    t = np.linspace(0, 1, 11)
    q = np.stack([np.sin(t), np.cos(t)], axis=1)
    return Demonstration(t=t, q=q, u=np.gradient(q, axis=0) if with_u else None)


def test_validation_messages():
    with pytest.raises(ValueError, match="empty demonstration"):
        Demonstration(t=np.zeros(0), q=np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"q: expected shape \(3, \*\), got \(2, 2\)"):
        Demonstration(t=np.arange(3.0), q=np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"t: expected strictly increasing .* t\[1\]=1"):
        Demonstration(t=np.array([0.0, 1.0, 1.0]), q=np.zeros((3, 1)))
    with pytest.raises(ValueError, match="q: expected finite values, got nan"):
        Demonstration(t=np.arange(3.0), q=np.array([[0.0], [np.nan], [0.0]]))
    with pytest.raises(ValueError, match="u: expected shape"):
        Demonstration(t=np.arange(3.0), q=np.zeros((3, 1)), u=np.zeros((4, 1)))


@pytest.mark.parametrize("with_u", [True, False])
def test_parquet_round_trip(tmp_path, with_u):
    demo = make_demo(with_u)
    path = tmp_path / "demo.parquet"
    demo.to_parquet(path)
    back = Demonstration.from_parquet(path)
    np.testing.assert_array_equal(back.t, demo.t)
    np.testing.assert_array_equal(back.q, demo.q)
    if with_u:
        np.testing.assert_array_equal(back.u, demo.u)
    else:
        assert back.u is None


def test_malformed_parquet_files(tmp_path):
    bad = tmp_path / "bad.parquet"
    pd.DataFrame({"time": [0.0, 1.0], "q0": [0.0, 1.0]}).to_parquet(bad)
    with pytest.raises(ValueError, match="missing column 't'"):
        Demonstration.from_parquet(bad)
    gap = tmp_path / "gap.parquet"
    pd.DataFrame({"t": [0.0, 1.0], "q0": [0.0, 1.0], "q2": [0.0, 1.0]}).to_parquet(gap)
    with pytest.raises(ValueError, match="q0.. are not contiguous"):
        Demonstration.from_parquet(gap)
    nan = tmp_path / "nan.parquet"
    pd.DataFrame({"t": [0.0, 1.0], "q0": [0.0, np.nan]}).to_parquet(nan)
    with pytest.raises(ValueError, match="nan.parquet: q: expected finite values"):
        Demonstration.from_parquet(nan)
    text = tmp_path / "text.parquet"
    text.write_text("not parquet at all")
    with pytest.raises(ValueError, match="not a readable parquet file"):
        Demonstration.from_parquet(text)
    with pytest.raises(FileNotFoundError):
        Demonstration.from_parquet(tmp_path / "missing.parquet")


def test_velocities_are_central_differences():
    t = np.array([0.0, 1.0, 2.0])
    demo = Demonstration(t=t, q=np.array([[0.0], [1.0], [4.0]]))
    np.testing.assert_allclose(demo.velocities()[:, 0], [1.0, 2.0, 3.0])


def test_model_json_round_trip(tmp_path):
    model = SubgoalModel(
        means=np.array([[0.1, 0.2], [0.3, 0.4]]),
        covariances=np.stack([np.eye(2) * 0.01, np.eye(2) * 0.02]),
        counts=np.array([5, 7]),
        labels=np.array([0, 0, 1, -1]),
        meta={"method": "bnpc_to", "alpha": 1.0},
    )
    path = tmp_path / "model.json"
    model.save_json(path)
    back = SubgoalModel.load_json(path)
    np.testing.assert_array_equal(back.means, model.means)
    np.testing.assert_array_equal(back.covariances, model.covariances)
    assert back.counts.tolist() == [5, 7] and back.labels.tolist() == [0, 0, 1, -1]
    assert back.meta == model.meta
    assert not back.means.flags.writeable


def test_model_json_errors(tmp_path):
    path = tmp_path / "m.json"
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        SubgoalModel.load_json(path)
    path.write_text(json.dumps({"format": "other"}))
    with pytest.raises(ValueError, match="expected format 'bsc_gym.SubgoalModel'"):
        SubgoalModel.load_json(path)
    good = SubgoalModel.from_means([[0.0, 0.0], [1.0, 1.0]]).to_dict()
    good["covariances"] = [[[1.0]]]
    path.write_text(json.dumps(good))
    with pytest.raises(ValueError, match=r"covariances: expected shape \(2, 2, 2\)"):
        SubgoalModel.load_json(path)
    del good["means"]
    path.write_text(json.dumps(good))
    with pytest.raises(ValueError, match=r"missing field\(s\) \['means'\]"):
        SubgoalModel.load_json(path)


def test_model_validates_counts_and_labels():
    with pytest.raises(ValueError, match="counts: expected positive integers"):
        SubgoalModel(np.zeros((1, 2)), np.zeros((1, 2, 2)), np.array([0]))
    with pytest.raises(ValueError, match="labels"):
        SubgoalModel(np.zeros((1, 2)), np.zeros((1, 2, 2)), np.array([1]), labels=np.array([3]))
