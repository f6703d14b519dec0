"""What can go wrong with a bag the user gives: each CLI prints the message as its one error line (exit 2)."""

from __future__ import annotations

from youbot_core.errors import InputError


class BagError(InputError):
    """The bag cannot be read or used: missing, not a bag, unreadable, empty, corrupt, or lacking a topic."""


class RecoverError(BagError):
    """youbot-bag-recover cannot recover it: not one MCAP file, nothing survived, or the output exists."""


class PlayError(BagError):
    """youbot-bag-play cannot play it as asked: a topic it lacks, a bad rate, window or clock."""
