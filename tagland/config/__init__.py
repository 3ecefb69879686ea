"""Typed configuration, validated at the boundary: every user-supplied value enters here.

Each concern has one module (`pilot`, `scenario`, `batch`, ...) holding pydantic models whose
defaults are the paper's values (deviations documented in the field descriptions). Files and
flags are turned into models only through `validate` / `load_toml`, so a bad value becomes one
`UserError` line that names the field.
"""

from tagland.config.base import StrictModel, load_config_file, load_json, load_toml, validate

__all__ = ["StrictModel", "load_config_file", "load_json", "load_toml", "validate"]
