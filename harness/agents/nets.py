"""The networks shared by the learning agents (dqn, ddpg, td3): one place.

``net="paper"``: the original VNPLV/CVN CNN — conv 32@4x4/2 -> 64@4x4/2 -> 64@3x3/2 ->
64@2x2/1 -> dense 1024 -> 256 -> 128 -> 32 -> outputs, ReLU (needs H, W >= 26; 51 x 51 gives
1,024 flattened features). ``net="small"``: conv 16@3x3/2 -> 32@3x3/2 (padding 1) -> dense 256 ->
outputs (``"small-s1"``: the first conv at stride 1, so the cells next to the agent keep
their own features), for tiny grids (GridWorld 10 x 10) where the paper CNN cannot run (0.66 MFLOP
per 19 x 19 view; the paper CNN: 13.6 MFLOP per 51 x 51 view).

Views that are not centred on the agent (GridWorld shows the whole grid) can be
re-centred on the agent pixel first (``centre=(agent_value, pad_value)``,
:class:`CentreOnAgent`): a 10 x 10 grid becomes a 19 x 19 egocentric view, the form the
VesselNav local view has by construction, which a CNN learns from far faster.
``net="auto"`` (default): paper when H and W are >= 36, else small.

Inputs are uint8 images; the networks divide by 255 themselves, so replay batches stay
uint8 until the first layer. A critic joins the action to the flattened conv features,
before its first dense layer.

The L2 penalty of the original (0.001 on the dense kernels, Keras ``kernel_regularizer``)
is applied through the optimizer as weight decay ``2 * l2`` on those weights only
(:func:`param_groups`), the exact gradient of ``l2 * sum(w**2)`` without a loss term.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
import torch.nn.functional as F
from torch import nn

from harness.errors import ConfigError

NET_CHOICES = ("auto", "paper", "small", "small-s1")

PAPER_DENSE = (1024, 256, 128, 32)
SMALL_DENSE = (256,)


def resolve_net(net: str, obs_shape: Sequence[int]) -> str:
    """``"paper"``, ``"small"`` or ``"small-s1"`` for ``net`` and a (C, H, W) observation shape."""
    if net not in NET_CHOICES:
        raise ConfigError(f"net must be one of {', '.join(NET_CHOICES)}, got {net!r}")
    if len(obs_shape) != 3:
        raise ConfigError(f"observations must be channel-first (C, H, W) images, got {tuple(obs_shape)}")
    h, w = int(obs_shape[1]), int(obs_shape[2])
    if net == "auto":
        return "paper" if min(h, w) >= 36 else "small"
    if net == "paper" and min(h, w) < 26:
        raise ConfigError(f"net='paper' needs views of at least 26 x 26 pixels, got {h} x {w}; "
                          "use net='small' (or 'auto')")
    return net


class CentreOnAgent(nn.Module):
    """Re-centre a view that is not agent-centred (GridWorld) on the agent pixel.

    uint8 ``(B, C, H, W)`` -> ``(B, C, 2H - 1, 2W - 1)`` with the first pixel of channel 0
    equal to ``agent_value`` at the centre and ``pad_value`` (a wall: the field's edge)
    outside the original view — the egocentric local view VesselNav gives by construction.
    Quarter turns commute with it, so SAR and D4 stay exact.
    """

    def __init__(self, obs_shape: Sequence[int], agent_value: int, pad_value: int):
        super().__init__()
        _, h, w = (int(s) for s in obs_shape)
        self.h, self.w = h, w
        self.agent_value, self.pad_value = int(agent_value), int(pad_value)
        self.register_buffer("ar", torch.arange(2 * h - 1), persistent=False)
        self.register_buffer("ac", torch.arange(2 * w - 1), persistent=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b = x.shape[0]
        idx = (x[:, 0] == self.agent_value).flatten(1).to(torch.uint8).argmax(1)
        r, c = idx // self.w, idx % self.w
        padded = F.pad(x, (self.w - 1, self.w - 1, self.h - 1, self.h - 1), value=self.pad_value)
        rows = (r[:, None] + self.ar)[:, :, None]
        cols = (c[:, None] + self.ac)[:, None, :]
        bi = torch.arange(b, device=x.device)[:, None, None]
        return padded[bi, :, rows, cols].permute(0, 3, 1, 2)


def trunk_input_shape(obs_shape: Sequence[int], centre: tuple[int, int] | None,
                      planes: Sequence[int] = ()) -> tuple[int, ...]:
    c, h, w = (int(s) for s in obs_shape)
    c += len(planes)
    return (c, 2 * h - 1, 2 * w - 1) if centre is not None else (c, h, w)


class ValuePlanes(nn.Module):
    """``(B, C, H, W)`` view -> ``(B, len(values), H, W)`` float: one binary plane per value of
    channel 0 (``x[:, 0] == v``), for :class:`ConvTrunk` to append to the scaled view.

    A one-hot reading of a view that codes walls, agent and target as grey levels: a
    convolution tells the target (255) from a wall (128) at once instead of learning a
    threshold first. Quarter turns commute with it, so SAR and D4 stay exact. Takes uint8
    views, or float views already scaled to [0, 1].
    """

    def __init__(self, values: Sequence[int]):
        super().__init__()
        self.values = tuple(int(v) for v in values)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        raw = x[:, :1] if x.dtype == torch.uint8 else (x[:, :1] * 255.0).round()
        return torch.cat([(raw == v) for v in self.values], dim=1).to(torch.float32)


class ConvTrunk(nn.Module):
    """uint8 (B, C, H, W) -> float features (B, F); ``centre=(agent_value, pad_value)``
    re-centres the view on the agent first (:class:`CentreOnAgent`); ``planes`` adds a
    binary plane per pixel value (:class:`ValuePlanes`)."""

    def __init__(self, obs_shape: Sequence[int], kind: str,
                 centre: tuple[int, int] | None = None, planes: Sequence[int] = ()):
        super().__init__()
        self.centre = CentreOnAgent(obs_shape, *centre) if centre is not None else None
        self.planes = ValuePlanes(planes) if planes else None
        shape = trunk_input_shape(obs_shape, centre, planes)
        c = shape[0]
        if kind == "paper":
            self.convs = nn.Sequential(
                nn.Conv2d(c, 32, 4, stride=2), nn.ReLU(),
                nn.Conv2d(32, 64, 4, stride=2), nn.ReLU(),
                nn.Conv2d(64, 64, 3, stride=2), nn.ReLU(),
                nn.Conv2d(64, 64, 2, stride=1), nn.ReLU(),
                nn.Flatten())
        else:
            self.convs = nn.Sequential(
                nn.Conv2d(c, 16, 3, stride=1 if kind == "small-s1" else 2, padding=1), nn.ReLU(),
                nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.ReLU(),
                nn.Flatten())
        with torch.no_grad():
            self.out_dim = int(self.convs(torch.zeros(1, *shape)).shape[1])

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.centre is not None:
            x = self.centre(x)
        planes = self.planes(x) if self.planes is not None else None
        if x.dtype == torch.uint8:
            x = x.to(torch.float32).mul_(1.0 / 255.0)
        if planes is not None:
            x = torch.cat([x, planes.to(x.dtype)], dim=1)
        return self.convs(x)


def mlp(in_dim: int, hidden: Sequence[int], out_dim: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    for h in hidden:
        layers += [nn.Linear(in_dim, h), nn.ReLU()]
        in_dim = h
    layers.append(nn.Linear(in_dim, out_dim))
    return nn.Sequential(*layers)


def _dense(kind: str) -> tuple[int, ...]:
    return PAPER_DENSE if kind == "paper" else SMALL_DENSE


class QNetwork(nn.Module):
    """Image -> one value per discrete action (DQN).

    ``dueling=True`` (Wang et al. 2016): the last layer gives a state value and action
    advantages, ``Q = V + A - mean(A)`` — small action differences on top of large values
    are learned faster.
    """

    def __init__(self, obs_shape: Sequence[int], n_actions: int, net: str = "auto",
                 centre: tuple[int, int] | None = None, dueling: bool = False,
                 planes: Sequence[int] = ()):
        super().__init__()
        kind = resolve_net(net, trunk_input_shape(obs_shape, centre))
        self.trunk = ConvTrunk(obs_shape, kind, centre, planes)
        self.dueling = dueling
        self.head = mlp(self.trunk.out_dim, _dense(kind), n_actions + int(dueling))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        out = self.head(self.trunk(obs))
        if not self.dueling:
            return out
        adv = out[:, 1:]
        return out[:, :1] + adv - adv.mean(dim=1, keepdim=True)


class Actor(nn.Module):
    """Image -> action in [-1, 1]^A (tanh), for DDPG/TD3."""

    def __init__(self, obs_shape: Sequence[int], action_dim: int, net: str = "auto",
                 centre: tuple[int, int] | None = None):
        super().__init__()
        kind = resolve_net(net, trunk_input_shape(obs_shape, centre))
        self.trunk = ConvTrunk(obs_shape, kind, centre)
        self.head = mlp(self.trunk.out_dim, _dense(kind), action_dim)

    def preactivation(self, obs: torch.Tensor) -> torch.Tensor:
        """The last layer's output before tanh (a pre-tanh penalty keeps it from saturating)."""
        return self.head(self.trunk(obs))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.preactivation(obs))


class Critic(nn.Module):
    """(image, action) -> Q: the action joins the conv features before the dense layers.

    :meth:`q_from_features` lets the actor update reuse conv features computed without
    autograd (the action enters after the trunk, so the trunk needs no backward pass).
    """

    def __init__(self, obs_shape: Sequence[int], action_dim: int, net: str = "auto",
                 centre: tuple[int, int] | None = None):
        super().__init__()
        kind = resolve_net(net, trunk_input_shape(obs_shape, centre))
        self.trunk = ConvTrunk(obs_shape, kind, centre)
        self.head = mlp(self.trunk.out_dim + action_dim, _dense(kind), 1)

    def q_from_features(self, features: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.head(torch.cat([features, action.to(features.dtype)], dim=1)).squeeze(1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.q_from_features(self.trunk(obs), action)


def param_groups(module: nn.Module, l2: float) -> list[dict]:
    """Optimizer groups: dense kernels with weight decay ``2 * l2``, everything else none."""
    decay, rest = [], []
    for m in module.modules():
        if isinstance(m, nn.Linear):
            decay.append(m.weight)
            if m.bias is not None:
                rest.append(m.bias)
        elif isinstance(m, nn.Conv2d):
            rest.extend(p for p in m.parameters())
    known = {id(p) for p in decay + rest}
    rest.extend(p for p in module.parameters() if id(p) not in known)
    groups = [{"params": rest, "weight_decay": 0.0}]
    if decay:
        groups.insert(0, {"params": decay, "weight_decay": 2.0 * float(l2)})
    return groups


class FusedRMSprop(torch.optim.Adam):
    """RMSprop (``p -= lr * g / (sqrt(v) + eps)``, ``v = alpha v + (1 - alpha) g^2``, L2
    weight decay added to ``g``) computed by PyTorch's fused CPU Adam kernel.

    Adam with ``beta1 = 0`` is RMSprop with a bias-corrected ``v``; dividing ``lr`` and
    ``eps`` by ``sqrt(1 - alpha^t)`` before each step cancels the correction exactly, so
    the updates equal ``torch.optim.RMSprop``'s up to float rounding (tested). One fused
    pass over the weights instead of five: the optimizer step of the paper CNN drops from
    about 11 ms to about 2 ms on one core.
    """

    def __init__(self, params, lr: float, alpha: float = 0.99, eps: float = 1e-8):
        super().__init__(params, lr=lr, betas=(0.0, alpha), eps=eps, fused=True)
        for g in self.param_groups:
            g["rms_lr"], g["rms_eps"] = lr, eps

    @torch.no_grad()
    def step(self, closure=None):  # type: ignore[override]
        for g in self.param_groups:
            p0 = next((p for p in g["params"] if p.grad is not None), None)
            st = self.state.get(p0, {}) if p0 is not None else {}
            t = int(st["step"]) + 1 if "step" in st else 1
            corr = math.sqrt(1.0 - g["betas"][1] ** t)
            g["lr"], g["eps"] = g["rms_lr"] / corr, g["rms_eps"] / corr
        return super().step(closure)


def rmsprop(groups: list[dict], lr: float, alpha: float, eps: float) -> torch.optim.Optimizer:
    """:class:`FusedRMSprop` where this torch has a fused CPU Adam, else torch's RMSprop."""
    try:
        return FusedRMSprop(groups, lr=lr, alpha=alpha, eps=eps)
    except (RuntimeError, TypeError):
        return torch.optim.RMSprop(groups, lr=lr, alpha=alpha, eps=eps, foreach=True)


def adam(groups: list[dict], lr: float) -> torch.optim.Adam:
    """Adam with the fused CPU kernel where this torch has one (one pass over the weights)."""
    try:
        return torch.optim.Adam(groups, lr=lr, fused=True)
    except (RuntimeError, TypeError):
        return torch.optim.Adam(groups, lr=lr, foreach=True)


def hard_update(target: nn.Module, source: nn.Module) -> None:
    with torch.no_grad():
        for t, s in zip(target.parameters(), source.parameters()):
            t.copy_(s)


def soft_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    with torch.no_grad():
        tp = list(target.parameters())
        torch._foreach_lerp_(tp, list(source.parameters()), float(tau))


def count_flops(module: nn.Module, *inputs: torch.Tensor) -> int:
    """Multiply-adds x 2 of one forward pass of conv and linear layers (for benchmarks)."""
    total = 0

    def hook(m: nn.Module, inp: tuple, out: torch.Tensor) -> None:
        nonlocal total
        if isinstance(m, nn.Conv2d):
            k = m.kernel_size[0] * m.kernel_size[1] * m.in_channels // m.groups
            total += 2 * out.numel() * k
        elif isinstance(m, nn.Linear):
            total += 2 * out.numel() * m.in_features

    handles = [m.register_forward_hook(hook) for m in module.modules()
               if isinstance(m, (nn.Conv2d, nn.Linear))]
    try:
        with torch.no_grad():
            module(*inputs)
    finally:
        for h in handles:
            h.remove()
    return total
