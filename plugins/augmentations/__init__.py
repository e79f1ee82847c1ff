"""Built-in augmentations plugins (import name `harness_plugins.augmentations`)."""
