from tests.node_rig import probe  # noqa: F401 - the per-node tests' probe fixture
