"""The rule "a test the product requires never skips", as a pytest plugin (loaded by pytest.ini).

Two parts:

1. **Set-up check, before collection.** rclpy must import, every console script of our
   packages must stand next to the interpreter, and every node executable must be in the
   colcon install tree. If one is missing the session stops at once with one message that
   names the missing piece and the set-up step that makes it (``make setup``), instead of
   skipping half the suite or failing somewhere unrelated.
2. **No silent skips.** A test that skips fails, unless it carries
   ``@pytest.mark.machine("why it depends on the machine")``. Allowed skips are listed in
   the run's summary with their reasons. A skip while collecting a module (a module-level
   ``pytest.importorskip``) always fails: the module never gets to declare the marker.

``YOUBOT_SKIP_SETUP_CHECK=1`` turns part 1 off (the rule's own tests use it for throwaway
test files); nothing else does.
"""

from __future__ import annotations

import importlib
import os
import sys
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES_DIR = ROOT / "ros2_ws" / "src"
INSTALL_DIR = ROOT / "ros2_ws" / "install"
MARKER = "machine"



def _packages() -> list[str]:
    return sorted(p.parent.name for p in PACKAGES_DIR.glob("*/package.xml"))


def _console_scripts(package: str) -> list[str]:
    try:
        dist = metadata.distribution(package)
    except metadata.PackageNotFoundError:
        return []
    return sorted(ep.name for ep in dist.entry_points if ep.group == "console_scripts")


def setup_problems() -> list[str]:
    """What ``make setup`` should have made and did not, one sentence each (empty when complete)."""
    problems: list[str] = []
    try:
        importlib.import_module("rclpy")
    except ImportError as exc:
        problems.append(
            f"rclpy cannot be imported ({type(exc).__name__}: {exc}): the ROS 2 Python packages are not in "
            f"{sys.executable}'s environment. Step missing: `make setup` (pip install -r requirements.txt into .venv)."
        )
    bindir = Path(sys.executable).parent
    for package in _packages():
        try:
            metadata.distribution(package)
        except metadata.PackageNotFoundError:
            problems.append(
                f"package {package!r} is not installed in {sys.executable}'s environment. Step missing: "
                f"`make setup` (pip install -e ros2_ws/src/{package})."
            )
            continue
        missing = [s for s in _console_scripts(package) if not (bindir / s).is_file()]
        if missing:
            problems.append(
                f"console scripts {', '.join(missing)} of {package!r} are not in {bindir}. Step missing: "
                f"`make setup` (pip install -e ros2_ws/src/{package})."
            )
        exes = [s for s in _console_scripts(package) if not (INSTALL_DIR / package / "lib" / package / s).is_file()]
        if exes:
            problems.append(
                f"the colcon install tree lacks {package}'s executables ({', '.join(exes)}) under "
                f"{INSTALL_DIR / package / 'lib' / package}. Step missing: `make setup` (colcon build)."
            )
    return problems


def _reason(longrepr: object) -> str:
    text = longrepr[2] if isinstance(longrepr, tuple) else str(longrepr)
    return text.removeprefix("Skipped: ")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        f"{MARKER}(reason): the test genuinely depends on the machine (root, an optional tool) and may skip; "
        "the reason is listed in the run's summary. Any other skip fails the run.",
    )


def pytest_sessionstart(session: pytest.Session) -> None:
    if os.environ.get("YOUBOT_SKIP_SETUP_CHECK") == "1" or hasattr(session.config, "workerinput"):
        return  # xdist workers: the controller already checked the same environment
    problems = setup_problems()
    if problems:
        pytest.exit("the test environment is not set up:\n  - " + "\n  - ".join(problems), returncode=4)


def _machine_reason(item: pytest.Item) -> str | None:
    mark = item.get_closest_marker(MARKER)
    if mark is None:
        return None
    return str(mark.args[0] if mark.args else mark.kwargs.get("reason", "machine-dependent"))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    outcome = yield
    report = outcome.get_result()
    if not report.skipped or hasattr(report, "wasxfail"):
        return
    reason = _reason(report.longrepr)
    if _machine_reason(item) is not None:
        report.user_properties.append(("machine_skip", reason))
        return
    report.outcome = "failed"
    report.longrepr = (
        f"{item.nodeid} skipped ({reason}), but a test the product requires never skips. Fix the set-up, or, "
        f"if the test genuinely depends on the machine, mark it @pytest.mark.{MARKER}(\"why\")."
    )


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector: pytest.Collector):
    outcome = yield
    report = outcome.get_result()
    if report.skipped:
        reason = _reason(report.longrepr)
        report.outcome = "failed"
        report.longrepr = (
            f"{collector.nodeid} skipped while collecting ({reason}); a test module the product requires never "
            f"skips. Mark single tests @pytest.mark.{MARKER}(\"why\") instead."
        )


@pytest.hookimpl(trylast=True)
def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    allowed = sorted((r.nodeid, reason) for r in terminalreporter.stats.get("skipped", [])
                     for key, reason in getattr(r, "user_properties", ()) if key == "machine_skip")
    if allowed:
        terminalreporter.section("machine-dependent skips (allowed)")
        for nodeid, reason in allowed:
            terminalreporter.line(f"{nodeid}: {reason}")
