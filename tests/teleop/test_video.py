"""bsc-gym video: a fresh run side by side (manual | BSC) and a stored benchmark run."""

import json

import numpy as np
import pandas as pd
import pytest

from bsc_gym.benchmark.protocol import RunSpec, execute
from bsc_gym.benchmark.store import ResultStore
from bsc_gym.errors import ConfigError, EnvStateError
from bsc_gym.human_models.spec import OperatorSpec
from bsc_gym.shared_control import SubgoalModel
from bsc_gym.teleop import reruns
from bsc_gym.teleop.command import add_video
from bsc_gym.teleop.hud import HUD_HEIGHT
from bsc_gym.teleop.video import PANE_GAP

EXCAVATOR = "bsc/ExcavatorTrenchLoad-v0"
W, H = 64, 48


def main(argv):
    """``bsc-gym video ARGS`` (its parser and handler alone)."""
    import argparse

    parser = argparse.ArgumentParser(prog="bsc-gym")
    add_video(parser.add_subparsers(dest="command"), argparse.ArgumentParser(add_help=False))
    args = parser.parse_args(argv)
    return args.func(args)


def _model(path):
    means = np.array([[-0.4, 0.2, 0.1, 0.0], [0.3, -0.2, 0.4, 0.3], [0.0, 0.5, -0.3, -0.4]])
    cov = np.stack([0.01 * np.eye(4)] * 3)
    SubgoalModel(means, cov, np.array([20, 20, 20])).save_json(path)
    return path


def _frames(path):
    """Every frame of an MP4, read back with imageio's ffmpeg reader (imageio-ffmpeg)."""
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    w, h = next(reader)["size"]
    return np.stack([np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 3) for raw in reader])


def test_side_by_side_fresh_run_manual_left_bsc_right(pygame, tmp_path, capsys):
    pytest.importorskip("imageio_ffmpeg")
    model = _model(tmp_path / "model.json")
    out, png = tmp_path / "sbs.mp4", tmp_path / "sbs.png"
    rc = main(["video", EXCAVATOR, "--side-by-side", "--model", str(model), "--max-steps",
               "10", "--width", str(W), "--height", str(H), "--fps", "20", "--out", str(out),
               "--frame-png", str(png)])
    text = capsys.readouterr()
    assert rc == 0, text.err
    # both panes are replays that end with their run's metrics
    assert text.out.count("replay reproduces the run's metrics") == 2, text.out
    frames = _frames(out)
    # the reset frame and one per step (20 Hz control, --fps 20)
    assert frames.shape == (11, H + HUD_HEIGHT, 2 * W + PANE_GAP, 3)
    left, right = frames[:, :, :W].astype(int), frames[:, :, W + PANE_GAP:].astype(int)
    # the two panes are different runs: the HUDs differ (MANUAL / BSC, authority)
    hud = slice(H, H + HUD_HEIGHT)
    assert np.abs(left[:, hud] - right[:, hud]).mean() > 2.0
    # the gap between the panes is black; the scene is drawn in both
    assert frames[:, :H, W + 1:W + PANE_GAP - 1].max() < 40
    assert left[:, :H].std() > 5 and right[:, :H].std() > 5
    assert png.stat().st_size > 0


def test_stored_run_is_re_simulated_and_checked(pygame, tmp_path, capsys):
    pytest.importorskip("imageio_ffmpeg")
    spec = RunSpec(experiment="video-test", condition="manual", operator=OperatorSpec(),
                   seed=20001, cycles=1, env_id=EXCAVATOR, max_episode_steps=8)
    store = ResultStore(tmp_path / "bench")
    store.write(spec.run_id, execute(spec))
    source = f"{tmp_path / 'bench'}:{spec.run_id}"
    rebuilt, stored, _ = reruns.load_stored_run(source)
    assert rebuilt == spec  # the spec round-trips through its JSON
    out = tmp_path / "stored.mp4"
    rc = main(["video", source, "--out", str(out), "--width", str(W), "--height", str(H),
               "--fps", "20"])
    text = capsys.readouterr()
    assert rc == 0, text.err
    assert f"run {spec.run_id}: re-simulation reproduces the stored metrics" in text.out
    assert _frames(out).shape[0] == 9  # reset + 8 steps (the episode's limit)
    # a stored run whose metrics the re-simulation does not give is refused
    path = store.path(spec.run_id)
    rows = pd.read_parquet(path)
    metrics = json.loads(rows.loc[0, "metrics_json"])
    metrics["truck_load_kg"] = 1.0
    rows["metrics_json"] = json.dumps(metrics)
    forged = tmp_path / "forged.parquet"
    rows.to_parquet(forged)
    episode = reruns.simulate(spec)
    with pytest.raises(EnvStateError, match="truck_load_kg"):
        reruns.check_reproduces(reruns.load_stored_run(forged)[1], episode, "forged")
    assert main(["video", str(forged), "--out", str(tmp_path / "f.mp4")]) == 2
    assert "does not reproduce" in capsys.readouterr().err


def test_bad_video_flags_are_one_line_errors(pygame, tmp_path, capsys):
    out = str(tmp_path / "x.mp4")
    assert main(["video", EXCAVATOR, "--assist", "bsc", "--out", out]) == 2
    assert "--model" in capsys.readouterr().err
    assert main(["video", EXCAVATOR, "--side-by-side", "manual,nope", "--out", out]) == 2
    assert "LEFT,RIGHT" in capsys.readouterr().err
    assert main(["video", str(tmp_path / "none.parquet"), "--out", out]) == 2
    assert "stored run" in capsys.readouterr().err
    with pytest.raises(ConfigError, match="condition"):
        reruns.fresh_spec(EXCAVATOR, condition="auto")
