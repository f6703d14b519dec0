"""The "no silent skips" rule and the set-up check of tests/required.py, run on throwaway test files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.required import ROOT, setup_problems


@pytest.fixture
def rule(pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch) -> pytest.Pytester:
    """A pytester that loads the rule (its set-up check off: the throwaway files need nothing)."""
    monkeypatch.setenv("YOUBOT_SKIP_SETUP_CHECK", "1")
    monkeypatch.syspath_prepend(str(ROOT))
    return pytester


def _run(p: pytest.Pytester, *args: str) -> pytest.RunResult:
    return p.runpytest_inprocess("-p", "tests.required", "-p", "no:cacheprovider", *args)


def test_a_plain_skip_fails_the_session(rule):
    rule.makepyfile(test_x="import pytest\ndef test_ok():\n    pass\ndef test_gone():\n    pytest.skip('no tool')\n")
    result = _run(rule)
    result.assert_outcomes(passed=1, failed=1)
    assert result.ret != 0
    result.stdout.fnmatch_lines(["*test_gone skipped (no tool), but a test the product requires never skips*"])


def test_a_skipif_fails_the_session_too(rule):
    rule.makepyfile(test_x="import pytest\n@pytest.mark.skipif(True, reason='why not')\ndef test_gone():\n    pass\n")
    result = _run(rule)
    result.assert_outcomes(errors=1)  # failed in its set-up phase, where skipif acts
    result.stdout.fnmatch_lines(["*test_gone skipped (why not), but a test the product requires never skips*"])


def test_a_module_level_importorskip_fails(rule):
    rule.makepyfile(test_x="import pytest\npytest.importorskip('no_such_module_here')\ndef test_a():\n    pass\n")
    result = _run(rule)
    assert result.ret != 0
    result.stdout.fnmatch_lines(["*skipped while collecting*never skips*"])


def test_a_machine_marked_skip_is_allowed_and_listed(rule):
    rule.makepyfile(test_x=(
        "import pytest\n"
        "@pytest.mark.machine('needs root for network namespaces')\n"
        "def test_netns():\n    pytest.skip('not root')\n"
        "def test_ok():\n    pass\n"))
    result = _run(rule)
    result.assert_outcomes(passed=1, skipped=1)
    assert result.ret == 0
    result.stdout.fnmatch_lines(["*machine-dependent skips (allowed)*", "*test_netns: not root*"])


def test_xfail_is_not_a_skip(rule):
    rule.makepyfile(test_x="import pytest\n@pytest.mark.xfail(reason='known')\ndef test_a():\n    assert False\n")
    _run(rule).assert_outcomes(xfailed=1)


def test_this_environment_is_complete():
    assert setup_problems() == []


def test_hidden_rclpy_stops_the_run_with_the_setup_message(tmp_path: Path):
    """rclpy shadowed by a package that raises ModuleNotFoundError, as when it is missing from the venv."""
    fake = tmp_path / "shadow" / "rclpy"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ModuleNotFoundError(\"No module named 'rclpy'\", name='rclpy')\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(fake.parent), str(ROOT)])}
    env.pop("YOUBOT_SKIP_SETUP_CHECK", None)
    env.pop("PYTEST_XDIST_WORKER", None)
    # The real suite's modules: without the check, tests/reliability/runs.py would error at collection.
    result = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", "tests/youbot_bringup"],
                            cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    out = result.stdout + result.stderr
    assert result.returncode == 4, out
    assert "the test environment is not set up" in out
    assert "rclpy cannot be imported (ModuleNotFoundError" in out and "make setup" in out
    assert "skipped" not in out and "error" not in out.lower().replace("modulenotfounderror", "")
