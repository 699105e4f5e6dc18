"""The helm's information buffer: what every behavior reads (shared/notes/seed-behaviors.md §8.2).

For each variable it keeps the latest value (a `str` or a `float`), the time of the last update,
and every value received since the last helm iteration ("deltas", oldest first). The helm fills
it from mail before an iteration and from its own posts after one, and clears the deltas at the
end of each iteration, so all behaviors of one iteration see the same snapshot.

`values` is a plain dict, handed as is to the condition and mode evaluators (`ivpc.ir.evaluate`),
which is why the buffer keeps one typed value per name: MOOS locks a variable's type at its first
write, so a name never holds both kinds.
"""

from __future__ import annotations

Value = str | float


class InfoBuffer:
    def __init__(self) -> None:
        self.values: dict[str, Value] = {}
        self.updated: dict[str, float] = {}
        self.deltas: dict[str, list[Value]] = {}
        self.now: float = 0.0

    def set(self, var: str, value: Value, time: float | None = None) -> None:
        """Record a new value of `var` (at `time`, default the buffer's current time)."""
        self.values[var] = value
        self.updated[var] = self.now if time is None else time
        self.deltas.setdefault(var, []).append(value)

    def get(self, var: str) -> Value | None:
        return self.values.get(var)

    def double(self, var: str) -> float | None:
        value = self.values.get(var)
        return value if isinstance(value, float) else None

    def string(self, var: str) -> str | None:
        value = self.values.get(var)
        return value if isinstance(value, str) else None

    def time_since(self, var: str) -> float | None:
        """Seconds since `var` was last updated (0 for this iteration's mail), None if never."""
        stamp = self.updated.get(var)
        return None if stamp is None else max(0.0, self.now - stamp)

    def all_since_last_iteration(self, var: str) -> list[Value]:
        return list(self.deltas.get(var, ()))

    def has(self, var: str) -> bool:
        return var in self.values

    def clear_deltas(self) -> None:
        self.deltas.clear()
