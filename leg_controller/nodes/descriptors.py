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

"""ROS side of the parameter tables of :mod:`leg_controller.tables`.

:func:`descriptor` turns one :class:`~leg_controller.model.params.Spec` into a
``ParameterDescriptor`` (description with the allowed values, range, ``read_only``), and
:func:`declare_table` declares a whole table on a node, checks every value against its
Spec and returns them. rclpy then refuses a run-time change of a read-only parameter
itself (``describe_parameters`` reports it as such), and enforces the ranges.
"""

from typing import Any, Dict, Iterable, Mapping, Optional

from rcl_interfaces.msg import (
    FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from leg_controller.model.params import check_value, ParameterError, Spec

_TYPES = {'float': ParameterType.PARAMETER_DOUBLE, 'int': ParameterType.PARAMETER_INTEGER,
          'bool': ParameterType.PARAMETER_BOOL, 'str': ParameterType.PARAMETER_STRING,
          'floats': ParameterType.PARAMETER_DOUBLE_ARRAY,
          'strs': ParameterType.PARAMETER_STRING_ARRAY}


def descriptor(spec: Spec) -> ParameterDescriptor:
    """Return the ROS descriptor of ``spec``: description, type, range and read-only flag.

    A range is given for scalar numbers with both bounds (ROS ranges are closed; an open
    bound of the Spec is enforced by :func:`check_value`).
    """
    d = ParameterDescriptor(description=spec.description, type=_TYPES[spec.kind],
                            read_only=spec.read_only,
                            additional_constraints=f'allowed: {spec.allowed()}')
    if spec.low is not None and spec.high is not None:
        if spec.kind == 'int':
            d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                            step=1)]
        elif spec.kind == 'float':
            d.floating_point_range = [FloatingPointRange(
                from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    return d


def ros_value(spec: Spec, value: Any) -> Any:
    """Return the default ``value`` as rclpy declares it.

    A list for the list kinds; the parameter type itself where the value would not tell it
    (no default, or an empty list, which rclpy would take for a byte array).
    """
    if value is None or (spec.kind in ('floats', 'strs') and len(value) == 0):
        return Parameter.Type(_TYPES[spec.kind])
    return list(value) if spec.kind in ('floats', 'strs') else value


def declare_table(node: Node, specs: Mapping[str, Spec],
                  defaults: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """Declare every parameter of ``specs`` on ``node``; return the checked values.

    ``defaults`` replaces some table defaults (e.g. per-leg ones). Values come from the
    node's overrides (``--ros-args -p``, ``--params-file``, ``parameter_overrides``) where
    given. A tuple is returned for the list kinds (``()`` for a list not given).

    Raises:
        ParameterError: a value of the wrong type or outside its range, naming the
            parameter and what is allowed.

    """
    out: Dict[str, Any] = {}
    for name, spec in specs.items():
        default = (defaults or {}).get(name, spec.default)
        try:
            value = node.declare_parameter(name, ros_value(spec, default),
                                           descriptor(spec)).value
        except InvalidParameterValueException as exc:
            raise ParameterError(f'parameter {name!r}: {exc}; allowed: {spec.allowed()}'
                                 ) from None
        except InvalidParameterTypeException as exc:
            raise ParameterError(
                f'parameter {name!r} has the wrong type ({exc}); allowed: {spec.allowed()}'
                + (' (write e.g. 10.0, not 10)' if spec.kind in ('float', 'floats') else '')
            ) from None
        if value is None:  # declared by type only and not given
            if spec.kind != 'strs':
                raise ParameterError(f'parameter {name!r} must be given; allowed: '
                                     f'{spec.allowed()}')
            value = ()
        out[name] = check_value(name, spec, value)
    return out


def check_changes(specs: Mapping[str, Spec], params: Iterable[Parameter]) -> SetParametersResult:
    """Return the on-set verdict for a run-time change: refused at the first bad value.

    Names outside ``specs`` pass (rclpy's own, such as ``use_sim_time``); rclpy has refused
    read-only ones already.
    """
    for p in params:
        spec = specs.get(p.name)
        if spec is None:
            continue
        try:
            check_value(p.name, spec, p.value)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
    return SetParametersResult(successful=True)
