"""The ``touchpath`` console command (``main``) and its own subcommands: demo, up, certs."""
