"""The ``ros2`` commands: one module per command, each with a ``register`` function."""
