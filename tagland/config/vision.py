"""Vision configuration: the landing-board file schema and the detector's decode sharpening.

A board file (TOML or JSON) looks like::

    family = "tag36h11"
    length_m = 3.0          # along board +x (the rover's heading)
    width_m = 1.0           # along board +y (right)
    [[tags]]
    id = 0
    size_m = 0.5            # black-border edge length
    center = [0.0, 0.0]     # board frame (x forward, y right), metres
    [[tags]]
    id = 1
    size_m = 0.15
    center = [0.45, 0.0]

The defaults are tagland's default board (see `tagland.vision.board` for the reasoning).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, field_validator, model_validator

from tagland.config.base import StrictModel

# The families the detector (pyapriltags) and the tag-image generator both support.
TagFamily = Literal["tag36h11"]


class BoardTagConfig(StrictModel):
    id: int = Field(..., ge=0, le=586, description="Tag id within the family (tag36h11 has 587 ids).")
    size_m: float = Field(..., gt=0.0, le=100.0, description="Black-border edge length, metres.")
    center: tuple[float, float] = Field((0.0, 0.0), description="Tag centre in the board frame (x fwd, y right), m.")


def _default_tags() -> list[BoardTagConfig]:
    return [
        BoardTagConfig(id=0, size_m=0.50, center=(0.0, 0.0)),
        BoardTagConfig(id=1, size_m=0.15, center=(0.45, 0.0)),
    ]


class BoardConfig(StrictModel):
    family: TagFamily = Field("tag36h11", description="AprilTag family (paper: tag36h11).")
    length_m: float = Field(3.0, gt=0.0, le=100.0, description="Board length along +x (paper: 3 m).")
    width_m: float = Field(1.0, gt=0.0, le=100.0, description="Board width along +y (paper: 1 m).")
    tags: list[BoardTagConfig] = Field(default_factory=_default_tags, min_length=1, description="The tags on it.")

    @field_validator("family", mode="before")
    @classmethod
    def _known_family(cls, v: object) -> object:
        if v != "tag36h11":
            raise ValueError(f"unknown tag family {v!r} (supported: 'tag36h11')")
        return v

    @model_validator(mode="after")
    def _tags_fit(self) -> "BoardConfig":
        ids = [t.id for t in self.tags]
        if len(set(ids)) != len(ids):
            raise ValueError(f"tag ids must be unique, got {ids}")
        for t in self.tags:
            # the printed tag is 10/8 of its black edge (white quiet zone of one cell)
            half = 0.5 * t.size_m * 10 / 8
            x, y = t.center
            if abs(x) + half > self.length_m / 2 + 1e-9 or abs(y) + half > self.width_m / 2 + 1e-9:
                raise ValueError(f"tag {t.id} (with its white border) does not fit on the board")
        return self


# AprilTag's decode_sharpening (its default 0.25). 1.0 reads the 0.5 m tag's bits through a 2 px blur from 9 m
# above the deck (the board anywhere in 80 % of the footprint: 20/20 frames, against 1/20 at 0.25; 14 -> 20/20 at
# 8 m; unchanged at 6 m and through 0-1 px, where both read all; neither through 3 px from 8 m), with no false
# decode in those frames nor in the reference photos (25/25 of their tags found, 24/25 at 0.25). docs/RESULTS.md.
DECODE_SHARPENING = 1.0
