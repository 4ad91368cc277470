"""The pieces of the ``liecontrol`` command: what every subcommand shares (:mod:`.common`) and one
module per group of subcommands, each with a ``register(sub)`` that adds its parsers; ``liecontrol.cli``
assembles them and maps errors to exit statuses."""
