"""Suite-wide settings: under CI, hypothesis explores a fixed sequence of examples (reproducible runs)."""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
