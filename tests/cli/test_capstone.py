"""youbot-capstone --out DIR: the capstone's submission layout from the three shipped configurations."""

from __future__ import annotations

import shlex

import numpy as np
import pytest

from youbot_batch.cli_capstone import SUBMISSIONS
from youbot_core.sim_config import SimConfig, shipped_config

from .conftest import run


@pytest.fixture(scope="module")
def pack(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("capstone")
    ran = run("youbot-capstone", "--out", "pack", cwd=cwd)
    return ran, cwd / "pack", cwd


def test_it_writes_the_three_folders_and_a_top_readme(pack):
    ran, out, _ = pack
    assert ran.code == 0, ran.stderr
    assert sorted(p.name for p in out.iterdir()) == ["README.txt", "best", "newTask", "overshoot"]
    top = (out / "README.txt").read_text(encoding="utf-8")
    for sub in SUBMISSIONS:
        assert f"{sub.folder}/" in top and f"{sub.config}.yaml" in top
        files = {p.name for p in (out / sub.folder).iterdir()}
        assert files >= {"README.txt", "youbot_scene6.csv", "xerr.csv", "xerr.png", "log.txt"}, sub.folder
    assert ran.stderr == ""  # piped: no progress bar


@pytest.mark.parametrize("sub", SUBMISSIONS, ids=lambda s: s.folder)
def test_each_folder_has_the_scene6_csv_and_the_xerr_data_of_its_config(pack, sub):
    _, out, _ = pack
    folder = out / sub.folder
    scene6 = np.loadtxt(folder / "youbot_scene6.csv", delimiter=",")
    assert scene6.shape[1] == 13
    xerr = np.loadtxt(folder / "xerr.csv", delimiter=",", skiprows=1)
    assert (folder / "xerr.csv").read_text(encoding="utf-8").splitlines()[0] == "t,wx,wy,wz,vx,vy,vz"
    assert len(xerr) == len(scene6) - 1
    cfg = SimConfig.from_file(shipped_config(sub.config))
    np.testing.assert_allclose(scene6[0, :8], cfg.task.initial_config)
    readme = (folder / "README.txt").read_text(encoding="utf-8")
    assert f"Kp = {cfg.control.kp:g} 1/s, Ki = {cfg.control.ki:g} 1/s^2" in readme
    assert "Controller" in readme and "Task" in readme and "What the run shows" in readme


def test_the_readmes_say_what_each_run_shows_from_its_numbers(pack):
    _, out, _ = pack
    best = (out / "best" / "README.txt").read_text(encoding="utf-8")
    over = (out / "overshoot" / "README.txt").read_text(encoding="utf-8")
    assert "does not overshoot" in best and "(inside segment 1)" in best
    percent = int(over.split("overshoots zero by up to ")[1].split(" %")[0])
    assert 20 <= percent <= 60  # the shipped overshoot config is tuned for about 36 %
    for sub in SUBMISSIONS:
        assert "Cube grasped, placed" in (out / sub.folder / "README.txt").read_text(encoding="utf-8")


def test_log_txt_holds_the_exact_command_and_rerunning_it_gives_the_same_csv(pack):
    _, out, cwd = pack
    log = (out / "best" / "log.txt").read_text(encoding="utf-8").splitlines()
    assert log[0].startswith("$ youbot-sim --config ") and log[-1] == "(exit code 0)"
    assert any(line.startswith("youbot-sim: SUCCESS") for line in log)
    argv = shlex.split(log[0][2:])
    assert argv[argv.index("--config") + 1] == str(shipped_config("default"))
    argv[argv.index("--out") + 1] = str(cwd / "again")
    again = run(argv[0], *argv[1:], cwd=cwd)
    assert again.code == 0, again.stderr
    assert (cwd / "again" / "youbot_scene6.csv").read_bytes() == (out / "best" / "youbot_scene6.csv").read_bytes()


def test_an_out_that_is_a_file_is_refused_in_one_line(tmp_path):
    (tmp_path / "-1").write_text("not a directory", encoding="utf-8")
    ran = run("youbot-capstone", "--out", "-1", cwd=tmp_path)  # a value that starts with a minus, too
    assert ran.code == 2 and ran.stderr == "youbot-capstone: error: --out '-1' exists and is not a directory\n"
