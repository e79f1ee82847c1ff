"""Bridges to other libraries: Stable-Baselines3 models with the built-in networks and
hyper-parameters, evaluated through the Agent protocol (:mod:`~harness.integrations.sb3`; they
are not agent plugins: SB3 trains in its own ``learn()`` loop), the side-by-side comparison with
the built-in agents (:mod:`~harness.runner.sb3_compare`, ``make compare-sb3``), and
``MultiVesselNav-v0`` for TorchRL / SB3 / SuperSuit (:mod:`~harness.integrations.marl`).
Each needs its optional extra (``[sb3]``, ``[marl]``)."""
