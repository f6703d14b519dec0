"""The lift's outputs: what the PLC drives is what the plant's solenoids and pump contactor receive."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Coils:
    """Solenoids Y1 (raise), YN1 (lower), Y2 (clamp), YN2 (release) and the pump contactor."""

    y1: bool = False
    yn1: bool = False
    y2: bool = False
    yn2: bool = False
    pump: bool = False

    @property
    def any(self) -> bool:
        return self.y1 or self.yn1 or self.y2 or self.yn2 or self.pump


OFF = Coils()
