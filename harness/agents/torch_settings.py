"""Torch settings for agents: device, threads, precision (bf16 autocast), denormals, seeding.

:func:`configure_torch` sets process-wide options (intra-op threads, flush-to-zero);
:func:`denormals_flushed` / :class:`FlushDenormals` flush denormal floats only inside an
agent's own calls; :func:`autocast` / :func:`resolve_precision` choose bf16 where the CPU
has it; :func:`seeded_torch` seeds network construction; :func:`linear_schedule` drives
epsilon and similar schedules; :func:`resolve_device` / :func:`to_device` place networks
and minibatches (``device: auto | cpu | cuda[:N]``). Import these from :mod:`harness.agents`.
"""

from __future__ import annotations

import contextlib
import functools
import re
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from harness.errors import ConfigError

# -- schedules, precision, seeding ------------------------------------------------------

def linear_schedule(start: float, end: float, fraction: float, progress: float) -> float:
    """``start`` -> ``end`` linearly over the first ``fraction`` of training, then ``end``."""
    if fraction <= 0:
        return end
    t = min(max(progress / fraction, 0.0), 1.0)
    return start + t * (end - start)


@functools.cache
def cpu_flags() -> frozenset[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return frozenset()
    for line in text.splitlines():
        if line.startswith("flags"):
            return frozenset(line.split(":", 1)[1].split())
    return frozenset()


def cpu_has_fast_bf16() -> bool:
    """True when the CPU has AMX-BF16 or AVX512-BF16 (bf16 autocast then pays off)."""
    flags = cpu_flags()
    return "amx_bf16" in flags or "avx512_bf16" in flags


PRECISIONS = ("fp32", "bf16", "auto")


def resolve_precision(precision: str, device_type: str = "cpu") -> str:
    """``"fp32"`` or ``"bf16"``; ``"auto"`` is bf16 where the CPU has fast bf16 (on the CPU;
    fp32 on other devices). An explicit ``"bf16"`` on a CPU without AMX/AVX512-BF16 is kept
    but warned about: autocast then emulates bf16 and the update runs several times slower
    than fp32 (8x measured on an AVX2-only CPU, docs/benchmarks.md)."""
    if precision not in PRECISIONS:
        raise ConfigError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    on_cpu = device_type == "cpu"
    if precision == "auto":
        return "bf16" if on_cpu and cpu_has_fast_bf16() else "fp32"
    if precision == "bf16" and on_cpu and not cpu_has_fast_bf16():
        warnings.warn("precision 'bf16' on a CPU without AMX or AVX512-BF16 runs several times "
                      "slower than fp32; use precision 'auto' or 'fp32'", RuntimeWarning,
                      stacklevel=3)
    return precision


def autocast(precision: str, device_type: str = "cpu") -> contextlib.AbstractContextManager:
    """bf16 autocast on ``device_type`` (``"cpu"`` or ``"cuda"``) for ``"bf16"``, nothing for
    ``"fp32"``."""
    import torch

    if precision == "bf16":
        return torch.autocast(device_type, dtype=torch.bfloat16)
    return contextlib.nullcontext()


def store_target_in(precision: str, *nets: Any) -> None:
    """Keep hard-copied target networks in bf16 under ``precision="bf16"``: autocast would
    otherwise cast their fp32 weights to bf16 in every forward pass (frozen weights are not in
    autocast's cast cache): +8 – 10 % DQN updates/s at 2 threads (docs/benchmarks.md). Their outputs are bf16
    either way; :func:`harness.agents.nets.hard_update` copies fp32 weights in (rounding to bf16).
    Not for soft (Polyak) targets: tau-sized steps vanish in bf16's 8-bit mantissa."""
    import torch

    if precision == "bf16":
        for net in nets:
            net.to(torch.bfloat16)


# -- devices ---------------------------------------------------------------------------------

DEVICE_CHOICES = "'auto' (CUDA when torch sees a GPU, else the CPU), 'cpu', 'cuda' or 'cuda:N'"
_DEVICE_RE = re.compile(r"auto|cpu|cuda(?::\d+)?")


def check_device(owner: str, spec: Any) -> None:
    """The ``device`` hyper-parameter is well formed (availability is checked when the agent
    is built, :func:`resolve_device`)."""
    if not isinstance(spec, str) or not _DEVICE_RE.fullmatch(spec.strip().lower()):
        raise ConfigError(f"{owner}: device must be {DEVICE_CHOICES}, got {spec!r}")


def resolve_device(spec: str, owner: str = "agent") -> Any:
    """The ``torch.device`` for ``spec``; a CUDA device torch cannot see is a one-line error."""
    import torch

    check_device(owner, spec)
    s = spec.strip().lower()
    if s == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if s == "cpu":
        return torch.device("cpu")
    if not torch.cuda.is_available():
        raise ConfigError(f"{owner}: device {spec!r} asks for CUDA but torch {torch.__version__} sees "
                          "no CUDA device (a CPU build, or no GPU); use device: auto or cpu")
    index = int(s.partition(":")[2] or 0)
    if index >= torch.cuda.device_count():
        raise ConfigError(f"{owner}: device {spec!r}: torch sees {torch.cuda.device_count()} CUDA "
                          f"device(s), numbered from 0; use cuda:0 .. cuda:{torch.cuda.device_count() - 1}")
    return torch.device(f"cuda:{index}")


def to_device(array: Any, device: Any) -> Any:
    """A numpy array as a tensor on ``device``: no copy on the CPU; through pinned memory and
    an asynchronous copy on CUDA (the replay stays uint8 in host memory)."""
    import numpy as np
    import torch

    tensor = torch.from_numpy(np.asarray(array))
    if device.type == "cpu":
        return tensor
    if device.type == "cuda":
        tensor = tensor.pin_memory()
    return tensor.to(device, non_blocking=True)


#: set by :func:`configure_torch` when denormals are flushed for the whole process
_process_flush = False


def configure_torch(num_threads: int | None = None, flush_denormal: bool = False) -> None:
    """Process-wide torch settings for CPU training (``num_threads``: intra-op threads,
    ``None`` leaves it; ``flush_denormal``: flush denormal floats to zero for the whole
    process, which also changes numpy's arithmetic — the built-in agents otherwise flush only
    inside their own calls, see :func:`denormals_flushed`). Call it before torch's first
    parallel operation so that its worker threads inherit the setting."""
    global _process_flush
    import torch

    if flush_denormal:
        torch.set_flush_denormal(True)
        _process_flush = True
    if num_threads is not None:
        torch.set_num_threads(int(num_threads))


@contextlib.contextmanager
def denormals_flushed(enabled: bool = True) -> Iterator[None]:
    """Flush denormal floats to zero inside the block (``torch.set_flush_denormal``), then
    turn it off again (the process default; torch has no getter to restore anything else).

    Why: after a few hundred updates the L2 term fills the dense weights with subnormal
    floats, and CPU arithmetic on them is slow (an update became ~5x slower, a GridWorld
    forward pass 0.7 -> 14 ms). Nothing that matters numerically is lost (|x| < 1.2e-38).
    Scoped rather than process-wide so that numpy and other code outside the agent keep
    IEEE semantics (hypothesis, for one, refuses to run under flush-to-zero). A no-op when
    :func:`configure_torch` flushes for the whole process (it must not switch that off).
    """
    if not enabled or _process_flush:
        yield
        return
    import torch

    torch.set_flush_denormal(True)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


class FlushDenormals:
    """Mixin for torch agents: runs ``_act``/``_update`` under :func:`denormals_flushed`
    when the config's ``flush_denormal`` is true (subclasses implement ``_act``/``_update``)."""

    def act(self, obs: Any, explore: bool = False) -> Any:
        with denormals_flushed(self.config.flush_denormal):
            return self._act(obs, explore)

    def act_batch(self, obs: Any, explore: bool = False) -> list[Any]:
        """Actions for a batch of observations (``harness.training.vec``): one forward pass
        when the agent has ``_act_batch``, else ``_act`` per observation."""
        with denormals_flushed(self.config.flush_denormal):
            batched = getattr(self, "_act_batch", None)
            if batched is not None:
                return batched(obs, explore)
            return [self._act(o, explore) for o in obs]

    def update(self) -> dict[str, float]:
        # ``update_ratio`` (a hyper-parameter of the built-in agents): gradient steps per
        # update() call of the training loop, fractions carried over. Below 1 some calls
        # return {} (the loop does not count them); above 1 a call makes several steps and
        # says how many in "gradient_steps" (harness.training counts those)
        ratio = float(getattr(self.config, "update_ratio", 1.0))
        self._update_carry += ratio
        n = int(self._update_carry + 1e-9)
        if n < 1:
            return {}
        self._update_carry -= n
        metrics: dict[str, float] = {}
        with denormals_flushed(self.config.flush_denormal):
            for _ in range(n):
                metrics = self._update() or metrics
        if metrics and n > 1:
            metrics = {**metrics, "gradient_steps": float(n)}
        return metrics


@contextlib.contextmanager
def seeded_torch(seed: int) -> Iterator[None]:
    """Run a block (network construction) with torch's global RNG seeded, then restore it."""
    import torch

    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        yield
