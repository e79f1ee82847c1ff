"""Built-in plugins of vessel-harness, installed as ``harness_plugins`` (not ``plugins``)."""
