"""Seeded, deterministic training of :class:`~surrogates.nn.HeadsNet` networks on standardised targets,
one network or several of the same shape side by side (:func:`train_networks`: an ensemble's members
in one batched step, each as it would train alone).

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
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
import torch

from .nn import resolve_device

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


def _stacked_mse(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor | None) -> torch.Tensor:
    """(K,) masked mean squared error of each network of a stack: ``pred``, ``target``, ``mask`` (K, b, k)."""
    err = (pred - target) ** 2
    if mask is None:
        return err.mean(dim=(1, 2))
    return (err * mask).sum(dim=(1, 2)) / mask.sum(dim=(1, 2)).clamp_min(1.0)


class _StackedHead:
    """One head of K networks of the same shape, trained side by side. All weights of network k lie in
    row k of one flat parameter ``flat`` (K, P); layer l is read from it as ``W`` (K, in, out) and ``b``
    (K, 1, out), so that one batched matrix product (``baddbmm``) evaluates the layer for all K
    networks, each on its own rows, and the optimiser updates a single tensor. On the CPU a network's
    numbers do not depend on the others in a stack of two or more (each slice of a batched product is
    its own product; checked in the tests; on a GPU cuBLAS may choose its kernel by the batch count, so
    this is not promised there); a stack of one takes another code path in torch for some shapes
    (:func:`surrogates.models.mlp.fit_stack` pads it with a copy where that matters)."""

    def __init__(self, mlps, activation):
        rows = _linear_rows(mlps[0])
        self.shapes = [tuple(mlps[0][i].weight.shape[::-1]) for i in rows]  # (in, out) per layer
        parts = []
        for m in mlps:
            parts.append(torch.cat([torch.cat([m[i].weight.detach().T.reshape(-1), m[i].bias.detach()]) for i in rows]))
        self.flat = torch.stack(parts).contiguous().requires_grad_(True)
        self.activation = activation

    def layers(self, flat: torch.Tensor):
        """[(W (K, in, out), b (K, 1, out))] views of ``flat``. One ``split`` rather than a slice per
        tensor: its backward writes the gradient once, where each slice's would fill a (K, P) tensor."""
        k = flat.shape[0]
        sizes = [n for n_in, n_out in self.shapes for n in (n_in * n_out, n_out)]
        parts = flat.split(sizes, dim=1)
        return [
            (parts[2 * i].view(k, n_in, n_out), parts[2 * i + 1].view(k, 1, n_out))
            for i, (n_in, n_out) in enumerate(self.shapes)
        ]

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        """(K, b, in) -> (K, b, out)."""
        z = x
        layers = self.layers(self.flat)
        for i, (w, b) in enumerate(layers):
            z = torch.baddbmm(b, z, w)
            if i < len(layers) - 1:
                z = self.activation(z)
        return z

    def state(self, k: int) -> torch.Tensor:
        return self.flat[k].detach().clone()

    def load_into(self, mlp, state: torch.Tensor) -> None:
        """Write a network's weights (``state`` from :meth:`state`) into its own ``nn.Sequential``."""
        with torch.no_grad():
            for i, (w, b) in zip(_linear_rows(mlp), self.layers(state[None])):
                mlp[i].weight.copy_(w[0].T)
                mlp[i].bias.copy_(b[0, 0])


def _linear_rows(mlp) -> list[int]:
    return [i for i, layer in enumerate(mlp) if isinstance(layer, torch.nn.Linear)]


class _StackedAdamW:
    """AdamW (torch's update: decoupled weight decay, bias-corrected moments) of a stacked parameter
    (K, P) with a learning rate per network (``lr`` (K,), set each epoch): a network at rate 0 stays
    where it is."""

    def __init__(self, param: torch.Tensor, weight_decay: float, betas=(0.9, 0.999), eps=1e-8):
        self.param = param
        self.wd, self.betas, self.eps = weight_decay, betas, eps
        self.m = torch.zeros_like(param)
        self.v = torch.zeros_like(param)
        self.t = 0
        self.set_lr(np.zeros(param.shape[0]))

    def set_lr(self, lr: np.ndarray) -> None:
        self.rate = torch.as_tensor(np.asarray(lr), dtype=self.param.dtype, device=self.param.device)[:, None]
        self.decay = 1 - self.rate * self.wd

    def zero_grad(self) -> None:
        self.param.grad = None

    @torch.no_grad()
    def step(self) -> None:
        self.t += 1
        b1, b2 = self.betas
        bc1, bc2 = 1 - b1**self.t, math.sqrt(1 - b2**self.t)
        p, g = self.param, self.param.grad
        p.mul_(self.decay)
        self.m.lerp_(g, 1 - b1)
        self.v.mul_(b2).addcmul_(g, g, value=1 - b2)
        p.sub_(self.m / (self.v.sqrt() / bc2).add_(self.eps) * (self.rate / bc1))


class _Schedule:
    """Learning rate per network of a stack: halve on a validation plateau (torch's ``ReduceLROnPlateau``
    rule: relative threshold 1e-4, no cooldown) or cosine decay over ``max_epochs``."""

    def __init__(self, k: int, config: TrainConfig):
        self.config = config
        self.lr = np.full(k, config.learning_rate)
        self.best = np.full(k, math.inf)
        self.bad = np.zeros(k, dtype=np.int64)

    def step(self, epoch: int, val: np.ndarray) -> None:
        c = self.config
        if c.schedule == "cosine":
            self.lr[:] = (
                c.min_learning_rate
                + (c.learning_rate - c.min_learning_rate) * (1 + math.cos(math.pi * epoch / c.max_epochs)) / 2
            )
            return
        better = val < self.best * (1 - 1e-4)
        self.best = np.where(better, val, self.best)
        self.bad = np.where(better, 0, self.bad + 1)
        cut = self.bad > c.lr_patience
        new = np.maximum(self.lr * c.lr_factor, c.min_learning_rate)
        self.lr = np.where(cut & (self.lr - new > 1e-8), new, self.lr)
        self.bad = np.where(cut, 0, self.bad)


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


def train_networks(nets, features: np.ndarray, heads, configs, pad: bool = False) -> list[TrainResult]:
    """Fit K networks of the same shape side by side (an ensemble's members): one batched forward and
    backward pass per step for all of them, each network on its own validation split, batch order,
    learning-rate schedule and early stopping (its ``config``'s seed), so that each comes out as it
    would trained alone. Returns with every head of every network on the weights of its best epoch.

    ``features`` (n, d) shared; ``heads[k]`` {head: :class:`Head`} of network k (the same head names and
    shapes for all); ``configs[k]`` its :class:`TrainConfig` (they may differ only in ``seed`` and
    ``description``). The heads of a network share no weights, so each has its own AdamW state,
    schedule and early stopping: a head that has not improved for ``patience`` epochs stops (its
    rate is 0) while the others go on. With ``lbfgs_iterations`` each head of each network is then
    refined by full-batch L-BFGS (:func:`_refine`). Raises KeyboardInterrupt after restoring the best
    weights so far when interrupted. ``pad``: the last network is a stand-in (a copy of another) whose
    result is dropped.

    Why stacked: these networks are small, and a step of one costs far more in per-operation overhead
    (dispatch, autograd bookkeeping, the optimiser's loop over tensors) than in arithmetic; K networks
    in one batched step cost about what one does (measured: 3 members of 64 x 64 on 1024 cases in
    21.0 s against 62.5 s one after the other, the same weights)."""
    from tqdm.auto import tqdm

    nets, heads, configs = list(nets), list(heads), list(configs)
    base = configs[0]
    for c in configs:
        if {**vars(c), "seed": 0, "description": ""} != {**vars(base), "seed": 0, "description": ""}:
            raise ValueError("networks trained side by side must share every training setting but the seed")
    real = len(nets) - 1 if pad else len(nets)
    device = resolve_device(base.device)
    stack = _Stack(nets, features, heads, configs, device)
    desc = base.description if real == 1 else f"{configs[0].description} .. {configs[real - 1].description}"
    bar = tqdm(range(1, base.max_epochs + 1), desc=desc, disable=not base.progress, leave=False, dynamic_ncols=True)
    with cpu_threads(base.num_threads if device.type == "cpu" else 0):
        try:
            for epoch in bar:
                train_loss = stack.train_epoch()
                val = stack.validate()
                stack.record(epoch, train_loss, val)
                val_total = sum(stack.weight[h] * val[h][0] for h in stack.names)
                lr = min(s.lr.min() for s in stack.scheds.values())
                bar.set_postfix(train=f"{train_loss[0]:.2e}", val=f"{val_total:.2e}", lr=f"{lr:.1e}", refresh=False)
                if not any(a.any() for a in stack.active.values()):
                    break
        finally:
            bar.close()
            stack.restore_best()
        return [stack.result(k, _refine_one(stack, k, base, device)) for k in range(real)]


def _refine_one(stack: "_Stack", k: int, config: TrainConfig, device) -> dict:
    """Network ``k``'s L-BFGS phase (:func:`_refine`) when the configuration asks for one."""
    if not config.lbfgs_iterations:
        return {}
    net = stack.nets[k]
    best = stack.best_losses(k)
    net.to(device)
    try:
        rows, done = _refine(
            net, stack.x, _one(stack.tgt, k), _one(stack.msk, k), stack.heads[k], stack.tr[k], stack.va[k],
            stack.configs[k], best, len(stack.histories[k]),
        )  # fmt: skip
    finally:
        net.to("cpu").eval()
    stack.refined[k] = (rows, best)
    return done


class _Stack:
    """The state of K networks trained side by side (:func:`train_networks`): data in each network's
    split, the stacked heads, their optimisers and schedules, each network's best epochs and history."""

    def __init__(self, nets, features, heads, configs, device):
        self.nets, self.heads, self.configs, self.device = nets, heads, configs, device
        self.base = configs[0]
        k_net = self.k = len(nets)
        self.names = names = tuple(heads[0])
        splits = [split_indices(len(features), c.val_fraction, c.seed) for c in configs]
        self.x = torch.as_tensor(features, dtype=torch.float32, device=device)
        self.tgt = {h: _stacked([hd[h].target for hd in heads], device) for h in names}
        self.msk = {
            h: None if heads[0][h].mask is None else _stacked([hd[h].mask for hd in heads], device) for h in names
        }
        self.weight = {h: heads[0][h].weight for h in names}
        self.tr = torch.as_tensor(np.stack([s[0] for s in splits]), device=device)  # (K, n_train)
        self.va = torch.as_tensor(np.stack([s[1] for s in splits]), device=device)  # (K, n_val)
        self.rows = torch.arange(k_net, device=device)[:, None]
        for net in nets:
            net.to(device)
        self.stacks = {h: _StackedHead([net.heads[h] for net in nets], _activation(nets[0].heads[h])) for h in names}
        self.opts = {h: _StackedAdamW(self.stacks[h].flat, self.base.weight_decay) for h in names}
        self.scheds = {h: _Schedule(k_net, self.base) for h in names}
        self.gens = [torch.Generator().manual_seed(c.seed) for c in configs]
        self.best = {h: np.full(k_net, math.inf) for h in names}
        self.best_epoch = {h: np.zeros(k_net, dtype=np.int64) for h in names}
        self.best_state = {h: [self.stacks[h].state(k) for k in range(k_net)] for h in names}
        self.active = {h: np.ones(k_net, dtype=bool) for h in names}
        self.histories: list[list] = [[] for _ in range(k_net)]
        self.refined: dict = {}
        self.batch = min(self.base.batch_size, self.tr.shape[1])

    def train_epoch(self) -> np.ndarray:
        """One pass over each network's shuffled training rows for the heads still training; (K,) mean
        weighted loss of each network over its own active heads."""
        n_tr = self.tr.shape[1]
        perm = torch.stack(
            [self.tr[k][torch.randperm(n_tr, generator=g).to(self.device)] for k, g in enumerate(self.gens)]
        )
        on = tuple(h for h in self.names if self.active[h].any())
        counted = {}
        for h in on:
            self.opts[h].set_lr(np.where(self.active[h], self.scheds[h].lr, 0.0))
            counted[h] = torch.as_tensor(self.active[h], dtype=torch.float32, device=self.device)
        # the epoch's rows in each network's order, gathered once: the batches are then contiguous slices
        xs = self.x[perm]
        ts = {h: self.tgt[h][self.rows, perm] for h in on}
        ms = {h: None if self.msk[h] is None else self.msk[h][self.rows, perm] for h in on}
        total = torch.zeros(self.k, device=self.device)
        for a in range(0, n_tr, self.batch):
            b = min(a + self.batch, n_tr)
            per = {
                h: self.weight[h] * _stacked_mse(self.stacks[h](xs[:, a:b]), ts[h][:, a:b], _rows(ms[h], a, b))
                for h in on
            }
            loss = sum(per[h].sum() for h in on)
            for h in on:
                self.opts[h].zero_grad()
            loss.backward()
            for h in on:
                self.opts[h].step()
            with torch.no_grad():
                total += sum(per[h].detach() * counted[h] for h in on) * (b - a)
        return total.cpu().numpy() / n_tr

    @torch.no_grad()
    def validate(self) -> dict[str, np.ndarray]:
        """{head: (K,) validation loss of each network (unweighted)}."""
        xv = self.x[self.va]
        out = {}
        for h in self.names:
            m = None if self.msk[h] is None else self.msk[h][self.rows, self.va]
            out[h] = _stacked_mse(self.stacks[h](xv), self.tgt[h][self.rows, self.va], m).cpu().numpy()
        return out

    def record(self, epoch: int, train_loss: np.ndarray, val: dict) -> None:
        """Best weights, schedules, early stopping and history after ``epoch``."""
        was = {h: self.active[h].copy() for h in self.names}
        for h in self.names:
            if not was[h].any():
                continue
            improved = was[h] & (val[h] < self.best[h])
            for k in np.flatnonzero(improved):
                self.best_state[h][k] = self.stacks[h].state(k)
            self.best[h] = np.where(improved, val[h], self.best[h])
            self.best_epoch[h] = np.where(improved, epoch, self.best_epoch[h])
            before = self.scheds[h].lr.copy()
            self.scheds[h].step(epoch, val[h].astype(np.float64))
            self.scheds[h].lr = np.where(was[h], self.scheds[h].lr, before)  # a stopped head's rate stays
        for k in range(self.k):
            if not any(was[h][k] for h in self.names):
                continue
            lrs = {h: float(self.scheds[h].lr[k]) for h in self.names}
            self.histories[k].append(
                {
                    "epoch": epoch,
                    "train_loss": float(train_loss[k]),
                    "lr": lrs[self.names[0]],
                    **{f"lr_{h}": v for h, v in lrs.items()},
                    **{f"val_loss_{h}": float(val[h][k]) for h in self.names},
                }
            )
        for h in self.names:
            self.active[h] = was[h] & (epoch - self.best_epoch[h] < self.base.patience)

    def restore_best(self) -> None:
        for h in self.names:
            for k, net in enumerate(self.nets):
                self.stacks[h].load_into(net.heads[h], self.best_state[h][k])
                net.to("cpu").eval()

    def best_losses(self, k: int) -> dict[str, float]:
        return {h: float(self.best[h][k]) for h in self.names}

    def result(self, k: int, lbfgs: dict) -> TrainResult:
        history = self.histories[k]
        epochs = len(history)
        best = self.best_losses(k)
        if k in self.refined:
            rows, best = self.refined[k]
            history = history + rows
        stopped = not any(self.active[h][k] for h in self.names)
        best_epoch = {h: int(self.best_epoch[h][k]) for h in self.names}
        return TrainResult(history, best_epoch, best, epochs, stopped, str(self.device), lbfgs)


def _stacked(arrays, device) -> torch.Tensor:
    return torch.stack([torch.as_tensor(a, dtype=torch.float32) for a in arrays]).to(device)


def _rows(m, a: int, b: int):
    return None if m is None else m[:, a:b]


def _one(stacked: dict, k: int) -> dict:
    return {h: None if v is None else v[k] for h, v in stacked.items()}


def _activation(mlp):
    """The activation module of an :class:`~surrogates.nn.MLP` (identity for a single linear layer)."""
    for layer in mlp:
        if not isinstance(layer, torch.nn.Linear):
            return layer
    return torch.nn.Identity()
