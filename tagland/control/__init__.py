"""Brain: the pure, synchronous pilot core (matrix law, descent law, landing sequence)."""
