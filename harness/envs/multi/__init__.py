"""``harness/MultiVesselNav-v0`` (PettingZoo), many vessels on one map: the environment
(:mod:`~.env`), its settings (:mod:`~.settings`), vectorised move checks (:mod:`~.moves`),
traffic (:mod:`~.traffic`), batched views (:mod:`~.views`) and per-agent views of it
(:mod:`~.agents`). ``harness.envs.multi_vessel_v0`` is the PettingZoo-style entry point."""
