"""`tagland` with a stand-in trial function, for tests that run the CLI in a subprocess.

    python tests/experiments/batch_fake_cli.py FAKE_NAME batch --out ... (FAKE_NAME from batch_fakes)
"""

import sys

if __name__ == "__main__":  # worker processes (spawn) import this file too: do nothing there
    import batch_fakes
    from tagland.cli import batch
    from tagland.cli.main import main

    batch.TRIAL_FN = getattr(batch_fakes, sys.argv[1])
    sys.exit(main(sys.argv[2:]))
