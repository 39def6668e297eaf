"""Arithmetic on named parameters, so that a vehicle YAML states each number once.

A numeric field of a vehicle description may be a number or a string such as
``'-(bogie_centre + half_wheelbase)'`` or ``'k_primary / 2'``; the names are the entries of
the description's ``parameters`` mapping (evaluated in order, so a parameter may use the
ones before it). Only numbers, names, + - * / ** and the functions below are accepted: the
text is parsed with :mod:`ast` and walked, never passed to ``eval``.

Arithmetic is done in floating point, so that no expression can run for long: ``10 ** 10 ** 10``
in integers would take minutes and gigabytes, in floats it overflows at once and is reported.
Texts longer than :data:`MAX_EXPRESSION_LENGTH` are refused.
"""

import ast
import math
import operator

from ride_comfort_ros.vehicles.errors import VehicleModelError

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}
MAX_EXPRESSION_LENGTH = 500
_FUNCTIONS = {
    'sqrt': math.sqrt, 'sin': math.sin, 'cos': math.cos, 'tan': math.tan,
    'radians': math.radians, 'pi': math.pi,
}


def evaluate_number(value, names: dict, *, where: str) -> float:
    """The float value of a number or of an arithmetic expression over ``names``.

    Parameters
    ----------
    value : float, int or str
        The field as written in the description.
    names : dict
        Parameter values available to expressions (SI units).
    where : str
        Dotted key of the field, used in error messages.

    Returns
    -------
    float

    Raises
    ------
    VehicleModelError
        If the value is neither a number nor a valid expression, or names an unknown
        parameter.
    """
    if isinstance(value, bool):
        raise VehicleModelError(f'{where}: expected a number, got {value!r}')
    if isinstance(value, (int, float)):
        try:
            number = float(value)
        except OverflowError:
            raise VehicleModelError(f'{where}: the integer {str(value)[:20]}... is too large') \
                from None
        if not math.isfinite(number):
            raise VehicleModelError(f'{where}: expected a finite number, got {value!r}')
        return number
    if not isinstance(value, str):
        raise VehicleModelError(
            f'{where}: expected a number or an expression string, got {value!r}')
    if len(value) > MAX_EXPRESSION_LENGTH:
        raise VehicleModelError(
            f'{where}: expression of {len(value)} characters; at most {MAX_EXPRESSION_LENGTH}')
    try:
        tree = ast.parse(value, mode='eval')
    except SyntaxError as error:
        raise VehicleModelError(f'{where}: cannot parse expression {value!r}: {error.msg}') \
            from None
    try:
        result = _walk(tree.body, names, value, where)
    except OverflowError:
        raise VehicleModelError(f'{where}: expression {value!r} overflows') from None
    except RecursionError:
        raise VehicleModelError(f'{where}: expression {value!r} is nested too deeply') from None
    if not math.isfinite(result):
        raise VehicleModelError(f'{where}: expression {value!r} is not finite ({result})')
    return float(result)


def _walk(node, names, text, where):
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
            and not isinstance(node.value, bool):
        return float(node.value)
    if isinstance(node, ast.Name):
        if node.id in names:
            return names[node.id]
        if node.id in _FUNCTIONS and not callable(_FUNCTIONS[node.id]):
            return _FUNCTIONS[node.id]
        raise VehicleModelError(
            f'{where}: unknown name {node.id!r} in {text!r} '
            f'(known parameters: {", ".join(sorted(names)) or "none"})')
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left = _walk(node.left, names, text, where)
        right = _walk(node.right, names, text, where)
        try:
            result = _BINARY[type(node.op)](left, right)
        except ZeroDivisionError:
            raise VehicleModelError(f'{where}: division by zero in {text!r}') from None
        if isinstance(result, complex):   # a negative number to a fractional power
            raise VehicleModelError(f'{where}: {text!r} has no real value')
        return result
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_walk(node.operand, names, text, where))
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
            and callable(_FUNCTIONS.get(node.func.id)) and len(node.args) == 1 \
            and not node.keywords:
        argument = _walk(node.args[0], names, text, where)
        try:
            return _FUNCTIONS[node.func.id](argument)
        except ValueError:
            raise VehicleModelError(
                f'{where}: {node.func.id}({argument:g}) is not defined, in {text!r}') from None
    raise VehicleModelError(
        f'{where}: only numbers, parameter names, + - * / ** and '
        f'{", ".join(k for k, v in _FUNCTIONS.items() if callable(v))} are allowed, '
        f'got {text!r}')
