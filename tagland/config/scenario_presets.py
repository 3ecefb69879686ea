"""Scenario presets shipped with the package (`tagland/config/scenarios/NAME.toml`).

A preset is a scenario file like any other; `--scenario NAME` (tagland sim, tagland batch) or the
scenario key `preset = "NAME"` selects one, and keys given next to it override its keys. The paper's
scenario stays the default (no preset).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from tagland.errors import UserError

PRESET_DIR = Path(__file__).with_name("scenarios")


def preset_names() -> list[str]:
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


@functools.lru_cache(maxsize=None)
def _preset(name: str) -> tuple:
    from tagland.config.base import load_toml

    return tuple(load_toml(PRESET_DIR / f"{name}.toml").items())


def preset_keys(name: str) -> dict[str, Any]:
    """The keys of preset `name` (ValueError if there is none of that name)."""
    if name not in preset_names():
        raise ValueError(f"unknown scenario preset {name!r} (choose from {', '.join(preset_names())})")
    return dict(_preset(name))


def scenario_source(arg: str | Path) -> tuple[dict[str, Any], str]:
    """`--scenario ARG`: an existing file (or anything ending in .toml) is read, else ARG names a preset.

    Returns (keys, a label for error messages)."""
    from tagland.config.base import load_toml

    p = Path(arg)
    if p.exists() or p.suffix or str(arg) not in preset_names():
        if not p.exists() and not p.suffix:
            raise UserError(f"--scenario {arg}: no such file, nor a scenario preset (choose from {', '.join(preset_names())})")
        return load_toml(p), str(p)
    return {"preset": str(arg)}, f"scenario preset {arg}"
