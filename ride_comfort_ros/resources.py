"""Where the shipped configuration files are, in every kind of install.

``config/`` is package data of ``ride_comfort_ros`` through the link ``ride_comfort_ros/config``
(see setup.py), so one lookup beside the code works in a source checkout, a pip install, an
editable install and a colcon install alike; no ament index or environment variable is needed.
"""

from pathlib import Path

from ride_comfort_ros.errors import RideComfortError

CONFIG_ROOT = Path(__file__).resolve().parent / 'config'
CONFIG_KINDS = ('vehicles', 'profiles', 'nodes')


class ConfigNotFoundError(RideComfortError, FileNotFoundError):
    """A configuration name that is neither a shipped file nor an existing path."""


def config_dir(kind: str) -> Path:
    """Folder of the shipped configuration files of one kind ('vehicles', 'profiles', 'nodes')."""
    if kind not in CONFIG_KINDS:
        raise ValueError(f'config kind must be one of {CONFIG_KINDS}, got {kind!r}')
    return CONFIG_ROOT / kind


def available_configs(kind: str) -> list[str]:
    """Names (file stems) of the shipped YAML files of one kind, sorted."""
    return sorted(path.stem for path in config_dir(kind).glob('*.yaml'))


def resolve_config(kind: str, name_or_path: str | Path) -> Path:
    """Path of a shipped configuration by name (``icf_coach``), or of a user's YAML file.

    A value that names an existing file wins, so a user's ``./my_coach.yaml`` is never
    shadowed by a shipped file of the same stem.
    """
    candidate = Path(name_or_path).expanduser()
    if candidate.is_file():
        return candidate
    shipped = config_dir(kind) / f'{name_or_path}.yaml'
    if shipped.is_file():
        return shipped
    known = ', '.join(available_configs(kind)) or 'none'
    raise ConfigNotFoundError(
        f'no {kind} configuration {str(name_or_path)!r}: not a file, and not one of the '
        f'shipped names ({known})')
