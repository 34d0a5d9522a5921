"""Subcommands of the CLI. Each module gives ``add_parser(subparsers)`` and
``execute(args) -> int``; :mod:`pathinvariant.cli` registers them in ``COMMANDS``."""
