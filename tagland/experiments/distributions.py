"""Scenario distributions: which ScenarioConfig keys vary per trial, and how they are sampled.

A distribution is a uniform range (numeric keys) or a uniform choice (any key). Every value is
checked against `ScenarioConfig` when the distribution is built, so a bad batch fails before a
single trial runs. Sampling is deterministic: key `k` of trial `i` under base seed `s` is drawn
from its own generator seeded with (s, i, crc32(k)), so adding or removing another varied key
never changes the samples of this one, and every compare arm sees the same scenario for trial i.
"""

from __future__ import annotations

import difflib
import math
import zlib
from dataclasses import dataclass
from typing import Any, Union, get_args, get_origin

import numpy as np
from pydantic import ValidationError

from tagland.config.batch import UniformRange
from tagland.config.scenario import ScenarioConfig
from tagland.errors import UserError

# Set by the batch for every trial (from the base seed); a user value would silently repeat one run.
RESERVED_KEYS = ("seed",)


def scenario_keys() -> list[str]:
    return list(ScenarioConfig.model_fields)


def check_key(key: str, source: str) -> str:
    """Return `key` if it is a ScenarioConfig field the batch may set, else raise UserError."""
    if key in RESERVED_KEYS:
        raise UserError(f"{source}: '{key}' is set per trial by the batch; use --seed for the base seed")
    if key not in ScenarioConfig.model_fields:
        close = difflib.get_close_matches(key, scenario_keys(), n=1)
        known = ", ".join(scenario_keys())
        if len(known) > 200:  # the error stays one short line as the scenario grows keys
            known = known[:200].rsplit(", ", 1)[0] + ", ... (see tagland.config.scenario)"
        hint = f" (did you mean '{close[0]}'?)" if close else f" (known: {known})"
        raise UserError(f"{source}: unknown scenario key '{key}'{hint}")
    return key


def check_value(key: str, value: Any, source: str) -> Any:
    """Validate one value of one scenario key; return it as the scenario types it (e.g. '1.5' -> 1.5)."""
    check_key(key, source)
    try:
        cfg = ScenarioConfig.model_validate({key: value}, context={"one_key": True})  # rules between keys: per arm
    except ValidationError as exc:
        err = exc.errors()[0]
        raise UserError(f"{source}: {key}: {err['msg']} (got {value!r})") from None
    if key == "controller":  # a free string in the scenario; the presets live with the pilot
        from tagland.config.pilot import PRESETS

        if cfg.controller not in PRESETS:
            raise UserError(f"{source}: controller: unknown pilot preset {value!r} (choose from {', '.join(PRESETS)})")
    return getattr(cfg, key)


def _numeric_kind(key: str) -> type | None:
    """int or float if the scenario key is numeric, else None."""
    ann = ScenarioConfig.model_fields[key].annotation
    kinds = [ann] if get_origin(ann) is not Union else list(get_args(ann))
    if float in kinds:
        return float
    if int in kinds and bool not in kinds:
        return int
    return None


@dataclass(frozen=True)
class Uniform:
    """Uniform on [lo, hi) for float keys, on the integers lo..hi for int keys."""

    key: str
    lo: float
    hi: float
    integer: bool = False

    def sample(self, rng: np.random.Generator) -> float | int:
        if self.integer:
            return int(rng.integers(int(self.lo), int(self.hi) + 1))
        return float(rng.uniform(self.lo, self.hi))

    def describe(self) -> dict[str, Any]:
        return {"min": self.lo, "max": self.hi}


@dataclass(frozen=True)
class Choice:
    """Uniform choice among the given values (in the given order)."""

    key: str
    values: tuple[Any, ...]

    def sample(self, rng: np.random.Generator) -> Any:
        return self.values[int(rng.integers(len(self.values)))]

    def describe(self) -> list[Any]:
        return list(self.values)


Distribution = Union[Uniform, Choice]


def uniform(key: str, lo: Any, hi: Any, source: str) -> Uniform:
    check_key(key, source)
    kind = _numeric_kind(key)
    if kind is None:
        raise UserError(f"{source}: {key}: a range needs a numeric key; give choices a,b,c instead")
    try:
        lo_f, hi_f = float(lo), float(hi)
    except (TypeError, ValueError):
        raise UserError(f"{source}: {key}: range bounds must be numbers (got {lo!r}:{hi!r})") from None
    if not (math.isfinite(lo_f) and math.isfinite(hi_f)):
        raise UserError(f"{source}: {key}: range bounds must be finite (got {lo!r}:{hi!r})")
    if kind is int and (lo_f != int(lo_f) or hi_f != int(hi_f)):
        raise UserError(f"{source}: {key}: an integer key needs integer bounds (got {lo!r}:{hi!r})")
    empty = lo_f > hi_f if kind is int else lo_f >= hi_f
    if empty:
        raise UserError(f"{source}: {key}: empty range {lo}:{hi} (min must be below max; for a constant use --set)")
    check_value(key, kind(lo_f), source)
    check_value(key, kind(hi_f), source)
    return Uniform(key, lo_f, hi_f, integer=kind is int)


def choice(key: str, values: list[Any], source: str) -> Choice:
    check_key(key, source)
    if not values:
        raise UserError(f"{source}: {key}: empty list of choices")
    return Choice(key, tuple(check_value(key, v, source) for v in values))


def from_config(key: str, raw: Any, source: str) -> Distribution:
    """From a batch TOML `[vary]` entry: {min, max} -> Uniform, [a, b] -> Choice, scalar -> one choice."""
    if isinstance(raw, UniformRange):
        return uniform(key, raw.min, raw.max, f"{source}: vary")
    if isinstance(raw, dict):
        return uniform(key, raw.get("min"), raw.get("max"), f"{source}: vary")
    if isinstance(raw, (list, tuple)):
        return choice(key, list(raw), f"{source}: vary")
    return choice(key, [raw], f"{source}: vary")


def split_assignment(text: str, flag: str) -> tuple[str, str]:
    """'key=spec' -> (key, spec) with a one-line error naming the flag."""
    key, sep, spec = text.partition("=")
    key = key.strip().replace("-", "_")
    if not sep or not key:
        raise UserError(f"{flag} {text!r}: expected KEY=VALUE")
    return key, spec.strip()


def split_list(spec: str) -> list[str]:
    """'a,b,c' -> ['a', 'b', 'c']; '' -> [] (an empty list, rejected by the caller)."""
    return [p.strip() for p in spec.split(",") if p.strip()] if spec.strip() else []


def from_flag(text: str, flag: str = "--vary") -> Distribution:
    """`--vary KEY=LO:HI` (uniform range) or `--vary KEY=A,B,C` (choice)."""
    key, spec = split_assignment(text, flag)
    source = f"{flag} {text}"
    check_key(key, source)
    if ":" in spec:
        lo, _, hi = spec.partition(":")
        if not lo.strip() or not hi.strip():
            raise UserError(f"{source}: empty range (expected LO:HI)")
        return uniform(key, lo.strip(), hi.strip(), source)
    return choice(key, split_list(spec), source)


def stream(base_seed: int, index: int, purpose: str) -> np.random.Generator:
    """The generator of one purpose (a key name, or 'seed') of trial `index`."""
    return np.random.default_rng([base_seed, index, zlib.crc32(purpose.encode())])


def trial_seed(base_seed: int, index: int) -> int:
    """The simulator seed of trial `index`: random-looking, reproducible, the same in every arm."""
    return int(stream(base_seed, index, "seed").integers(0, 2**31 - 1))


def sample(dists: list[Distribution], base_seed: int, index: int) -> dict[str, Any]:
    """The sampled keys of trial `index`."""
    return {d.key: d.sample(stream(base_seed, index, d.key)) for d in dists}
