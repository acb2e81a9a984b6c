"""Seeded, deterministic training of a :class:`~surrogates.nn.HeadsNet` on standardised targets.

AdamW, a learning-rate schedule (halve on a validation plateau, or cosine decay), masked mean squared
error per head, early stopping per head on a validation split (each head keeps the weights of its own
best epoch), and a progress bar with the losses. Optionally a second phase: full-batch L-BFGS from
each head's best weights (``lbfgs_iterations``), early-stopped on the same validation split. The
same seed gives the same weights on the CPU; the global torch RNG is left as it was.

Why the second phase: on ~2000 cases the error of these regressions is set by how far the optimiser
gets, not by the data (the validation loss still falls after thousands of AdamW epochs), and a
minibatch step costs about as much in optimiser bookkeeping as in arithmetic. A few hundred AdamW
epochs find the basin; L-BFGS on the whole training split then converges in it with curvature
information at one forward and backward pass per iteration.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import torch

from .nn import HeadsNet, resolve_device

SCHEDULES = ("plateau", "cosine")
LBFGS_CHUNK = 20  # L-BFGS iterations between validation checks
LBFGS_HISTORY = 50  # curvature pairs L-BFGS keeps


def _check(name, value, lo, hi, integer=False, lo_open=False):
    from .models.base import check_range

    check_range("TrainConfig", name, value, lo, hi, integer=integer, lo_open=lo_open)


@dataclass(frozen=True)
class TrainConfig:
    """Optimiser and stopping settings. Learning rates in 1/step units of AdamW; epochs are full passes."""

    max_epochs: int = 2000
    batch_size: int = 128
    learning_rate: float = 3e-3
    weight_decay: float = 1e-6
    schedule: str = "plateau"
    lr_patience: int = 40  # plateau: epochs without improvement before the rate is halved
    lr_factor: float = 0.5
    min_learning_rate: float = 1e-5
    patience: int = 200  # early stopping: epochs without improvement of any head
    lbfgs_iterations: int = 0  # full-batch L-BFGS iterations per head after the AdamW phase (0: none)
    lbfgs_patience: int = 200  # L-BFGS iterations without a better validation loss before it stops
    val_fraction: float = 0.15
    seed: int = 0
    device: str = "auto"
    num_threads: int = 1  # CPU threads of torch while training (0: leave torch's setting)
    progress: bool = True
    description: str = "train"

    def __post_init__(self):
        _check("max_epochs", self.max_epochs, 1, 1e7, integer=True)
        _check("batch_size", self.batch_size, 1, 1e7, integer=True)
        _check("learning_rate", self.learning_rate, 0, 10, lo_open=True)
        _check("weight_decay", self.weight_decay, 0, 10)
        if self.schedule not in SCHEDULES:
            raise ValueError(f"TrainConfig.schedule = {self.schedule!r}; allowed: {list(SCHEDULES)}")
        _check("lr_patience", self.lr_patience, 1, 1e7, integer=True)
        _check("lr_factor", self.lr_factor, 0, 1, lo_open=True)
        _check("min_learning_rate", self.min_learning_rate, 0, self.learning_rate)
        _check("patience", self.patience, 1, 1e7, integer=True)
        _check("lbfgs_iterations", self.lbfgs_iterations, 0, 1e7, integer=True)
        _check("lbfgs_patience", self.lbfgs_patience, 1, 1e7, integer=True)
        _check("val_fraction", self.val_fraction, 0, 0.9, lo_open=True)
        _check("seed", self.seed, 0, 2**32 - 1, integer=True)
        _check("num_threads", self.num_threads, 0, 4096, integer=True)
        resolve_device(self.device)


@dataclass(frozen=True)
class Head:
    """Standardised targets (n, k) of one head, a mask (n, k) of the entries that exist, a loss weight."""

    target: np.ndarray
    mask: np.ndarray | None = None
    weight: float = 1.0


@dataclass(frozen=True)
class TrainResult:
    """What happened: per-epoch history, each head's best epoch and validation loss, the device."""

    history: list = field(repr=False)
    best_epoch: dict
    best_val_loss: dict
    epochs_run: int
    stopped_early: bool  # every head stopped by its patience before max_epochs
    device: str
    lbfgs_iterations: dict = field(default_factory=dict)  # per head: L-BFGS iterations run, and the best one

    def to_dict(self) -> dict:
        return {
            "best_epoch": self.best_epoch,
            "best_val_loss": self.best_val_loss,
            "epochs_run": self.epochs_run,
            "stopped_early": self.stopped_early,
            "device": self.device,
            "lbfgs_iterations": self.lbfgs_iterations,
        }


def split_indices(n: int, val_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded random (train, validation) split of range(n); validation gets round(n·fraction) >= 1 rows."""
    if n < 2:
        raise ValueError(f"need at least 2 cases to hold out a validation split, got {n}")
    n_val = min(max(1, int(round(n * val_fraction))), n - 1)
    perm = np.random.default_rng(seed).permutation(n)
    return np.sort(perm[n_val:]), np.sort(perm[:n_val])


@contextmanager
def cpu_threads(n: int) -> Iterator[None]:
    """torch's intra-op CPU threads set to ``n`` inside (0: unchanged).

    The batches of these small networks are tiny: a hand-off between threads costs more than it
    saves, and on a machine shared with other work it costs milliseconds per operation.
    """
    prev = torch.get_num_threads()
    if n:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(prev)


@contextmanager
def seeded(seed: int) -> Iterator[None]:
    """Deterministic algorithms and a seeded torch RNG inside; the caller's RNG state is restored."""
    prev = torch.are_deterministic_algorithms_enabled()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        torch.use_deterministic_algorithms(True, warn_only=True)
        try:
            yield
        finally:
            torch.use_deterministic_algorithms(prev)


def _masked_mse(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
    err = (pred - target) ** 2
    if mask is None:
        return err.mean()
    return (err * mask).sum() / mask.sum().clamp_min(1.0)


def _loss(out, tgt, msk, heads, idx) -> torch.Tensor:
    return sum(heads[h].weight * _masked_mse(out[h], tgt[h][idx], None if msk[h] is None else msk[h][idx]) for h in out)


def _train_epoch(net, opts, x, tgt, msk, heads, perm, batch, active) -> float:
    """One pass over the shuffled training rows ``perm`` for the ``active`` heads; mean weighted loss."""
    net.train()
    total = 0.0
    for start in range(0, len(perm), batch):
        idx = perm[start : start + batch]
        loss = _loss(net(x[idx], active), tgt, msk, heads, idx)
        for h in active:
            opts[h].zero_grad(set_to_none=True)
        loss.backward()
        for h in active:
            opts[h].step()
        total += float(loss.detach()) * len(idx)
    return total / len(perm)


def _validate(net, x, tgt, msk, heads, va) -> dict[str, float]:
    """Validation loss of each head (unweighted)."""
    net.eval()
    with torch.no_grad():
        out = net(x[va], tuple(heads))
        return {h: float(_masked_mse(out[h], tgt[h][va], None if msk[h] is None else msk[h][va])) for h in heads}


def _scheduler(opt, config: TrainConfig):
    if config.schedule == "plateau":
        return torch.optim.lr_scheduler.ReduceLROnPlateau(
            opt, factor=config.lr_factor, patience=config.lr_patience, min_lr=config.min_learning_rate
        )
    return torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=config.max_epochs, eta_min=config.min_learning_rate)


def _refine(net, x, tgt, msk, heads, tr, va, config: TrainConfig, best: dict, epoch: int) -> tuple[list, dict]:
    """Full-batch L-BFGS per head from its current (best) weights; each head keeps the weights of its
    best validation loss (``best`` is updated). Returns (history rows, {head: [iterations run, best one]})."""
    rows, done = [], {}
    for h in heads:
        m = msk[h]
        sub = _refine_head(
            net.heads[h],
            h,
            (x[tr], tgt[h][tr], None if m is None else m[tr]),
            (x[va], tgt[h][va], None if m is None else m[va]),
            config,
            best[h],
            epoch,
        )
        rows += sub["rows"]
        best[h] = sub["best"]
        done[h] = [sub["iterations"], sub["best_iteration"]]
    return rows, done


def _refine_head(head, name: str, train: tuple, val: tuple, config: TrainConfig, best: float, epoch: int) -> dict:
    """L-BFGS on one head: ``train`` / ``val`` are (inputs, targets, mask or None)."""
    from tqdm.auto import tqdm

    xtr, ytr, mtr = train
    opt = torch.optim.LBFGS(
        head.parameters(), lr=1.0, max_iter=LBFGS_CHUNK, history_size=LBFGS_HISTORY, line_search_fn="strong_wolfe"
    )

    def closure():
        opt.zero_grad(set_to_none=True)
        loss = _masked_mse(head(xtr), ytr, mtr)
        loss.backward()
        return loss

    best_state = copy.deepcopy(head.state_dict())
    rows, best_it, it = [], 0, 0
    bar = tqdm(
        total=config.lbfgs_iterations,
        desc=f"{config.description} L-BFGS {name}",
        disable=not config.progress,
        leave=False,
        dynamic_ncols=True,
    )
    try:
        while it < config.lbfgs_iterations and it - best_it < config.lbfgs_patience:
            head.train()
            opt.param_groups[0]["max_iter"] = min(LBFGS_CHUNK, config.lbfgs_iterations - it)
            loss = float(opt.step(closure).detach())
            n_iter = int(opt.state[opt._params[0]].get("n_iter", 0))
            if n_iter <= it:  # converged: L-BFGS made no further iteration
                break
            bar.update(n_iter - it)
            it = n_iter
            head.eval()
            with torch.no_grad():
                v = float(_masked_mse(head(val[0]), val[1], val[2]))
            rows.append(
                {"epoch": epoch + it, "lbfgs_iteration": it, f"lbfgs_train_loss_{name}": loss, f"val_loss_{name}": v}
            )
            if v < best:
                best, best_it = v, it
                best_state = copy.deepcopy(head.state_dict())
            bar.set_postfix(train=f"{loss:.2e}", val=f"{v:.2e}", refresh=False)
    finally:
        bar.close()
        head.load_state_dict(best_state)
    return {"rows": rows, "best": best, "iterations": it, "best_iteration": best_it}


def train_network(net: HeadsNet, features: np.ndarray, heads: Mapping[str, Head], config: TrainConfig) -> TrainResult:
    """Fit the ``heads`` of ``net`` (built under :func:`seeded`); returns with each head's best weights.

    ``features`` (n, d); every head's target (n, k_head). The heads share no weights, so each has its
    own AdamW optimiser, learning-rate schedule and early stopping: a head that has not improved for
    ``patience`` epochs stops training while the others go on. With ``lbfgs_iterations`` each head
    is then refined by full-batch L-BFGS (:func:`_refine`). Raises KeyboardInterrupt after
    restoring the best weights so far when interrupted.
    """
    from tqdm.auto import tqdm

    device = resolve_device(config.device)
    n = len(features)
    tr, va = split_indices(n, config.val_fraction, config.seed)
    x = torch.as_tensor(features, dtype=torch.float32, device=device)
    tgt = {h: torch.as_tensor(v.target, dtype=torch.float32, device=device) for h, v in heads.items()}
    msk = {
        h: None if v.mask is None else torch.as_tensor(v.mask, dtype=torch.float32, device=device)
        for h, v in heads.items()
    }
    tr_t, va_t = torch.as_tensor(tr, device=device), torch.as_tensor(va, device=device)
    net.to(device)
    opts = {
        h: torch.optim.AdamW(net.heads[h].parameters(), lr=config.learning_rate, weight_decay=config.weight_decay)
        for h in heads
    }
    scheds = {h: _scheduler(opts[h], config) for h in heads}
    gen = torch.Generator().manual_seed(config.seed)
    best = {h: math.inf for h in heads}
    best_epoch = {h: 0 for h in heads}
    best_state = {h: copy.deepcopy(net.heads[h].state_dict()) for h in heads}
    active = tuple(heads)
    history = []
    batch = min(config.batch_size, len(tr))
    bar = tqdm(
        range(1, config.max_epochs + 1),
        desc=config.description,
        disable=not config.progress,
        leave=False,
        dynamic_ncols=True,
    )
    epoch = 0
    lbfgs: dict = {}
    with cpu_threads(config.num_threads if device.type == "cpu" else 0):
        try:
            _first_order(
                bar,
                net,
                opts,
                scheds,
                x,
                tgt,
                msk,
                heads,
                tr,
                tr_t,
                va_t,
                gen,
                config,
                batch,
                best,
                best_epoch,
                best_state,
                history,
                device,
            )
            epoch = len(history)
            active = tuple(h for h in heads if epoch - best_epoch[h] < config.patience)
            if config.lbfgs_iterations:
                rows, lbfgs = _refine(net, x, tgt, msk, heads, tr_t, va_t, config, best, epoch)
                history.extend(rows)
        finally:
            net.to("cpu").eval()
    stopped = not active
    return TrainResult(history, best_epoch, {h: float(v) for h, v in best.items()}, epoch, stopped, str(device), lbfgs)


def _first_order(
    bar,
    net,
    opts,
    scheds,
    x,
    tgt,
    msk,
    heads,
    tr,
    tr_t,
    va_t,
    gen,
    config,
    batch,
    best,
    best_epoch,
    best_state,
    history,
    device,
) -> None:
    """The AdamW phase: epochs until every head ran out of patience (or max_epochs); each head ends on
    the weights of its best epoch, also when interrupted."""
    active = tuple(heads)
    try:
        for epoch in bar:
            perm = tr_t[torch.randperm(len(tr), generator=gen).to(device)]
            train_loss = _train_epoch(net, opts, x, tgt, msk, heads, perm, batch, active)
            val = _validate(net, x, tgt, msk, heads, va_t)
            for h in active:
                if val[h] < best[h]:
                    best[h], best_epoch[h] = val[h], epoch
                    best_state[h] = copy.deepcopy(net.heads[h].state_dict())
                if config.schedule == "plateau":
                    scheds[h].step(val[h])
                else:
                    scheds[h].step()
            lrs = {h: opts[h].param_groups[0]["lr"] for h in heads}
            history.append(
                {
                    "epoch": epoch,
                    "train_loss": train_loss,
                    "lr": lrs[next(iter(heads))],
                    **{f"lr_{h}": v for h, v in lrs.items()},
                    **{f"val_loss_{h}": v for h, v in val.items()},
                }
            )
            val_total = sum(heads[h].weight * val[h] for h in heads)
            bar.set_postfix(
                train=f"{train_loss:.2e}", val=f"{val_total:.2e}", lr=f"{min(lrs.values()):.1e}", refresh=False
            )
            active = tuple(h for h in active if epoch - best_epoch[h] < config.patience)
            if not active:
                break
    finally:
        bar.close()
        for h in heads:
            net.heads[h].load_state_dict(best_state[h])
