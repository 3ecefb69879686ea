"""Monte Carlo evaluation: scenario distributions, execution, metrics, reports."""
