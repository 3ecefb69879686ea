"""`tagland info`: the version and the libraries tagland stands on, for bug reports."""

from __future__ import annotations

import json
import platform

import typer


def register(app: typer.Typer) -> None:
    app.command("info")(info)


def info() -> None:
    """Print tagland's version and its key dependencies as JSON."""
    from importlib.metadata import PackageNotFoundError, version

    from tagland import __version__

    deps = {}
    for name in ["numpy", "opencv-python-headless", "pyapriltags", "mujoco", "mavsdk", "pymavlink", "av", "dask"]:
        try:
            deps[name] = version(name)
        except PackageNotFoundError:
            deps[name] = None
    typer.echo(json.dumps({"tagland": __version__, "python": platform.python_version(), "dependencies": deps}, indent=2))
