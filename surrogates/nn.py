"""Torch building blocks: a plain MLP and a network of independent heads on the same features."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import torch
from torch import nn

ACTIVATIONS = {"silu": nn.SiLU, "gelu": nn.GELU, "tanh": nn.Tanh, "relu": nn.ReLU}


def resolve_device(name: str = "auto") -> torch.device:
    """ "auto" picks CUDA, then Apple MPS, then the CPU; any torch device string is accepted."""
    if name == "auto":
        if torch.cuda.is_available():
            return torch.device("cuda")
        mps = getattr(torch.backends, "mps", None)
        if mps is not None and mps.is_available():
            return torch.device("mps")
        return torch.device("cpu")
    try:
        dev = torch.device(name)
    except RuntimeError:
        raise ValueError(f"device={name!r} is not a torch device; use 'auto', 'cpu', 'cuda' or 'cuda:N'") from None
    if dev.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device={name!r} requested but CUDA is not available here")
    return dev


class MLP(nn.Sequential):
    """Fully connected net n_in -> hidden... -> n_out with the chosen activation between layers."""

    def __init__(self, n_in: int, hidden: Sequence[int], n_out: int, activation: str = "silu"):
        layers: list[nn.Module] = []
        width = n_in
        for h in hidden:
            layers += [nn.Linear(width, int(h)), ACTIVATIONS[activation]()]
            width = int(h)
        layers.append(nn.Linear(width, n_out))
        super().__init__(*layers)


class HeadsNet(nn.Module):
    """Independent MLP heads on the same input: ``forward(x) -> {head: (n, k_head)}``.

    Heads share no weights, so each can be early-stopped at its own best epoch.
    """

    def __init__(self, n_in: int, heads: Mapping[str, tuple[Sequence[int], int]], activation: str = "silu"):
        super().__init__()
        self.heads = nn.ModuleDict(
            {name: MLP(n_in, hidden, n_out, activation) for name, (hidden, n_out) in heads.items()}
        )

    def forward(self, x: torch.Tensor, only: tuple[str, ...] | None = None) -> dict[str, torch.Tensor]:
        """{head: (n, k_head)} for every head, or for the heads named in ``only``."""
        return {name: head(x) for name, head in self.heads.items() if only is None or name in only}
