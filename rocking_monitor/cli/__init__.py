"""The ``rocking-monitor`` command (heavy imports happen inside each subcommand)."""
