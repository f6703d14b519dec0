"""Exceptions a user of the lift can cause. Each names the bad value and what is allowed."""

from youbot_core.errors import ConfigError


class ScenarioError(ConfigError):
    """A scenario file is malformed: the message names the file, the line or field, and what is allowed."""


class FaultNameError(ConfigError):
    """An unknown fault name was given to inject."""
