"""The ``orbit-gnc`` umbrella command. Each subcommand lives in its own module."""
