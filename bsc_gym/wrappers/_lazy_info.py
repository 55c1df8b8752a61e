"""An ``info`` dict some of whose entries are computed when it is first read.

A wrapper that logs something costly nobody may read (manual mode's prediction,
:class:`~bsc_gym.wrappers.BlendedSharedControl`) puts :data:`PENDING` in those entries
and a function that computes them. The first read of one of them (``info[key]``,
``get``), or of the dict as a whole (``items``/``values``, a copy, ``{**info}``,
``dict(info)``, ``==``, ``repr``, pickling), fills them all in; from then on it holds the
very values an eager ``info`` would (same keys, same order). Reading another entry
(``info["q"]``) computes nothing. Keys and ``len`` are there from the start.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Any


class _Pending:
    """Marks an entry not computed yet (only code that bypasses ``dict``'s methods sees it)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "<pending>"


#: The value of a not-yet-computed entry of a :class:`LazyInfo`.
PENDING: Any = _Pending()


class LazyInfo(dict):
    """A ``dict`` whose :data:`PENDING` entries ``fill()`` computes on the first read.

    Args:
        data: the entries (a :data:`PENDING` value marks a computed one).
        fill: returns the computed entries by key; called once, on the first read. An
            entry set or deleted before that is left as it is.
    """

    __slots__ = ("_fill",)

    def __init__(self, data: Mapping[str, Any], fill: Callable[[], Mapping[str, Any]]) -> None:
        dict.__init__(self, data)
        self._fill: Callable[[], Mapping[str, Any]] | None = fill

    def _filled(self) -> LazyInfo:
        fill = self._fill
        if fill is not None:
            self._fill = None
            for key, value in fill().items():
                if dict.get(self, key) is PENDING:
                    dict.__setitem__(self, key, value)  # same key: the order is kept
        return self

    def __getitem__(self, key: Any) -> Any:
        value = dict.__getitem__(self, key)
        return dict.__getitem__(self._filled(), key) if value is PENDING else value

    def get(self, key: Any, default: Any = None) -> Any:  # noqa: D102
        value = dict.get(self, key, default)
        return dict.get(self._filled(), key, default) if value is PENDING else value

    def __iter__(self) -> Iterator[Any]:
        # an overridden __iter__ keeps dict(info), {**info} and update(info) on the
        # keys-and-__getitem__ path instead of copying the raw entries
        return dict.__iter__(self)

    def items(self) -> Any:  # noqa: D102
        return dict.items(self._filled())

    def values(self) -> Any:  # noqa: D102
        return dict.values(self._filled())

    def copy(self) -> dict[Any, Any]:  # noqa: D102
        return dict(self._filled())

    def pop(self, *args: Any) -> Any:  # noqa: D102
        return dict.pop(self._filled(), *args)

    def popitem(self) -> tuple[Any, Any]:  # noqa: D102
        return dict.popitem(self._filled())

    def setdefault(self, key: Any, default: Any = None) -> Any:  # noqa: D102
        return dict.setdefault(self._filled(), key, default)

    def __eq__(self, other: object) -> bool:
        return dict.__eq__(self._filled(), other)

    def __ne__(self, other: object) -> bool:
        return dict.__ne__(self._filled(), other)

    __hash__ = None

    def __or__(self, other: Any) -> Any:
        return dict.__or__(self._filled(), other)

    def __ror__(self, other: Any) -> Any:
        return dict.__ror__(self._filled(), other)

    def __repr__(self) -> str:
        return dict.__repr__(self._filled())

    def __reduce__(self) -> tuple[Any, ...]:
        return (dict, (dict(self._filled()),))  # pickles (and copies) as a plain dict
