"""Built-in agents plugins (import name `harness_plugins.agents`)."""
