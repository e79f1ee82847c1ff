"""Built-in augmentations plugins (import name `harness_plugins.augmentations`)."""

from harness.hookspecs import hookimpl


@hookimpl
def register_augmentations():
    from harness_plugins.augmentations.d4 import D4
    from harness_plugins.augmentations.her import HER
    from harness_plugins.augmentations.none import NoAugmentation
    from harness_plugins.augmentations.sar import SAR

    return [NoAugmentation, SAR, HER, D4]
