"""Layouts of flat vectors: named blocks of given widths, offsets computed, never typed.

The compiled laws read their gains from a packed parameter vector ``p`` and keep
their state in a flat ``xc``. A :class:`Layout` is the ordered list of the blocks of
such a vector; offsets, sizes and signal names all come from it, so that no offset
is numbered by hand and no width is written twice.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from gyroctl.errors import ParameterError

__all__ = ["Layout"]


class Layout:
    """An ordered layout of named blocks in a flat vector.

    Parameters
    ----------
    blocks : iterable of (str, int)
        Block names and widths, in order (a width may be 0: the block is absent).
    """

    def __init__(self, blocks: Iterable[tuple[str, int]]):
        self.blocks: tuple[tuple[str, int], ...] = tuple((str(n), int(w)) for n, w in blocks)
        names = [n for n, _ in self.blocks]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate block names in {names}")
        if any(w < 0 for _, w in self.blocks):
            raise ValueError(f"negative width in {self.blocks}")
        self._offsets = {}
        at = 0
        for name, width in self.blocks:
            self._offsets[name] = at
            at += width
        self.size: int = at
        """Total length of the vector."""

    def __repr__(self) -> str:
        return f"Layout({list(self.blocks)!r})"

    def __eq__(self, other) -> bool:
        return isinstance(other, Layout) and self.blocks == other.blocks

    def __hash__(self) -> int:
        return hash(self.blocks)

    def offset(self, name: str) -> int:
        """Index of the first entry of block ``name``.

        Parameters
        ----------
        name : str
            The block's name.

        Returns
        -------
        int
        """
        return self._offsets[name]

    def width(self, name: str) -> int:
        """Number of entries of block ``name``.

        Parameters
        ----------
        name : str
            The block's name.

        Returns
        -------
        int
        """
        return dict(self.blocks)[name]

    def slice(self, name: str) -> slice:
        """The entries of block ``name``.

        Parameters
        ----------
        name : str
            The block's name.

        Returns
        -------
        slice
        """
        start = self._offsets[name]
        return slice(start, start + self.width(name))

    def extended(self, *blocks: tuple[str, int]) -> Layout:
        """This layout with more blocks at the end.

        Parameters
        ----------
        *blocks : tuple of (str, int)
            ``(name, width)`` of each new block.

        Returns
        -------
        Layout
        """
        return Layout((*self.blocks, *blocks))

    def signal_names(self) -> tuple[str, ...]:
        """One name per entry: ``block[i]`` for a block of several entries or one."""
        return tuple(f"{name}[{i}]" for name, width in self.blocks for i in range(width))

    def pack(self, values: dict) -> np.ndarray:
        """A vector with each block filled from ``values[name]`` (missing blocks: 0).

        Parameters
        ----------
        values : dict
            Block name -> a number or a sequence of the block's width.

        Returns
        -------
        numpy.ndarray

        Raises
        ------
        KeyError
            For a name that is not a block.
        ValueError
            For a value whose length is not the block's width.
        """
        out = np.zeros(self.size)
        for name, value in values.items():
            sl = self.slice(name)
            entries = np.atleast_1d(np.asarray(value, dtype=float)).ravel()
            if entries.size != sl.stop - sl.start:
                raise ValueError(f"block {name!r} has width {sl.stop - sl.start}, "
                                 f"got {entries.size} values")
            out[sl] = entries
        return out

    def check(self, vector, what: str) -> np.ndarray:
        """``vector`` as a contiguous float array of this layout's size.

        Parameters
        ----------
        vector : array_like
            The vector.
        what : str
            Its name in the error message (``"parameters"``).

        Returns
        -------
        numpy.ndarray

        Raises
        ------
        ParameterError
            If its length is not :attr:`size`: a compiled law would read or write past
            the end of the array.
        """
        arr = np.ascontiguousarray(vector, dtype=float).ravel()
        if arr.size != self.size:
            raise ParameterError(what, f"{arr.size} entries",
                                 f"have {self.size} entries (layout {self!r})")
        return arr
