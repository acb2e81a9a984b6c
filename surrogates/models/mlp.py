"""Torch MLP surrogate: one head for the scalar targets, one for the spectral line amplitudes."""

from __future__ import annotations

import copy
from contextlib import contextmanager

import numpy as np
import torch

from ..data import SurrogateData
from ..nn import ACTIVATIONS, HeadsNet
from ..targets import LINE_SETS, SpectralTargets, Standardizer
from ..training import SCHEDULES, Head, TrainConfig, seeded, train_networks
from .base import Surrogate, as_training_data, check_choice, check_derived, check_range
from .registry import register
from .spectral import SpectralMixin

SPECTRA_CHOICES = ("auto", True, False)
# Below this many rows a forward pass runs on one thread: on a busy machine the thread pool's
# hand-off costs milliseconds, far more than the arithmetic of a few rows.
SMALL_BATCH = 256


@contextmanager
def _single_thread(on: bool):
    if not on:
        yield
        return
    prev = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(prev)


@register("mlp")
class MLPSurrogate(SpectralMixin, Surrogate):
    """Two MLP heads on the scaled inputs: ln(scalar targets) and ln(line amplitudes of the spectra).

    Parameters
    ----------
    hidden : widths of the scalar head's hidden layers.
    spectral_hidden : widths of the spectral head's hidden layers (None: same as ``hidden``).
    activation : "silu", "gelu", "tanh" or "relu".
    spectra : "auto" (learn spectra when the dataset has them), True (require them) or False.
    spectral_channels : channels whose spectra are learned (None: theta_x_ddot and theta_y_ddot).
    spectra_relative : learn each channel's lines relative to its RMS (when rms_<channel> is a
        target) and take the level from the scalar head; False: absolute line amplitudes.
    max_harmonics : most spectral lines per spectrum (the axis usually needs fewer).
    spectral_lines : the lines of the spectral head (:data:`surrogates.targets.LINE_SETS`): "auto"
        (every line the characteristic frequencies give, :func:`solver.lines.characteristic_lines`:
        1x, cage, BPFO and BPFI harmonics with their shaft sidebands, ball-waviness tones; the
        ball-pass harmonics when the dataset lacks the frequency columns), "characteristic" or
        "harmonics" (the ball-pass harmonics k BPFO only, the head before issue 12.5).
    warm_start : refit from this model's own fitted weights (both heads, the output layers mapped to
        the new target standardisation) when the inputs, targets and widths are unchanged, instead of
        a fresh initialisation (scikit-learn's meaning; the adaptive stage refits round after round).
        ``warm_started_`` says whether the last fit did.
    spectral_weight : scale of the spectral head's loss (the heads share no weights; each has its
        own optimiser, learning-rate schedule and early stopping).
    targets : scalar target columns (None: every rms_* and ptp_* column).
    derived_features : physics features appended to the inputs (:mod:`surrogates.derived`): "auto"
        (every one the dataset can feed, e.g. the bearings' radial-to-axial load ratios when the
        loads vary), None, or a list of names.
    max_epochs, batch_size, learning_rate, weight_decay, schedule, lr_patience, patience, lbfgs_iterations,
    lbfgs_patience, val_fraction, seed, device, num_threads, progress : see
    :class:`~surrogates.training.TrainConfig`. ``patience`` is 100 epochs (it was 400): in the five
    members of the ``large`` run's ensemble no head went 100 epochs without improving before its
    best epoch (264-441 scalar, 90-188 spectral), so 100 gives the same weights bit for bit, and 400
    trained 700-840 epochs where 360-540 were needed. ``lbfgs_iterations`` stays 0: full-batch
    L-BFGS members were as accurate alone (RMS θ̈x 1.45 / 10.6 % median / p95) but five of them
    averaged to 1.40 / 10.5 %, against 1.31 / 7.8 % for AdamW members: they overfit the irregular
    contact-loss cases alike (error there 10.5 / 50 % against 7.3 / 42 %).
    """

    weights_format = "pt"

    def __init__(
        self,
        hidden=(256, 256, 256, 256),
        spectral_hidden=None,
        activation="silu",
        spectra="auto",
        spectral_channels=None,
        spectra_relative=True,
        max_harmonics=64,
        spectral_lines="auto",
        spectral_weight=1.0,
        targets=None,
        derived_features="auto",
        max_epochs=4000,
        batch_size=32,
        learning_rate=3e-3,
        weight_decay=1e-3,
        schedule="plateau",
        lr_patience=40,
        patience=100,
        lbfgs_iterations=0,
        lbfgs_patience=200,
        val_fraction=0.15,
        seed=0,
        device="auto",
        num_threads=1,
        progress=True,
        warm_start=False,
    ):
        self.hidden = hidden
        self.spectral_hidden = spectral_hidden
        self.activation = activation
        self.spectra = spectra
        self.spectral_channels = spectral_channels
        self.spectra_relative = spectra_relative
        self.max_harmonics = max_harmonics
        self.spectral_lines = spectral_lines
        self.spectral_weight = spectral_weight
        self.targets = targets
        self.derived_features = derived_features
        self.max_epochs = max_epochs
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.weight_decay = weight_decay
        self.schedule = schedule
        self.lr_patience = lr_patience
        self.patience = patience
        self.lbfgs_iterations = lbfgs_iterations
        self.lbfgs_patience = lbfgs_patience
        self.val_fraction = val_fraction
        self.seed = seed
        self.device = device
        self.num_threads = num_threads
        self.progress = progress
        self.warm_start = warm_start

    # -- fitting --------------------------------------------------------------------------------------

    def _validate_params(self) -> None:
        owner = type(self).__name__
        for name in ("hidden",) + (("spectral_hidden",) if self.spectral_hidden is not None else ()):
            widths = getattr(self, name)
            if isinstance(widths, (int, np.integer)):
                raise ValueError(f"{owner}.{name} = {widths!r}; must be a sequence of layer widths, e.g. (64, 64)")
            for w in widths:
                check_range(owner, name, w, 1, 65536, integer=True)
        check_choice(owner, "activation", self.activation, ACTIVATIONS)
        check_choice(owner, "spectra", self.spectra, SPECTRA_CHOICES)
        check_choice(owner, "spectra_relative", self.spectra_relative, (True, False))
        check_range(owner, "max_harmonics", self.max_harmonics, 1, 4096, integer=True)
        check_choice(owner, "spectral_lines", self.spectral_lines, LINE_SETS)
        check_choice(owner, "warm_start", self.warm_start, (True, False))
        check_range(owner, "spectral_weight", self.spectral_weight, 0, 1e6, lo_open=True)
        check_choice(owner, "schedule", self.schedule, SCHEDULES)
        check_derived(owner, self.derived_features)
        try:
            self._train_config()  # validates the optimiser settings
        except ValueError as exc:
            raise ValueError(str(exc).replace("TrainConfig.", f"{owner}.")) from None

    def _train_config(self, description: str = "mlp") -> TrainConfig:
        return TrainConfig(
            max_epochs=self.max_epochs,
            batch_size=self.batch_size,
            learning_rate=self.learning_rate,
            weight_decay=self.weight_decay,
            schedule=self.schedule,
            lr_patience=self.lr_patience,
            patience=self.patience,
            lbfgs_iterations=self.lbfgs_iterations,
            lbfgs_patience=self.lbfgs_patience,
            val_fraction=self.val_fraction,
            seed=self.seed,
            device=self.device,
            num_threads=self.num_threads,
            progress=self.progress,
            description=description,
        )

    def _wants_spectra(self, data: SurrogateData) -> bool:
        if self.spectra is False:
            return False
        if self.spectra is True and not data.spectra:
            raise ValueError("spectra=True but the dataset has no spectra")
        return bool(data.spectra)

    def _fit(
        self,
        features: np.ndarray,
        ylog: np.ndarray,
        data: SurrogateData,
        description: str = "mlp",
        init: "MLPSurrogate | None" = None,
    ) -> None:
        """``init``: a fitted MLP with the same inputs, scalar targets and scalar-head shape whose scalar
        head is the starting point (a warm start, e.g. a distilled model's student from a teacher's
        member) instead of a random initialisation."""
        net, heads, cfg = self._prepare_fit(features, ylog, data, description, init)
        _train_side_by_side([self], features, [net], [heads], [cfg])

    def _prepare_fit(self, features, ylog, data, description="mlp", init=None):
        """Everything of a fit up to the training: target scalings, the spectral representation and the
        network (seeded initial weights, or a warm start). Returns (net, {head: Head}, TrainConfig)."""
        self.scalar_scaler_ = Standardizer.fit(ylog)
        heads = {"scalar": Head(self.scalar_scaler_.transform(ylog))}
        sizes = {"scalar": (tuple(self.hidden), ylog.shape[1])}
        self.spectral_ = None
        if self._wants_spectra(data):
            self.spectral_ = SpectralTargets.build(
                data,
                self.spectral_channels,
                int(self.max_harmonics),
                self.target_names_ if self.spectra_relative else (),
                self.spectral_lines,
            )
            logs, mask = self.spectral_.encode(data)
            self.spectral_scaler_ = Standardizer.fit(logs, mask)
            heads["spectral"] = Head(self.spectral_scaler_.transform(logs) * mask, mask, float(self.spectral_weight))
            hidden = self.hidden if self.spectral_hidden is None else self.spectral_hidden
            sizes["spectral"] = (tuple(hidden), self.spectral_.n_outputs)
        cfg = self._train_config(description)
        with seeded(cfg.seed):
            net = HeadsNet(features.shape[1], sizes, self.activation)
            if init is not None:
                self._warm_start(net, init)
            self.warm_started_ = init is None and self._warm_from_previous(net, sizes)
        return net, heads, cfg

    def _finish_fit(self, net: HeadsNet, result) -> None:
        self.net_ = net
        self.train_result_ = result.to_dict()
        self.history_ = result.history

    def fit(self, X, y=None, **fit_params):
        """:meth:`Surrogate.fit`; with ``warm_start`` and a fitted model, from its weights (see the class)."""
        with self._previous_fit_kept():
            return super().fit(X, y, **fit_params)

    @contextmanager
    def _previous_fit_kept(self):
        """With ``warm_start`` and a fitted model: what a warm start needs of the current fit, kept as
        ``_warm_previous`` while a new fit overwrites the learned state (:meth:`_warm_from_previous`)."""
        self._warm_previous = None
        if getattr(self, "warm_start", False) and self.is_fitted and hasattr(self, "net_"):
            self._warm_previous = {
                "spec": self.feature_spec_,
                "targets": self.target_names_,
                "net": self.net_,
                "scalar": self.scalar_scaler_,
                "spectral": self.spectral_,
                "spectral_scaler": getattr(self, "spectral_scaler_", None),
            }
        try:
            yield
        finally:
            self._warm_previous = None

    def _warm_from_previous(self, net: HeadsNet, sizes: dict) -> bool:
        """Load the previous fit's heads into ``net`` where everything matches; False: a cold start."""
        prev = getattr(self, "_warm_previous", None)
        if not prev or prev["spec"] != self.feature_spec_ or prev["targets"] != self.target_names_:
            return False
        if set(prev["net"].heads) != set(sizes) or (prev["spectral"] is None) != (self.spectral_ is None):
            return False
        if self.spectral_ is not None and prev["spectral"].to_dict()["basis"] != self.spectral_.to_dict()["basis"]:
            return False
        pairs = {"scalar": (prev["scalar"], self.scalar_scaler_)}
        if self.spectral_ is not None:
            pairs["spectral"] = (prev["spectral_scaler"], self.spectral_scaler_)
        states = {}
        for name, (old, new) in pairs.items():
            mine, theirs = net.heads[name], prev["net"].heads[name]
            if [p.shape for p in mine.parameters()] != [p.shape for p in theirs.parameters()]:
                return False
            states[name] = _remapped(theirs.state_dict(), old, new)
        for name, state in states.items():
            net.heads[name].load_state_dict(state)
        return True

    def _warm_start(self, net: HeadsNet, init: "MLPSurrogate") -> None:
        """Copy ``init``'s scalar head into ``net``, its output layer mapped from ``init``'s target
        standardisation to this model's (an exact affine change: same ln y before and after)."""
        if not isinstance(init, MLPSurrogate) or not init.is_fitted:
            raise ValueError(f"warm start from {type(init).__name__}: needs a fitted MLPSurrogate")
        mine, theirs = net.heads["scalar"], init.net_.heads["scalar"]
        shapes = [tuple(p.shape) for p in mine.parameters()], [tuple(p.shape) for p in theirs.parameters()]
        if (
            init.feature_spec_ != self.feature_spec_
            or init.target_names_ != self.target_names_
            or shapes[0] != shapes[1]
            or init.activation != self.activation
        ):
            raise ValueError("warm start: the initial MLP has other inputs, targets, widths or activation")
        mine.load_state_dict(_remapped(theirs.state_dict(), init.scalar_scaler_, self.scalar_scaler_))

    # -- prediction -----------------------------------------------------------------------------------

    def _head(self, name: str, features: np.ndarray) -> np.ndarray:
        x = torch.as_tensor(np.ascontiguousarray(features, dtype=np.float32))
        with torch.inference_mode(), _single_thread(len(x) <= SMALL_BATCH):
            return self.net_.heads[name](x).numpy().astype(np.float64)

    def _predict_log(self, features: np.ndarray) -> np.ndarray:
        return self.scalar_scaler_.inverse(self._head("scalar", features))

    def _spectral_log(self, features: np.ndarray) -> np.ndarray:
        """(n, C·K) ln line amplitudes."""
        logs = self.spectral_scaler_.inverse(self._head("spectral", features))
        if not any(self.spectral_.reference):
            return logs
        return self.spectral_.add_reference(logs, self._predict_log(features), self.target_names_)

    # -- persistence ----------------------------------------------------------------------------------

    def _state(self) -> tuple[dict, dict]:
        state = self._base_state()
        state.update(
            scalar_scaler=self.scalar_scaler_.to_dict(),
            train_result=self.train_result_,
            history=self.history_,
            n_features=self.feature_spec_.n_features,
            n_scalar=len(self.target_names_),
        )
        if self.spectral_ is not None:
            state.update(spectral=self.spectral_.to_dict(), spectral_scaler=self.spectral_scaler_.to_dict())
        return state, dict(self.net_.state_dict())

    def _set_state(self, state: dict, arrays: dict) -> None:
        self._set_base_state(state)
        self.scalar_scaler_ = Standardizer.from_dict(state["scalar_scaler"])
        self.train_result_ = state.get("train_result", {})
        self.history_ = state.get("history", [])
        sizes = {"scalar": (tuple(self.hidden), int(state["n_scalar"]))}
        self.spectral_ = None
        if "spectral" in state:
            self.spectral_ = SpectralTargets.from_dict(state["spectral"])
            self.spectral_scaler_ = Standardizer.from_dict(state["spectral_scaler"])
            hidden = self.hidden if self.spectral_hidden is None else self.spectral_hidden
            sizes["spectral"] = (tuple(hidden), self.spectral_.n_outputs)
        net = HeadsNet(int(state["n_features"]), sizes, self.activation)
        net.load_state_dict(arrays)
        self.net_ = net.eval()


def _remapped(state: dict, old: Standardizer, new: Standardizer) -> dict:
    """A head's state dict with its output layer mapped from the ``old`` target standardisation to the
    ``new`` one (an exact affine change: the same ln y before and after)."""
    state = {k: v.clone() for k, v in state.items()}
    last = max(int(k.split(".")[0]) for k in state)
    scale = torch.as_tensor(old.std / new.std, dtype=torch.float32)
    shift = torch.as_tensor((old.mean - new.mean) / new.std, dtype=torch.float32)
    state[f"{last}.weight"] = state[f"{last}.weight"] * scale[:, None]
    state[f"{last}.bias"] = state[f"{last}.bias"] * scale + shift
    return state


def fit_stack(members: "list[MLPSurrogate]", data, descriptions=None) -> "list[MLPSurrogate]":
    """Fit MLPs that differ only in ``seed`` (an ensemble's members) on the same data side by side, in one
    batched training (:func:`surrogates.training.train_networks`), for a fraction of the time of one
    after the other. Each member's weights are the same whichever members share its stack (one alone is
    trained beside a copy of itself for that). A member with ``warm_start`` starts from its previous fit
    as in :meth:`MLPSurrogate.fit`. Returns ``members``, fitted."""
    members = list(members)
    if not members:
        return members
    descriptions = list(descriptions or [f"member {i + 1}/{len(members)}" for i in range(len(members))])
    free = ("seed", "progress", "warm_start")  # what may differ between networks trained side by side
    shared = [{k: v for k, v in m.get_params(deep=False).items() if k not in free} for m in members]
    if any(type(m) is not type(members[0]) or p != shared[0] for m, p in zip(members, shared)):
        raise ValueError("fit_stack: the members must be MLPs with the same hyperparameters but the seed")
    train = as_training_data(data)
    prepared = []
    for member, description in zip(members, descriptions):
        with member._previous_fit_kept():
            features, ylog = member._begin_fit(train)
            prepared.append((features, *member._prepare_fit(features, ylog, train, description)))
    features = prepared[0][0]
    if any(not np.array_equal(p[0], features) for p in prepared):
        raise ValueError("members fitted side by side must see the same inputs")
    nets, heads, configs = [p[1] for p in prepared], [p[2] for p in prepared], [p[3] for p in prepared]
    if len(nets) == 1:  # a stack of one differs from a slice of a larger one: train it beside a copy
        _train_side_by_side(members, features, nets + [copy.deepcopy(nets[0])], heads * 2, configs * 2, pad=True)
    else:
        _train_side_by_side(members, features, nets, heads, configs)
    return members


def _train_side_by_side(members, features, nets, heads, configs, pad: bool = False) -> None:
    """Train the prepared ``nets`` (one per member; ``pad``: a last stand-in) in one stack, then hand each
    member its network and training record."""
    with seeded(configs[0].seed):
        results = train_networks(nets, features, heads, configs, pad=pad)
    for member, net, result in zip(members, nets, results):
        member._finish_fit(net, result)
