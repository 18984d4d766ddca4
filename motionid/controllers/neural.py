"""Neural-network controllers: NN (30 parameters) and NNTD (154 parameters), source §4.2.2.

One hidden layer. Inputs are the states (``theta_a, theta_h, theta_a', theta_h'``), divided by
fixed input scales so that the weights are of order one, at each configured delay; outputs are
the two joint torques, ``tau = torque_scale * (W2 f(s (W1 u + b1)) / s + b2)`` with the hidden
scale ``s`` (``hidden_scale``, default 0.1).

Activation (smooth leaky ReLU): ``f(x) = x + c (x - sqrt(x^2 + 1e-4)) / 2``, slope 1 for
x >> 0 and ``negative_slope = 1 + c`` for x << 0. The source prints ``c = 0.7`` (slope 1.7
below zero, :data:`PRINTED_NEGATIVE_SLOPE`), but its published code (Wang's chapter IV
scripts) used ``f(a) = a + (0.7/50) ln(1 + exp(-50 a))``: slope 1 above zero and **0.3**
below, a conventional leaky ReLU (:data:`CODE_NEGATIVE_SLOPE`; ``negative_slope=0.3``, whose
bend is ``sqrt(1e-4) = 0.01`` wide here against ``1/50`` there). The default is 0.3: from
starts around the pre-trained NN on 20 s of the bundled recording its best fit was 0.486 deg
against 0.533 with 1.7 (docs/notes/benchmarks-chronicle.md,
"NN formulation and episodes, 2026-12-22").
Results written before 2026-12-22 name their slope (1.7 then).

The hidden scale changes the parameterization, not the law: the activation is the printed one
for every ``s``, and ``(W1, b1, W2)`` at scale ``s`` is the same network as
``(W1 s / s', b1 s / s', W2 s' / s)`` at scale ``s'`` (:meth:`NeuralNetwork.embed_network`
converts). It matters to IPOPT: the activation bends within ``|x| ~ sqrt(1e-4) = 0.01`` of zero,
so with ``s = 1`` and weights of order one a hidden unit's curvature changes over weight steps
of about 0.01; with ``s = 0.1`` over steps of about 0.1. Measured on the bundled recording from
the FPD-nested start (docs/notes/benchmarks-chronicle.md, "The networks' hidden scale"): NNTD on 20 s took 146
iterations (49.7 s) against 463 (431.5 s), fit 0.089 against 0.087 deg; NN on 100 s 144
against 214. Results written before the hidden scale existed have ``s = 1``
(:data:`LEGACY_HIDDEN_SCALE`).

Parameter order: ``w1_<h>_<i>`` (hidden unit h, input i), ``b1_<h>``, ``w2_<o>_<h>``, ``b2_<o>``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller
from motionid.controllers.linear import JOINTS
from motionid.errors import MotionIdError

STATE_LABELS = ("ankle", "hip", "ankle_rate", "hip_rate")
#: Fixed input normalization [rad, rad, rad/s, rad/s]: typical magnitudes in quiet stance.
INPUT_SCALE = (0.05, 0.1, 0.2, 0.5)
#: Output scale [N m].
TORQUE_SCALE = 100.0
#: Printed activation: slope 1.7 for x << 0 ...
PRINTED_NEGATIVE_SLOPE = 1.7
#: ... and the one of the source's code: 0.3.
CODE_NEGATIVE_SLOPE = 0.3
SMOOTHING = 1e-4
#: Default weight decay [deg^2]: 0.6 % of the FPD fit's objective on the bundled recording;
#: ``weight_decay=0`` is the source's objective.
WEIGHT_DECAY = 1e-4
#: Default hidden scale ``s`` (see the module docstring) ...
HIDDEN_SCALE = 0.1
#: ... and the one of a configuration that does not name it (written before it existed).
LEGACY_HIDDEN_SCALE = 1.0


#: Bends of the smooth leaky ReLU (the ``activation`` option): motionid's and the source's code's.
BENDS = ("sqrt", "softplus")
#: Sharpness of the source's softplus bend, ``ln(1 + exp(-50 a)) / 50``.
SOFTPLUS_SHARPNESS = 50.0


def activation(x: Any, negative_slope: float = CODE_NEGATIVE_SLOPE, bend: str = "sqrt") -> Any:
    """Smooth leaky ReLU: slope 1 for x >> 0, ``negative_slope`` for x << 0 (module docstring).

    ``bend="sqrt"``: ``x + c (x - sqrt(x^2 + 1e-4)) / 2``; ``"softplus"``, the source's code:
    ``x - c ln(1 + exp(-50 x)) / 50`` (``c = negative_slope - 1``; evaluated without overflow).
    """
    c = negative_slope - 1.0
    symbolic = isinstance(x, ca.SX | ca.MX | ca.DM)
    if bend == "softplus":
        z = -SOFTPLUS_SHARPNESS * x
        soft = (ca.fmax(z, 0) + ca.log1p(ca.exp(-ca.fabs(z)))) if symbolic else np.logaddexp(0.0, z)
        return x - c * soft / SOFTPLUS_SHARPNESS
    return x + c * (x - ca.sqrt(x * x + SMOOTHING)) / 2 if symbolic \
        else x + c * (x - np.sqrt(x * x + SMOOTHING)) / 2


class NeuralNetwork(Controller):
    """One-hidden-layer network on present and delayed states.

    Parameters
    ----------
    hidden : int
        Number of hidden units (default 4, as the source's NN).
    delays : sequence of float
        Input delays [s]; ``(0,)`` is the NN of the source, ``(0, 0.06, 0.12, 0.18)`` with 8
        hidden units the NNTD.
    negative_slope : float
        Activation slope for large negative inputs (default 0.3 as the source's code; 1.7 as
        printed, see the module docstring).
    activation : {"sqrt", "softplus"}
        The bend of the smooth leaky ReLU (:func:`activation`): ``"sqrt"`` (default) or the
        source's code's ``"softplus"``, the bend of its published networks (BENCHMARKS.md,
        "The source's published networks in motionid").
    weight_bound : float
        Bound on the magnitude of every weight and bias (default 10, dimensionless).
    weight_decay : float
        ``weight_decay * sum(p^2)`` [deg^2] is added to the objective (default
        :data:`WEIGHT_DECAY`; 0 is the source's objective). It makes the optimum unique: without
        it unused hidden units and the symmetry between units leave flat directions in which
        IPOPT wanders (measured on 20 s of the bundled recording from the FPD-nested start:
        1000 iterations without converging; with 1e-4, 160 iterations, 7.7 s).
    hidden_scale : float
        Scale ``s`` of the hidden units' pre-activations (default :data:`HIDDEN_SCALE`; see
        the module docstring). The same law for every value; the weights' values and the
        meaning of ``weight_bound`` change with it.
    input_scale : sequence of 4 float
        The states are divided by these [rad, rad, rad/s, rad/s] before the first layer
        (default :data:`INPUT_SCALE`; ``(1, 1, 1, 1)`` feeds the raw states, as the source).
        Like the hidden scale, a reparameterization of the same law.
    """

    #: the two-link standing plant: ankle and hip angles and rates, ankle and hip torques
    n_x = 4
    n_tau = 2

    name = "nn"

    def __init__(self, hidden: int = 4, delays: Sequence[float] = (0.0,),
                 negative_slope: float = CODE_NEGATIVE_SLOPE, weight_bound: float = 10.0,
                 weight_decay: float = WEIGHT_DECAY, hidden_scale: float = HIDDEN_SCALE,
                 input_scale: Sequence[float] = INPUT_SCALE, activation: str = "sqrt") -> None:
        if not isinstance(hidden, int | np.integer) or isinstance(hidden, bool) or hidden < 1:
            raise MotionIdError(f"{self.name}: hidden must be a positive integer, got {hidden!r}")
        try:
            d = np.asarray([float(v) for v in delays])
        except (TypeError, ValueError):
            raise MotionIdError(f"{self.name}: delays must be numbers of seconds, got {delays!r}") from None
        if d.size < 1 or not np.all(np.isfinite(d)) or np.any(d < 0) or np.any(np.diff(d) <= 0):
            raise MotionIdError(f"{self.name}: delays must be >= 0 s and strictly increasing, "
                                f"got {d.tolist()}")
        if not (np.isfinite(negative_slope)):
            raise MotionIdError(f"{self.name}: negative_slope must be finite, got {negative_slope!r}")
        if activation not in BENDS:
            raise MotionIdError(f"{self.name}: activation must be one of {', '.join(BENDS)}, "
                                f"got {activation!r}")
        if not (np.isfinite(weight_bound) and weight_bound > 0):
            raise MotionIdError(f"{self.name}: weight_bound must be positive, got {weight_bound!r}")
        if not (np.isfinite(weight_decay) and weight_decay >= 0):
            raise MotionIdError(f"{self.name}: weight_decay must be >= 0, got {weight_decay!r}")
        if not (isinstance(hidden_scale, int | float) and not isinstance(hidden_scale, bool)
                and np.isfinite(hidden_scale) and hidden_scale > 0):
            raise MotionIdError(f"{self.name}: hidden_scale must be a positive number, "
                                f"got {hidden_scale!r}")
        try:
            scale = tuple(float(v) for v in input_scale)
        except (TypeError, ValueError):
            scale = ()
        if len(scale) != len(STATE_LABELS) or not all(np.isfinite(v) and v > 0 for v in scale):
            raise MotionIdError(f"{self.name}: input_scale must be {len(STATE_LABELS)} positive "
                                f"numbers [rad, rad, rad/s, rad/s], got {input_scale!r}")
        self.input_scale = scale
        self.weight_decay = float(weight_decay)
        self.hidden_scale = float(hidden_scale)
        self.hidden = int(hidden)
        self.delays = tuple(float(v) for v in d)
        self.negative_slope = float(negative_slope)
        self.bend = activation
        self.weight_bound = float(weight_bound)
        inputs = [f"{s}_d{k}" for k in range(d.size) for s in STATE_LABELS]
        names = [f"w1_{h}_{i}" for h in range(self.hidden) for i in inputs]
        names += [f"b1_{h}" for h in range(self.hidden)]
        names += [f"w2_{o}_{h}" for o in JOINTS for h in range(self.hidden)]
        names += [f"b2_{o}" for o in JOINTS]
        self._names = tuple(names)
        self.n_inputs = len(inputs)

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Weights and biases (see the module docstring)."""
        return self._names

    @property
    def parameter_units(self) -> tuple[str, ...]:
        """All dimensionless (inputs and outputs are normalized)."""
        return ("1",) * len(self._names)

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Every weight and bias within ``+-weight_bound``."""
        n = len(self._names)
        return np.full(n, -self.weight_bound), np.full(n, self.weight_bound)

    def scale(self) -> np.ndarray:
        """Weights of order one."""
        return np.ones(len(self._names))

    def source_units(self) -> np.ndarray:
        """The source's unit of each weight in this parameterization: its network took the
        raw states [rad, rad/s] and had no hidden scale, so one of its units is
        ``input_scale / s`` of a first-layer weight, ``1 / s`` of a hidden bias, ``s`` of an
        output weight and 1 of an output bias (``s`` the hidden scale): the source's weights
        times these are this network's. Its random starts were +-1 of these around its
        pre-trained network; motionid's are +-1 of its own (docs/notes/benchmarks-chronicle.md,
        "NN formulation and episodes, 2026-12-22", compares the two)."""
        s = self.hidden_scale
        w1 = np.tile(np.asarray(self.input_scale) / s, len(self.delays) * self.hidden)
        return np.concatenate([w1, np.full(self.hidden, 1.0 / s), np.full(2 * self.hidden, s),
                               np.ones(2)])

    def max_delay(self, upper: np.ndarray) -> float:
        """The longest input delay [s]."""
        return self.delays[-1]

    def penalty(self, p: Any) -> Any:
        """``weight_decay`` times the sum of squared weights and biases [deg^2]."""
        return 0.0 if self.weight_decay == 0 else self.weight_decay * ca.sumsqr(p)

    def _split(self, p: Any):
        H, I = self.hidden, self.n_inputs
        w1 = ca.reshape(p[: H * I], I, H).T
        b1 = p[H * I: H * I + H]
        o = H * I + H
        w2 = ca.reshape(p[o: o + 2 * H], H, 2).T
        b2 = p[o + 2 * H: o + 2 * H + 2]
        return w1, b1, w2, b2

    def torque(self, x: Any, p: Any, delayed: Any = None) -> Any:
        """Joint torques [N m]."""
        scale = ca.DM(self.input_scale)
        u = ca.vertcat(*((x if (d == 0 or delayed is None) else delayed(d)) / scale
                         for d in self.delays))
        w1, b1, w2, b2 = self._split(p)
        s = self.hidden_scale
        hidden = activation(s * (w1 @ u + b1), self.negative_slope, self.bend)
        return TORQUE_SCALE * (w2 @ hidden / s + b2)

    def embed_fpd(self, fpd_parameters: dict[str, float], bias: float = 3.0,
                  jitter: float = 0.01, seed: int = 0) -> np.ndarray:
        """Weights whose network equals an FPD law wherever the torque stays within
        ``+-(bias - 0.1) * TORQUE_SCALE`` [N m] (about 290 N m by default), to within the
        activation's smoothing: ``TORQUE_SCALE * 0.7e-4 / (4 s^2 (bias - |tau| / TORQUE_SCALE))``
        [N m] (``s`` the hidden scale; 0.07 N m at 50 N m with the defaults).

        Two hidden units carry the two FPD torque rows and work in the linear part of the
        activation (pre-activation offset by ``s * bias``); the output biases cancel the offset and
        add the reference terms; delayed inputs get zero weights. The other units get small
        random weights (``+-jitter``, seeded) into the hidden layer and zero output weights, so
        that their gradients do not vanish. FPD is thus nested in the network, and an identified
        FPD optimum is a start that already fits the data.

        Raises
        ------
        MotionIdError
            With fewer than 2 hidden units, or weights beyond ``weight_bound``.
        """
        from motionid.controllers.linear import FPD

        if self.hidden < 2:
            raise MotionIdError(f"{self.name}.embed_fpd needs at least 2 hidden units, got {self.hidden}")
        p = FPD().check_parameters(fpd_parameters)
        k = p[:8].reshape(2, 4)  # tau = k @ [ref - theta, -theta']
        const = k[:, :2] @ p[8:10]
        rng = np.random.default_rng(seed)
        H, n_in = self.hidden, self.n_inputs
        w1 = rng.uniform(-jitter, jitter, (H, n_in))
        b1 = rng.uniform(-jitter, jitter, H)
        w2 = np.zeros((2, H))
        w1[:2, :] = 0.0
        w1[:2, :4] = -k * np.asarray(self.input_scale) / TORQUE_SCALE
        b1[:2] = bias
        w2[0, 0] = w2[1, 1] = 1.0
        s = self.hidden_scale
        b2 = const / TORQUE_SCALE - activation(s * bias, self.negative_slope, self.bend) / s
        out = np.concatenate([w1.ravel(), b1, w2.ravel(), b2])
        if np.max(np.abs(out)) > self.weight_bound:
            raise MotionIdError(f"{self.name}.embed_fpd: weight {np.max(np.abs(out)):.3g} exceeds "
                                f"weight_bound {self.weight_bound:g}")
        return out

    def embed_network(self, other: NeuralNetwork, parameters: Any, jitter: float = 0.01,
                      seed: int = 0) -> np.ndarray:
        """Weights whose network equals a smaller one exactly (e.g. an NN inside the NNTD).

        ``other`` must have at most this network's hidden units, a subset of its delays and
        the same activation; its hidden and input scales may differ (its weights are
        converted). Its
        units are copied into the first hidden units (weights on delays it lacks are zero);
        the other units get small random input weights (``+-jitter``, seeded) and zero output
        weights, as in :meth:`embed_fpd`.

        Raises
        ------
        MotionIdError
            If ``other`` has more hidden units, a delay this network lacks, or another slope.
        """
        if other.hidden > self.hidden:
            raise MotionIdError(f"{self.name}.embed_network: {other.name} has {other.hidden} hidden "
                                f"units, more than {self.hidden}")
        missing = [d for d in other.delays if d not in self.delays]
        if missing:
            raise MotionIdError(f"{self.name}.embed_network: delays {missing} of {other.name} are "
                                f"not among {list(self.delays)}")
        if other.negative_slope != self.negative_slope:
            raise MotionIdError(f"{self.name}.embed_network: negative_slope {other.negative_slope:g}"
                                f" of {other.name} differs from {self.negative_slope:g}")
        if other.bend != self.bend:
            raise MotionIdError(f"{self.name}.embed_network: activation {other.bend!r} of "
                                f"{other.name} differs from {self.bend!r}")
        q = other.check_parameters(parameters)
        h_o, i_o, n_s = other.hidden, other.n_inputs, len(STATE_LABELS)
        w1_o = q[:h_o * i_o].reshape(h_o, i_o)
        b1_o = q[h_o * i_o:h_o * i_o + h_o]
        w2_o = q[h_o * i_o + h_o:h_o * i_o + 3 * h_o].reshape(2, h_o)
        ratio = other.hidden_scale / self.hidden_scale  # the same pre-activations, torques
        inputs = np.tile(np.asarray(self.input_scale) / np.asarray(other.input_scale),
                         len(other.delays))
        w1_o, b1_o, w2_o = w1_o * ratio * inputs, b1_o * ratio, w2_o / ratio
        rng = np.random.default_rng(seed)
        H = self.hidden
        w1 = rng.uniform(-jitter, jitter, (H, self.n_inputs))
        b1 = rng.uniform(-jitter, jitter, H)
        w2 = np.zeros((2, H))
        w1[:h_o] = 0.0
        for k, d in enumerate(other.delays):
            j = self.delays.index(d)
            w1[:h_o, j * n_s:(j + 1) * n_s] = w1_o[:, k * n_s:(k + 1) * n_s]
        b1[:h_o] = b1_o
        w2[:, :h_o] = w2_o
        return np.concatenate([w1.ravel(), b1, w2.ravel(), q[-2:]])

    def parameters_from(self, saved: Controller, parameters: Any) -> np.ndarray | None:
        """As :meth:`Controller.parameters_from`, and weights saved at another hidden or input
        scale converted to this one (the same network, :meth:`embed_network`)."""
        same = super().parameters_from(saved, parameters)
        if same is not None or not self.config_differences(saved) <= {"hidden_scale",
                                                                       "input_scale"}:
            return same
        return self.check_parameters(self.embed_network(saved, saved.check_parameters(parameters)))

    def to_dict(self) -> dict:
        """Configuration: hidden units, delays, activation slope, weight bound and decay,
        hidden scale."""
        return {"controller": self.name, "hidden": self.hidden, "delays": list(self.delays),
                "negative_slope": self.negative_slope, "weight_bound": self.weight_bound,
                "weight_decay": self.weight_decay, "hidden_scale": self.hidden_scale,
                "input_scale": list(self.input_scale), "activation": self.bend}


class NN(NeuralNetwork):
    """The source's NN: 4 hidden units on the present state (30 parameters)."""

    name = "nn"

    def __init__(self, hidden: int = 4, delays: Sequence[float] = (0.0,), **options: Any) -> None:
        super().__init__(hidden, delays, **options)


class NNTD(NeuralNetwork):
    """The source's NNTD: 8 hidden units on the state now and 60/120/180 ms ago (154 parameters)."""

    name = "nntd"

    def __init__(self, hidden: int = 8, delays: Sequence[float] = (0.0, 0.06, 0.12, 0.18),
                 **options: Any) -> None:
        super().__init__(hidden, delays, **options)
