"""Shared machinery of the configuration boundary."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError

from tagland.config.files import check_depth, read_user_text
from tagland.errors import UserError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

M = TypeVar("M", bound=BaseModel)


class StrictModel(BaseModel):
    """Frozen, unknown keys rejected, NaN/inf rejected, defaults validated too."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)


def _first_error(exc: ValidationError) -> str:
    err = exc.errors()[0]
    where = ".".join(str(p) for p in err["loc"]) or "(top level)"
    if err["type"] == "extra_forbidden":
        return f"unknown key '{where}'"
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    return _short(f"{where}: {msg}", 200) + f" (got {_short(repr(err.get('input')), 60)})"


def validate(model: type[M], data: dict[str, Any], source: str) -> M:
    """Build `model` from `data`; on failure raise one-line UserError naming `source` and the field."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise UserError(f"{source}: {_first_error(exc)}") from None


def load_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file into a dict, with one-line errors for missing/unreadable/invalid files."""
    p = Path(path)
    text = read_user_text(p, "TOML file")
    try:
        return check_depth(tomllib.loads(text), str(p))
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{p}: not valid TOML ({_short(str(exc))})") from None
    except RecursionError:
        raise UserError(f"{p}: nested too deeply") from None


def load_json(path: str | Path) -> dict[str, Any]:
    """Read a JSON file holding an object, with the same one-line errors and limits as load_toml."""
    p = Path(path)
    text = read_user_text(p, "JSON file")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{p}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except RecursionError:
        raise UserError(f"{p}: nested too deeply") from None
    if not isinstance(data, dict):
        raise UserError(f"{p}: must hold an object")
    return check_depth(data, str(p))


def load_config_file(path: str | Path) -> dict[str, Any]:
    """A .json file as JSON, anything else as TOML."""
    return load_json(path) if Path(path).suffix.lower() == ".json" else load_toml(path)


def _short(text: str, limit: int = 120) -> str:
    """One line of at most `limit` characters: error lines never echo a whole file back."""
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
