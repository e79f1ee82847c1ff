"""Bridges to other libraries: Stable-Baselines3 agents as plugins (:mod:`~harness.integrations.sb3`)
and ``MultiVesselNav-v0`` for TorchRL / SB3 / SuperSuit (:mod:`~harness.integrations.marl`).
Each needs its optional extra (``[sb3]``, ``[marl]``)."""
