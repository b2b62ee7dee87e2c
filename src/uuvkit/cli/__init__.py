"""The ``uuvkit`` command line. Subcommands live in their own modules and load on first use."""
