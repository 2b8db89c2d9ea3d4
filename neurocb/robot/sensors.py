"""Dead time as a delay line over control cycles (docs/model.md §1: τ, command delay)."""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

T = TypeVar("T")

__all__ = ["DelayLine"]


class DelayLine(Generic[T]):
    """Release each pushed item exactly `delay` pushes later.

    Parameters
    ----------
    delay : int
        Dead time in control cycles (0: an item is released on the push that brings it).
    fill : T
        What the line holds before anything was pushed: the state the system was at rest in.
    """

    def __init__(self, delay: int, fill: T) -> None:
        if delay < 0:
            raise ValueError(f"delay must be >= 0 cycles, got {delay}")
        self.delay = delay
        self._items: deque[T] = deque([fill] * delay, maxlen=delay + 1)

    def push(self, item: T) -> T:
        """Insert `item` and return the one captured `delay` pushes ago."""
        self._items.append(item)
        return self._items.popleft()
