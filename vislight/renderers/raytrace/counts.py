"""What a render counts: rays by kind, seconds by stage, the deepest path weights."""

from __future__ import annotations

import dataclasses

#: Ray kinds counted in :attr:`RenderResult.stats`.
KINDS = ("primary", "shadow", "reflection", "refraction", "transparency")


@dataclasses.dataclass
class _Counts:
    rays: dict[str, int]
    seconds: dict[str, float]
    max_weight: dict[int, float]
    shadow_skipped: int = 0
    record: list | None = None
    pending_shadow: float = 0.0

    @classmethod
    def new(cls, record: bool) -> _Counts:
        return cls(
            {k: 0 for k in KINDS},
            {"intersect": 0.0, "shadow": 0.0, "shade": 0.0},
            {},
            0,
            [] if record else None,
        )

    def merge(self, other: _Counts) -> None:
        for k, v in other.rays.items():
            self.rays[k] += v
        for k, v in other.seconds.items():
            self.seconds[k] += v
        for k, v in other.max_weight.items():
            self.max_weight[k] = max(self.max_weight.get(k, 0.0), v)
        self.shadow_skipped += other.shadow_skipped
        if self.record is not None and other.record is not None:
            self.record.extend(other.record)
