"""The docker image's build, once per session: test_docker_image.py runs the README's commands against it, and
test_packaging.py checks the colcon install tree its ``colcon build`` step made (not --symlink-install, as a
user builds) instead of building a second one. Both modules are in the xdist group ``deploy_colcon_tree``, so
``make test`` (--dist loadgroup) runs them on one worker and the image is built once."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def host(tmp_path_factory):
    """A user's shell on the host, with the docker stand-in on PATH (tests/deploy/test_docker_image.py: Host)."""
    from .test_docker_image import new_host

    return new_host(tmp_path_factory.mktemp("docker"))


@pytest.fixture(scope="session")
def image(host) -> subprocess.CompletedProcess:
    """The README's ``docker build -f docker/Dockerfile -t youbot-capstone .``, run from the repository root."""
    from .test_docker_image import build_image

    return build_image(host)


@pytest.fixture(scope="session")
def image_install(host, image) -> Path:
    """The install base of the image's ``colcon build --base-paths src`` (the Dockerfile's step, run as written)."""
    from .test_docker_image import IMAGE

    install = host.store / IMAGE / "rootfs" / "ws" / "install"
    assert (install / "setup.bash").is_file(), f"the image's build made no colcon install tree at {install}"
    return install
