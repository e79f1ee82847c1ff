"""Built-in maps plugins (import name `harness_plugins.maps`)."""
