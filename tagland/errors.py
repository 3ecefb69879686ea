"""The one exception type that reaches the user as a one-line message and exit status 2."""


class UserError(Exception):
    """Bad input from the user (file, flag, config, URL). The CLI prints `str(self)` and exits 2.

    The message must name the thing that is wrong (the file, the field, the URL) and the problem,
    on one line, e.g. ``"calib.yaml: no camera_matrix"``.
    """
