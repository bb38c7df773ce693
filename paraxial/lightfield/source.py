"""Where the finder gets its rays: an in-memory light field or a file read in chunks.

The search needs only three things of a light field, so that is the whole interface of a
:class:`RaySource`:

- its length (rays after dropping invalid ones) and whether the rays carry colour;
- :meth:`RaySource.spread`: a subset of ``n`` rays spread over the whole file (no
  assumption that the file is shuffled), as fresh contiguous arrays;
- :meth:`RaySource.chunks`: every ray, in file order, in bundles of at most
  :data:`~paraxial.lightfield.refocus.CHUNK_RAYS` — which is all a refocus needs, since a
  refocused image is a sum of per-chunk histograms (``bincount`` is additive).

:class:`InMemorySource` wraps a :class:`~paraxial.lightfield.io.LightField` or
:class:`~paraxial.bundle.RayBundle`; :class:`paraxial.lightfield.stream.ChunkedSource` reads a
file lazily. Both refocus through the same :func:`~paraxial.lightfield.refocus.refocused_images`
in the same chunks, so their images are bit-identical.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator, Sequence

import numpy as np
from numpy.typing import NDArray

from .._validate import finite_scalar, positive_int, positive_scalar
from ..bundle import RayBundle
from ..limits import check_memory
from .io import LightField, as_bundle
from .refocus import Window, refocused_images


def spread_index(n_total: int, n: int) -> NDArray[np.intp] | slice:
    """Indices of ``min(n, n_total)`` rays spread evenly over ``n_total`` (a slice of all of
    them when ``n >= n_total``): a file written picture by picture still gives each picture
    its share."""
    if n >= n_total:
        return slice(0, n_total)
    return (np.arange(n, dtype=np.float64) * (n_total / n)).astype(np.intp)


#: Peak bytes of :meth:`RaySource.refocus_many` per pixel, charged once per distance and once
#: more for the chunk's images: 12 + 20·K B measured with tracemalloc (K = 1 to 4 distances,
#: 256² and 512² px; the float64 sums and the float32 images), rounded up.
REFOCUS_MANY_BYTES_PER_PIXEL = 24


class RaySource(ABC):
    """Rays the finder can subsample and refocus without holding them all (see module notes)."""

    #: Rays dropped because a coordinate or colour was NaN/inf.
    n_dropped: int = 0

    @abstractmethod
    def __len__(self) -> int:
        """Number of (valid) rays."""

    @property
    @abstractmethod
    def has_color(self) -> bool:
        """True if the rays carry RGB weights."""

    @abstractmethod
    def spread(self, n: int) -> RayBundle:
        """About ``min(n, len(self))`` rays spread over the whole source, positions and angles
        only (no colour), as fresh contiguous arrays the caller may modify."""

    @abstractmethod
    def chunks(self, *, color: bool) -> Iterator[RayBundle]:
        """Every ray in order, in bundles of at most ``CHUNK_RAYS`` (with colour if asked and
        present)."""

    def refocus_many(self, distances: Sequence[float], width: float, n_pixels: int, *,
                     color: bool = True, center: tuple[float, float] = (0.0, 0.0)
                     ) -> list[NDArray[np.float32]]:
        """:func:`~paraxial.lightfield.refocus.refocus` at several distances in one pass.

        Parameters and result as for ``refocus`` (one image per distance, same values).
        """
        ds = [finite_scalar("d", d) for d in distances]
        width = positive_scalar("width", width)
        n = positive_int("n_pixels", n_pixels)
        check_memory(f"n_pixels={n} ({n}² pixels) at {len(ds)} distances",
                     float(n) * n * (REFOCUS_MANY_BYTES_PER_PIXEL * (len(ds) + 1)))
        win = Window(finite_scalar("center[0]", center[0]),
                     finite_scalar("center[1]", center[1]), width)
        use_color = color and self.has_color
        k = 3 if use_color else 1
        sums = [[np.zeros((n, n)) for _ in range(k)] for _ in ds]
        for chunk in self.chunks(color=use_color):
            weights = tuple(chunk.color) if use_color else (None,)
            for acc, d in zip(sums, ds, strict=True):
                for a, img in zip(acc, refocused_images(chunk, d, win, n, weights), strict=True):
                    a += img
        out = []
        for acc in sums:
            if use_color:
                out.append(np.ascontiguousarray(np.stack(acc, axis=-1), dtype=np.float32))
            else:
                g = acc[0].astype(np.float32)
                out.append(np.repeat(g[:, :, None], 3, axis=2) if color else g)
        return out

    def refocus(self, d: float, width: float, n_pixels: int, *, color: bool = True,
                center: tuple[float, float] = (0.0, 0.0)) -> NDArray[np.float32]:
        """One refocused image (as :func:`~paraxial.lightfield.refocus.refocus`)."""
        return self.refocus_many([d], width, n_pixels, color=color, center=center)[0]


class InMemorySource(RaySource):
    """A light field held in memory."""

    def __init__(self, lf: LightField | RayBundle) -> None:
        self.bundle = as_bundle(lf)
        self.n_dropped = lf.n_dropped if isinstance(lf, LightField) else 0

    def __len__(self) -> int:
        return len(self.bundle)

    @property
    def has_color(self) -> bool:
        """True if the rays carry RGB weights."""
        return self.bundle.color is not None

    def spread(self, n: int) -> RayBundle:
        """``min(n, len)`` rays at :func:`spread_index`, copied."""
        idx = spread_index(len(self.bundle), max(int(n), 1))
        b = self.bundle
        return RayBundle._unchecked(*(np.array(a[idx], copy=True, order="C")
                                      for a in (b.x, b.y, b.theta_x, b.theta_y)), None)

    def chunks(self, *, color: bool) -> Iterator[RayBundle]:
        """The whole bundle at once (the refocus chunks it internally, identically)."""
        b = self.bundle
        yield b if color else RayBundle._unchecked(b.x, b.y, b.theta_x, b.theta_y, None)


class CountingSource(RaySource):
    """``inner`` with its reads counted, to check how often a finder reads the rays.

    Every call goes to ``inner``; the counts are plain attributes (start at 0):

    - ``passes``: :meth:`chunks` iterations begun (a full pass over the rays each, when
      run to the end), with ``chunks_read`` bundles and ``rays_read`` rays yielded in all;
    - ``spread_calls`` and ``spread_rays``: :meth:`spread` subsets asked for and rays
      returned.

    Parameters
    ----------
    inner : RaySource
        The source read (in memory or streamed).
    """

    def __init__(self, inner: RaySource) -> None:
        if not isinstance(inner, RaySource):
            raise TypeError(f"inner must be a RaySource, got {type(inner).__name__}")
        self.inner = inner
        self.n_dropped = inner.n_dropped
        self.passes = 0
        self.chunks_read = 0
        self.rays_read = 0
        self.spread_calls = 0
        self.spread_rays = 0

    def __len__(self) -> int:
        return len(self.inner)

    @property
    def has_color(self) -> bool:
        """True if the rays carry RGB weights."""
        return self.inner.has_color

    @property
    def full_passes(self) -> float:
        """Rays yielded by :meth:`chunks` over the number of rays (1.0 per completed pass)."""
        return self.rays_read / max(len(self), 1)

    def spread(self, n: int) -> RayBundle:
        """``inner.spread(n)``, counted."""
        b = self.inner.spread(n)
        self.spread_calls += 1
        self.spread_rays += len(b)
        return b

    def chunks(self, *, color: bool) -> Iterator[RayBundle]:
        """``inner.chunks(color=color)``, counted."""
        self.passes += 1
        for b in self.inner.chunks(color=color):
            self.chunks_read += 1
            self.rays_read += len(b)
            yield b


def as_source(lf: LightField | RayBundle | RaySource) -> RaySource:
    """A :class:`RaySource` for ``lf`` (a source passes through)."""
    if isinstance(lf, RaySource):
        return lf
    if isinstance(lf, LightField | RayBundle):
        return InMemorySource(lf)
    raise TypeError(f"lf must be a LightField, RayBundle or RaySource, got {type(lf).__name__}")
