"""youbot-capstone --out DIR: the capstone's submission layout, loaded as a grader loads it (issue 32 item 6).

A grader runs plain ``numpy.loadtxt`` (or MATLAB's ``csvread``) on each file: the scene-6 CSV is 13
numbers a row, one row per 0.01 s; the X_err file is 6 numbers a row, no header; the READMEs say what
each plot shows, and no file names a path of the machine it was made on.
"""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np
import pytest

from youbot_batch.cli_capstone import SUBMISSIONS
from youbot_core.sim_config import SimConfig, shipped_config

from tests.cli.conftest import ROOT, run


@pytest.fixture(scope="module")
def pack(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("capstone")
    ran = run("youbot-capstone", "--out", "pack", cwd=cwd)
    return ran, cwd / "pack", cwd


def test_it_writes_the_three_folders_their_configs_and_a_top_readme(pack):
    ran, out, _ = pack
    assert ran.code == 0, ran.stderr
    assert sorted(p.name for p in out.iterdir()) == ["README.txt", "best", "configs", "newTask", "overshoot"]
    top = (out / "README.txt").read_text(encoding="utf-8")
    for sub in SUBMISSIONS:
        assert f"{sub.folder}/" in top and f"{sub.config}.yaml" in top
        assert (out / "configs" / f"{sub.config}.yaml").read_bytes() == shipped_config(sub.config).read_bytes()
        files = {p.name for p in (out / sub.folder).iterdir()}
        assert files >= {"README.txt", "youbot_scene6.csv", "xerr.csv", "xerr_ticks.csv", "xerr.png", "log.txt"}
    assert ran.stderr == ""  # piped: no progress bar


@pytest.mark.parametrize("sub", SUBMISSIONS, ids=lambda s: s.folder)
def test_a_grader_loads_each_folder_with_plain_loadtxt(pack, sub):
    _, out, _ = pack
    folder = out / sub.folder
    cfg = SimConfig.from_file(shipped_config(sub.config))
    frames = round(cfg.plan().duration_s / 0.01) + 1  # one row per 0.01 s, the start included
    scene6 = np.loadtxt(folder / "youbot_scene6.csv", delimiter=",")
    assert scene6.shape == (frames, 13)
    np.testing.assert_allclose(scene6[0, :8], cfg.task.initial_config)
    xerr = np.loadtxt(folder / "xerr.csv", delimiter=",")  # no skiprows, no usecols: the capstone's 6 numbers
    assert xerr.shape == (frames - 1, 6)
    ticks = np.loadtxt(folder / "xerr_ticks.csv", delimiter=",", skiprows=1)
    assert (folder / "xerr_ticks.csv").read_text(encoding="utf-8").splitlines()[0] == "t,wx,wy,wz,vx,vy,vz"
    np.testing.assert_array_equal(ticks[:: cfg.control.k, 1:], xerr)
    np.testing.assert_allclose(ticks[:: cfg.control.k, 0], np.arange(frames - 1) * 0.01, atol=1e-9)
    readme = (folder / "README.txt").read_text(encoding="utf-8")
    assert f"Kp = {cfg.control.kp:g} 1/s, Ki = {cfg.control.ki:g} 1/s^2" in readme
    assert f"anti_windup: {cfg.control.anti_windup}" in readme
    assert "Controller" in readme and "Task" in readme and "What the run shows" in readme
    assert "6 numbers a row" in readme


def test_the_readmes_say_what_each_run_shows_from_its_numbers(pack):
    _, out, _ = pack
    best = (out / "best" / "README.txt").read_text(encoding="utf-8")
    over = (out / "overshoot" / "README.txt").read_text(encoding="utf-8")
    new = (out / "newTask" / "README.txt").read_text(encoding="utf-8")
    assert "does not overshoot" in best and "(inside segment 1)" in best
    percent = int(over.split("overshoots zero by up to ")[1].split(" %")[0])
    assert 20 <= percent <= 60  # the shipped overshoot config is tuned for about 36 %
    assert "anti_windup: none (the textbook integral" in over  # what makes it overshoot
    # newTask's reference leaves the arm's reach for a while: the README names the rows and the bump it leaves.
    assert "leaves the arm's reach: 146 of" in new and "the bump in xerr.png" in new
    bump = float(new.split("|X_err| up to ")[1].split(" ")[0])
    assert 0.005 < bump < 0.05  # about a centimetre
    assert "leaves the arm's reach" not in best
    for sub in SUBMISSIONS:
        assert "Cube grasped, placed" in (out / sub.folder / "README.txt").read_text(encoding="utf-8")


def test_no_file_of_the_pack_names_a_path_of_the_machine(pack):
    _, out, cwd = pack
    machine = {str(cwd), str(cwd.resolve()), str(ROOT), str(Path.home())}
    for path in out.rglob("*"):
        if path.suffix in {".txt", ".json", ".yaml", ".md", ".xml"}:
            text = path.read_text(encoding="utf-8")
            assert not [m for m in machine if m in text], path
    for sub in SUBMISSIONS:
        made = [line for line in (out / sub.folder / "README.txt").read_text().splitlines() if "Made by" in line]
        assert made == [f"Made by: youbot-sim --config configs/{sub.config}.yaml --out {sub.folder} --quiet, in the "
                        f"pack's folder (the one holding configs/ and {sub.folder}/)."]


def test_log_txt_holds_the_exact_command_and_rerunning_it_in_the_pack_gives_the_same_csv(pack):
    _, out, _ = pack
    log = (out / "best" / "log.txt").read_text(encoding="utf-8").splitlines()
    assert log[0] == "$ youbot-sim --config configs/default.yaml --out best --quiet" and log[-1] == "(exit code 0)"
    assert any(line.startswith("youbot-sim: SUCCESS") for line in log)
    argv = shlex.split(log[0][2:])
    argv[argv.index("--out") + 1] = "again"
    again = run(argv[0], *argv[1:], cwd=out)
    assert again.code == 0, again.stderr
    assert (out / "again" / "youbot_scene6.csv").read_bytes() == (out / "best" / "youbot_scene6.csv").read_bytes()


def test_an_out_that_is_a_file_is_refused_in_one_line(tmp_path):
    (tmp_path / "-1").write_text("not a directory", encoding="utf-8")
    ran = run("youbot-capstone", "--out", "-1", cwd=tmp_path)  # a value that starts with a minus, too
    assert ran.code == 2 and ran.stderr == "youbot-capstone: error: --out '-1' exists and is not a directory\n"
