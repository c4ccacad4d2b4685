"""Reading and writing instances and plans: warehouse TOML, ASP facts (the paper's, or asprilo's,
told by content), Moving AI instances (``load_instance`` picks the format by extension), plans in
mmapf-ql's forms and planners' (plans.py tells them by content), and definitions.py's places."""

from __future__ import annotations

from pathlib import Path

from mmapf_ql import memory_limit
from mmapf_ql.errors import InputError
from mmapf_ql.files import require_file
from mmapf_ql.formats.definitions import InstanceSource
from mmapf_ql.model import Instance


def load_instance(path: str | Path, **movingai_options) -> Instance:
    return read_instance(path, **movingai_options).instance


def read_instance(path: str | Path, **movingai_options) -> InstanceSource:
    """The instance and where its files define its agents and places (for editors)."""
    path = Path(path)
    require_file(path, "instance file")
    with memory_limit.stage(f"reading {path.name}"):
        return _read(path, **movingai_options)


def _read(path: Path, **movingai_options) -> InstanceSource:
    suffix = path.suffix.lower()
    if suffix == ".toml":
        from mmapf_ql.formats.warehouse_toml import read_toml

        return read_toml(path)
    if suffix == ".lp":
        from mmapf_ql.formats.asprilo import is_asprilo_instance, read_asprilo

        if is_asprilo_instance(path):  # asprilo's init(object(..),value(..)) facts, by content
            return read_asprilo(path, **movingai_options)
        from mmapf_ql.formats.asp_facts import read_facts

        return read_facts(path)
    if suffix == ".map":
        from mmapf_ql.formats.movingai import read_movingai

        return read_movingai(path, **movingai_options)
    raise InputError(f"unknown instance format {suffix!r}: use .toml, .lp or .map (+ .scen)", file=str(path))
