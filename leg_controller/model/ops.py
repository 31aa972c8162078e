# Copyright 2026 The leg_controller Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""The few elementwise NumPy operations of the model, without NumPy on Python scalars.

The mechanisms (:mod:`leg_controller.model.mechanisms`) are written once, for a leg node's
scalars and for the batch simulator's arrays alike. On arrays the functions here are
NumPy's own. On Python ``float`` (and ``bool``) arguments they are computed with Python's
operators, which are the same IEEE-754 double operations, and give exactly what NumPy
gives, signs of zero, ties and NaN included (``test/test_model_ops.py`` checks every
combination of ``0.0, -0.0, +-1, +-20, nan`` and random values against NumPy). A NumPy
ufunc called on a Python float costs about 1 us, more than the arithmetic of a whole
mechanism; a leg steps its model once per tick, so on that path the difference is most of
the model's cost.

The rules that NumPy applies, and that the scalar branches copy:

- ``minimum(a, b)``: ``a`` where ``a < b`` or ``a`` is NaN, else ``b`` (a tie, e.g. ``0.0``
  and ``-0.0``, gives ``b``); ``maximum`` likewise with ``a > b``.
- ``clip(x, lo, hi)`` with Python-float bounds (as the model calls it): ``x`` where
  ``x >= lo`` or ``x`` is NaN, else ``lo`` (a tie gives the value), then the same against
  ``hi`` with ``<=``. (NumPy itself treats a tie of zeros otherwise when the bounds are
  arrays.)
- ``rint``: round half to even, keeping the sign of the argument (``rint(-0.2) == -0.0``).
- ``logical_not`` / ``add`` / ``multiply``: the operators (a ``bool`` after a float counts as
  0.0 or 1.0).

The Python branch is taken when the first argument is a Python ``float`` (``bool`` for
``logical_not``) and the others are Python floats or bools, as on a leg's path; any other
call (an array, a NumPy scalar, an ``out`` array) goes to NumPy unchanged.
"""

import math
from typing import Any

import numpy as np

# The clip ufunc itself: one pass, without np.clip's Python-level overhead (NumPy 2 keeps it
# in numpy._core.umath, NumPy 1 in numpy.core.umath; np.clip is the fallback).
_umath: Any = getattr(getattr(np, '_core', None), 'umath', None) or getattr(
    getattr(np, 'core', None), 'umath', None)
np_clip: Any = getattr(_umath, 'clip', None) or np.clip
"""NumPy's clip ufunc (arrays and NumPy scalars; :func:`clip` dispatches to it)."""


def minimum(a: Any, b: Any, out: Any = None) -> Any:
    """Return NumPy's elementwise minimum, exactly; without NumPy for a Python float first.

    ``b`` may then be a Python float or bool (as 0.0 or 1.0).
    """
    if type(a) is float and out is None:
        tb = type(b)
        if tb is float or tb is bool:
            return a if a < b or a != a else float(b)
    return np.minimum(a, b, out=out)


def maximum(a: Any, b: Any, out: Any = None) -> Any:
    """Return NumPy's elementwise maximum, exactly; without NumPy for a Python float first.

    ``b`` may then be a Python float or bool (as 0.0 or 1.0).
    """
    if type(a) is float and out is None:
        tb = type(b)
        if tb is float or tb is bool:
            return a if a > b or a != a else float(b)
    return np.maximum(a, b, out=out)


def clip(x: Any, low: Any, high: Any) -> Any:
    """Return NumPy's clip of ``x`` to [low, high], exactly; without NumPy for Python floats."""
    if type(x) is float and type(low) is float and type(high) is float:
        y = x if x >= low or x != x else low
        return y if y <= high or y != y else high
    return np_clip(x, low, high)


def rint(x: Any) -> Any:
    """Round to the nearest integer as NumPy does (half to even, sign kept), as a float."""
    if type(x) is float:
        if not math.isfinite(x):
            return x
        return math.copysign(float(round(x)), x)
    return np.rint(x)


def logical_not(a: Any) -> Any:
    """Return NumPy's logical negation; ``not a`` for a Python ``bool``."""
    if type(a) is bool:
        return not a
    return np.logical_not(a)


def add(a: Any, b: Any, out: Any = None) -> Any:
    """Return NumPy's sum of ``a`` and ``b``; ``a + b`` for two Python floats."""
    if out is None and type(a) is float and type(b) is float:
        return a + b
    return np.add(a, b, out=out)


def multiply(a: Any, b: Any, out: Any = None) -> Any:
    """Return NumPy's product of ``a`` and ``b``; ``a * b`` for a Python float ``a``.

    ``b`` may then be a Python float or bool (as 0.0 or 1.0).
    """
    if out is None and type(a) is float:
        tb = type(b)
        if tb is float or tb is bool:
            return a * b
    return np.multiply(a, b, out=out)


def asarray(a: Any) -> Any:
    """Return a Python ``float``/``bool`` itself, anything else as a NumPy array."""
    t = type(a)
    return a if t is float or t is bool else np.asarray(a)
