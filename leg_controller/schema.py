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


"""The parameter schema: what a parameter may be, how a value is checked, and params files.

The leaf of the package (it imports nothing of ``leg_controller``): the model's parameters
(:data:`leg_controller.model.params.SPECS`) and every node's parameter table
(:mod:`leg_controller.tables`) are written as :class:`Spec` values; :func:`check_value`
validates a value against one and raises :class:`ParameterError` naming the parameter, the
value and what is allowed; :func:`read_params_file` reads a ROS 2 params file.
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np
import yaml


class ParameterError(ValueError):
    """A parameter value outside its allowed range, of the wrong type, or an unknown key."""


@dataclass(frozen=True)
class Spec:
    """What one parameter may be.

    Attributes:
        kind: ``'float'``, ``'int'``, ``'bool'``, ``'str'``, ``'floats'`` (a fixed-length
            list) or ``'strs'`` (a list of text of any length).
        default: the default value (a tuple for ``'floats'`` and ``'strs'``).
        description: one line with the unit, shown in ROS parameter descriptors.
        low: smallest allowed value (floats, ints), or ``None``.
        high: largest allowed value (floats, ints), or ``None``.
        low_open: the bound ``low`` itself is not allowed.
        high_open: the bound ``high`` itself is not allowed.
        length: the list length for ``'floats'``.
        choices: allowed strings for ``'str'``.
        read_only: fixed when the node starts; a change at run time is refused.

    """

    kind: str
    default: Any
    description: str
    low: Optional[float] = None
    high: Optional[float] = None
    low_open: bool = False
    high_open: bool = False
    length: int = 0
    choices: Tuple[str, ...] = ()
    read_only: bool = False

    def allowed(self) -> str:
        """Describe the allowed values in words, for error messages."""
        if self.kind == 'bool':
            return 'true or false'
        if self.kind == 'strs':
            return 'a list of text'
        if self.kind == 'str':
            if not self.choices:
                return 'any text'
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        lo = '-inf' if self.low is None else repr(self.low)
        hi = 'inf' if self.high is None else repr(self.high)
        rng = f'{"(" if self.low is None or self.low_open else "["}{lo}, {hi}' \
              f'{")" if self.high is None or self.high_open else "]"}'
        if self.kind == 'floats':
            return f'a list of {self.length} finite numbers, each in {rng}'
        if self.kind == 'int':
            return f'a whole number in {rng}'
        return f'a finite number in {rng}'


ParamValue = Union[float, int, bool, str, Tuple[float, ...], Tuple[str, ...]]


def check_value(name: str, spec: Spec, value: Any) -> ParamValue:
    """Validate ``value`` against ``spec`` and return it in canonical form.

    Raises:
        ParameterError: naming ``name``, the value and what is allowed.

    """

    def bad(why: str) -> ParameterError:
        return ParameterError(
            f'parameter {name!r} = {value!r} is invalid: {why}; allowed: {spec.allowed()}')

    def number(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise bad(f'expected a number, got {type(v).__name__}')
        f = float(v)
        if not math.isfinite(f):
            raise bad('not finite')
        if spec.low is not None and (f < spec.low or (spec.low_open and f == spec.low)):
            raise bad('below the allowed range')
        if spec.high is not None and (f > spec.high or (spec.high_open and f == spec.high)):
            raise bad('above the allowed range')
        return f

    if spec.kind == 'int':
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise bad(f'expected a whole number, got {type(value).__name__}')
        number(value)
        return int(value)
    if spec.kind == 'bool':
        if not isinstance(value, (bool, np.bool_)):
            raise bad(f'expected true or false, got {type(value).__name__}')
        return bool(value)
    if spec.kind == 'str':
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            raise bad('not an allowed choice')
        return value
    if spec.kind == 'strs':
        if isinstance(value, (str, bytes)) or not hasattr(value, '__len__') or not all(
                isinstance(v, str) for v in value):
            raise bad('expected a list of text')
        return tuple(value)
    if spec.kind == 'floats':
        if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
            raise bad(f'expected a list of {spec.length} numbers')
        if len(value) != spec.length:
            raise bad(f'expected {spec.length} values, got {len(value)}')
        return tuple(number(v) for v in value)
    return number(value)


def read_params_file(path: Union[str, Path], node: Optional[str] = None) -> Dict[str, Any]:
    """Return the merged ``ros__parameters`` of a params file for ``node`` (or ``/**``)."""
    p = Path(path)
    try:
        text = p.read_text(encoding='utf-8')
    except OSError as exc:
        raise ParameterError(f'cannot read params file {str(p)!r}: {exc.strerror}') from None
    except UnicodeDecodeError as exc:
        raise ParameterError(f'params file {str(p)!r} is not valid YAML: not UTF-8 text '
                             f'(byte {exc.start})') from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' (line {mark.line + 1}, column {mark.column + 1})' if mark else ''
        what = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
        raise ParameterError(f'params file {str(p)!r} is not valid YAML: {what}{where}') from None
    if not isinstance(doc, dict):
        raise ParameterError(
            f'params file {str(p)!r} must map node names to {{ros__parameters: ...}}')
    merged: Dict[str, Any] = {}
    sections = ['/**', '**']
    if node:
        sections += [node, '/' + node]
    for key in sections:
        section = doc.get(key)
        if section is None:
            continue
        if not isinstance(section, dict) or not isinstance(
                section.get('ros__parameters', {}), dict):
            raise ParameterError(
                f'params file {str(p)!r}: section {key!r} must hold a ros__parameters mapping')
        merged.update(section.get('ros__parameters') or {})
    if '/**' not in doc and '**' not in doc and not (node and (node in doc or '/' + node in doc)):
        raise ParameterError(
            f"params file {str(p)!r} has no '/**' section"
            + (f' and no {node!r} section' if node else ''))
    return merged
