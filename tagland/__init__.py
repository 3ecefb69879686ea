"""tagland: land a multirotor on a moving platform with a downward camera and AprilTags."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("tagland")
except PackageNotFoundError:  # running from a source tree without an install
    __version__ = "0.0.0+unknown"
