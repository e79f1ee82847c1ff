"""Built-in planners plugins (import name `harness_plugins.planners`)."""
