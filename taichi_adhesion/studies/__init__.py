"""Choosing runs and reading them back: parameter studies, the critical load by bisection, the
speed-against-error bench and the calibration search; each registers its subcommand."""
