"""The trial list of a batch: fixed keys + sampled keys + the compare arm + a seed, per trial id.

Trial ids are `<arm>/<index>` (arm `all` without --compare), e.g. `profile=table/17`. Trial i of
every arm shares its sampled scenario and seed (common random numbers), so arms differ only by
what is compared. The plan's fingerprint covers everything that defines a trial except how many
there are, so a rerun with the same flags resumes, a rerun with more --trials extends, and a
rerun with different flags into the same --out is refused.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import Any

from tagland.config.base import validate
from tagland.config.batch import BatchConfig
from tagland.config.scenario import ScenarioConfig
from tagland.errors import UserError
from tagland.experiments import distributions as dist

NO_ARM = "all"


@dataclass(frozen=True)
class Arm:
    label: str
    overrides: dict[str, Any]

    @property
    def series(self) -> str:
        """The arm without its rover speed: `--compare rover_speed=...` arms of one series form a curve."""
        return arm_label({k: v for k, v in self.overrides.items() if k != "rover_speed"})


@dataclass(frozen=True)
class Trial:
    trial_id: str
    arm: str
    index: int
    scenario: dict[str, Any]  # ScenarioConfig keys that differ from the defaults, incl. seed


def arm_label(overrides: dict[str, Any]) -> str:
    return " ".join(f"{k}={v}" for k, v in overrides.items()) or NO_ARM


def expand_compare(compare: dict[str, list[Any]], source: str | dict[str, str] = "--compare") -> list[Arm]:
    """Cartesian product of the compare keys, in the order given: {a: [1, 2], b: [x]} -> a=1 b=x, a=2 b=x."""
    keys, values = [], []
    for key, raw in compare.items():
        where = f"{source.get(key, '--compare') if isinstance(source, dict) else source} {key}"  # the file or the flag
        if not raw:
            raise UserError(f"{where}: empty list of values to compare")
        typed = [dist.check_value(key, v, where) for v in raw]
        if len(set(map(repr, typed))) != len(typed):
            raise UserError(f"{where}: a value is listed twice ({', '.join(map(str, typed))})")
        keys.append(key)
        values.append(typed)
    if not keys:
        return [Arm(NO_ARM, {})]
    return [Arm(arm_label(dict(zip(keys, combo))), dict(zip(keys, combo))) for combo in itertools.product(*values)]


def parse_compare_flag(text: str) -> tuple[str, list[str]]:
    """`--compare KEY=A,B` -> (key, [A, B])."""
    key, spec = dist.split_assignment(text, "--compare")
    dist.check_key(key, f"--compare {text}")
    values = dist.split_list(spec)
    if not values:
        raise UserError(f"--compare {text}: empty list of values to compare")
    return key, values


@dataclass(frozen=True)
class Plan:
    fixed: dict[str, Any]  # typed, validated fixed keys
    dists: tuple[dist.Distribution, ...]
    arms: tuple[Arm, ...]
    base_seed: int
    trials_per_arm: int

    @property
    def varied_keys(self) -> list[str]:
        """Keys that can differ between trials (recorded as CSV columns), rover_speed always included."""
        keys = [d.key for d in self.dists] + [k for a in self.arms[:1] for k in a.overrides]
        return ["rover_speed"] + [k for k in dict.fromkeys(keys) if k != "rover_speed"]

    def definition(self) -> dict[str, Any]:
        return {
            "fixed": self.fixed,
            "vary": {d.key: d.describe() for d in self.dists},
            "compare": [a.overrides for a in self.arms],
            "seed": self.base_seed,
        }

    def fingerprint(self) -> str:
        blob = json.dumps(self.definition(), sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def trials(self) -> list[Trial]:
        """Index-major (trial 0 of every arm, then trial 1...) so a partial run covers every arm evenly."""
        out = []
        for i in range(self.trials_per_arm):
            sampled = dist.sample(list(self.dists), self.base_seed, i)
            seed = dist.trial_seed(self.base_seed, i)
            for arm in self.arms:
                scenario = {**self.fixed, **sampled, **arm.overrides, "seed": seed}
                out.append(Trial(f"{arm.label}/{i}", arm.label, i, scenario))
        return out


def build_plan(cfg: BatchConfig, vary_flags: list[str] = (), compare_flags: list[str] = (),
               set_flags: list[str] = (), source: str = "batch") -> Plan:
    """Validate everything into a Plan: the config's entries, then the flags, which override a key
    wherever the config put it (a flag --vary K replaces a [scenario] K, and so on)."""
    fixed: dict[str, Any] = {k: dist.check_value(k, v, f"{source}: scenario") for k, v in cfg.scenario.items()}
    dists: dict[str, dist.Distribution] = {k: dist.from_config(k, raw, source) for k, raw in cfg.vary.items()}
    compare: dict[str, list[Any]] = {k: list(v) for k, v in cfg.compare.items()}
    compare_from = {k: f"{source}: compare" for k in compare}  # where each entry came from, for errors
    clash = (set(dists) & set(compare)) | (set(fixed) & set(compare)) | (set(fixed) & set(dists))
    if clash:
        raise UserError(f"{source}: '{sorted(clash)[0]}' is in more than one of [scenario], [vary], [compare]")

    def take(key: str) -> None:
        for table in (fixed, dists, compare):
            table.pop(key, None)

    for text in set_flags:
        key, value = dist.split_assignment(text, "--set")
        value = dist.check_value(key, value, f"--set {text}")
        take(key)
        fixed[key] = value
    for text in vary_flags:
        d = dist.from_flag(text)
        take(d.key)
        dists[d.key] = d
    for text in compare_flags:
        key, values = parse_compare_flag(text)
        take(key)
        compare[key] = values
        compare_from[key] = "--compare"
    arms = expand_compare(compare, compare_from)

    # One full scenario per arm, validated now, so cross-field problems surface before any run.
    for arm in arms:
        probe = {**fixed, **dist.sample(list(dists.values()), cfg.seed, 0), **arm.overrides}
        validate(ScenarioConfig, probe, f"{source}: arm {arm.label}")
    return Plan(fixed, tuple(dists.values()), tuple(arms), cfg.seed, cfg.trials)
