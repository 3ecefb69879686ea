"""Command-line interface: thin edges that parse flags, call the library, print results."""
