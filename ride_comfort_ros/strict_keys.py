"""Strict data files: a mapping may hold only the keys its layout names.

A misspelt key in a YAML file (``dampng:`` for ``damping:``, ``side:`` for ``sides:``) would
otherwise be ignored and its default used without a word: the vehicle loses its damping, the
spectrum becomes one-sided. Every level of a vehicle or profile description is checked here,
and the error names the dotted path of the key and the closest allowed one.
"""

import difflib


def check_keys(mapping: dict, allowed, *, where: str, error: type[Exception],
               required=(), file=None) -> None:
    """Raise ``error`` for a key of ``mapping`` not in ``allowed`` or a missing ``required`` one.

    Parameters
    ----------
    mapping : dict
        One level of a description.
    allowed, required : iterable of str
        The keys this level may hold, and those it must hold.
    where : str
        Dotted path of ``mapping`` in the description, for the message.
    error : type
        The exception class to raise (the subpackage's own).
    file : str, optional
        The file the description came from, put before the path.
    """
    allowed = tuple(allowed)
    head = f'{file}: ' if file else ''
    for key in mapping:
        if key not in allowed:
            raise error(f'{head}{_join(where, key)}: unknown key'
                        f'{did_you_mean(str(key), allowed)}; allowed here: {", ".join(allowed)}')
    missing = [key for key in required if key not in mapping]
    if missing:
        raise error(f'{head}{where or "top level"}: missing key(s) {", ".join(missing)}')


def did_you_mean(word: str, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices``, or an empty string."""
    by_lower = {str(choice).lower(): str(choice) for choice in choices}
    close = difflib.get_close_matches(word.lower(), list(by_lower), n=1, cutoff=0.6)
    return f' {word!r} (did you mean {by_lower[close[0]]!r}?)' if close else f' {word!r}'


def _join(where: str, key) -> str:
    return f'{where}.{key}' if where else str(key)
