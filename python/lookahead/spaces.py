"""Action and observation spaces with Gymnasium's attributes and semantics.

``Discrete(n)`` holds the integers ``start .. start + n - 1`` (dtype int64);
``Box(low, high, shape, dtype)`` holds arrays of ``shape`` between the
bounds (float32 for the worlds here). Each space owns a NumPy generator for
``sample()``, seeded by ``seed()`` the way Gymnasium seeds its spaces, so a
seeded space samples the same values as Gymnasium's for the same seed.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = ["Space", "Discrete", "Box"]


class Space:
    """The common part of every space: shape, dtype and a seeded generator."""

    def __init__(self, shape: Optional[Sequence[int]], dtype: Any, seed: Optional[int] = None):
        self._shape = None if shape is None else tuple(int(d) for d in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random: Optional[np.random.Generator] = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self) -> Optional[Tuple[int, ...]]:
        return self._shape

    @property
    def np_random(self) -> np.random.Generator:
        """The generator behind ``sample()``; seeded from entropy on first use."""
        if self._np_random is None:
            self.seed()
        assert self._np_random is not None
        return self._np_random

    def seed(self, seed: Optional[int] = None) -> list:
        """Reseeds ``sample()``; returns ``[seed]`` as Gymnasium does."""
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
            from . import Error

            raise Error(f"space seed must be a non-negative integer or None, got {seed!r}")
        seq = np.random.SeedSequence(None if seed is None else int(seed))
        self._np_random = np.random.Generator(np.random.PCG64(seq))
        return [int(seq.entropy)]

    def sample(self, mask: Any = None) -> Any:
        raise NotImplementedError

    def contains(self, x: Any) -> bool:
        raise NotImplementedError

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)

    @property
    def is_np_flattenable(self) -> bool:
        return True


class Discrete(Space):
    """The integers ``start, …, start + n - 1`` (Gymnasium's ``Discrete``)."""

    def __init__(self, n: int, seed: Optional[int] = None, start: int = 0):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n <= 0:
            from . import Error

            raise Error(f"Discrete: n = {n!r} must be a positive integer")
        self.n = np.int64(n)
        self.start = np.int64(start)
        super().__init__((), np.int64, seed)

    def sample(self, mask: Any = None) -> np.int64:
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (int(self.n),) or mask.dtype != np.int8:
                from . import Error

                raise Error(f"Discrete.sample: mask must be an int8 array of shape ({int(self.n)},)")
            valid = np.flatnonzero(mask == 1)
            if valid.size == 0:
                return self.start
            return np.int64(self.start + self.np_random.choice(valid))
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x: Any) -> bool:
        if isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_)):
            value = np.int64(x)
        elif isinstance(x, (np.generic, np.ndarray)) and np.issubdtype(x.dtype, np.integer) and x.shape == ():
            value = np.int64(x)
        else:
            return False
        return bool(self.start <= value < self.start + self.n)

    def __repr__(self) -> str:
        if self.start != 0:
            return f"Discrete({int(self.n)}, start={int(self.start)})"
        return f"Discrete({int(self.n)})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Discrete) and self.n == other.n and self.start == other.start


class Box(Space):
    """Arrays of ``shape`` with ``low <= x <= high`` (Gymnasium's ``Box``)."""

    def __init__(
        self,
        low: Union[float, np.ndarray],
        high: Union[float, np.ndarray],
        shape: Optional[Sequence[int]] = None,
        dtype: Any = np.float32,
        seed: Optional[int] = None,
    ):
        from . import Error

        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) > 0 else np.shape(high)
        shape = tuple(int(d) for d in shape)
        low_a = np.full(shape, low, dtype=dtype) if np.ndim(low) == 0 else np.asarray(low, dtype=dtype)
        high_a = np.full(shape, high, dtype=dtype) if np.ndim(high) == 0 else np.asarray(high, dtype=dtype)
        if low_a.shape != shape or high_a.shape != shape:
            raise Error(f"Box: low {low_a.shape} and high {high_a.shape} must have shape {shape}")
        if np.any(np.isnan(low_a)) or np.any(np.isnan(high_a)) or np.any(low_a > high_a):
            raise Error(f"Box: bounds must satisfy low <= high, got low={low_a}, high={high_a}")
        self.low = low_a
        self.high = high_a
        self.bounded_below = np.isfinite(low_a) & (low_a > np.finfo(dtype).min if dtype.kind == "f" else True)
        self.bounded_above = np.isfinite(high_a) & (high_a < np.finfo(dtype).max if dtype.kind == "f" else True)
        super().__init__(shape, dtype, seed)

    @property
    def shape(self) -> Tuple[int, ...]:
        assert self._shape is not None
        return self._shape

    def is_bounded(self, manner: str = "both") -> bool:
        below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
        return {"both": below and above, "below": below, "above": above}[manner]

    def sample(self, mask: Any = None) -> np.ndarray:
        """Uniform in each bounded coordinate; normal, exponential or shifted
        exponential in the unbounded ones, as Gymnasium samples them."""
        high = self.high.astype(np.float64) if self.dtype.kind == "f" else self.high.astype(np.int64) + 1
        sample = np.empty(self.shape)
        unbounded = ~self.bounded_below & ~self.bounded_above
        upp = ~self.bounded_below & self.bounded_above
        low = ~self.bounded_above & self.bounded_below
        bounded = self.bounded_below & self.bounded_above
        rng = self.np_random
        sample[unbounded] = rng.normal(size=unbounded[unbounded].shape)
        sample[low] = rng.exponential(size=low[low].shape) + self.low[low]
        sample[upp] = -rng.exponential(size=upp[upp].shape) + high[upp]
        sample[bounded] = rng.uniform(low=self.low[bounded], high=high[bounded], size=bounded[bounded].shape)
        if self.dtype.kind in "iu":
            sample = np.floor(sample)
        return sample.astype(self.dtype)

    def contains(self, x: Any) -> bool:
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(
            np.can_cast(x.dtype, self.dtype)
            and x.shape == self.shape
            and np.all(x >= self.low)
            and np.all(x <= self.high)
        )

    def __repr__(self) -> str:
        def short(a: np.ndarray) -> str:
            return str(a.flat[0]) if a.size > 0 and np.all(a == a.flat[0]) else str(a)

        return f"Box({short(self.low)}, {short(self.high)}, {self.shape}, {self.dtype})"

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Box)
            and self.shape == other.shape
            and self.dtype == other.dtype
            and bool(np.allclose(self.low, other.low))
            and bool(np.allclose(self.high, other.high))
        )
