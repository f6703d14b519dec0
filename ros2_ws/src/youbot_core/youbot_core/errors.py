"""Exceptions a user can cause. Each names the bad value and what is allowed."""


class YoubotError(ValueError):
    """Base class of every error raised on bad user input by youbot_core."""


class ConfigError(YoubotError):
    """A parameter file or parameter value is malformed, unknown or out of range."""


class InputError(YoubotError):
    """An argument has the wrong shape, a non-finite value, or is not a valid pose."""


class UnreachableError(YoubotError):
    """A task asks for a pose the robot cannot reach (for example a cube in mid-air)."""


class KernelError(YoubotError):
    """YOUBOT_KERNEL=compiled was asked for, and the compiled kernel cannot load."""
