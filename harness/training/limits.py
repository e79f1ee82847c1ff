"""What the training loops can do, for the suite schema to check against."""

#: most training environments one vectorised loop steps together (harness.training.vec)
MAX_N_ENVS = 256
