"""Prints the fuzz suite's count (inputs tried / broke the promise) at the end of the run."""

from tests.fuzz import tally


def pytest_terminal_summary(terminalreporter):
    if tally.TRIED:
        for line in tally.lines():
            terminalreporter.write_line(line)
        tally.dump()
