"""Image -> joint calibration (paper 5.3): a 2-6-2 MLP trained with Bayesian regularisation (MATLAB trainbr).

trainbr = Levenberg-Marquardt on F = beta E_D + alpha E_W with MacKay's evidence updates of alpha and beta
(Foresee & Hagan 1997): gamma = N_w - 2 alpha tr(H^-1), alpha = gamma / (2 E_W), beta = (N - gamma) / (2 E_D),
with H = 2 beta J'J + 2 alpha I the Gauss-Newton Hessian of F. Inputs and targets are scaled to [-1, 1]
(mapminmax, as MATLAB does). gamma, the effective number of parameters, is reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cpgdraw.assets import ASSETS_DIR, load_format, write_json
from cpgdraw.assets.errors import CpgdrawError

FORMAT = "cpgdraw.calibration"
VERSION = 1
DEFAULT_CALIBRATION = "calibration.json"


@dataclass(frozen=True)
class TrainConfig:
    hidden: int = 6
    epochs: int = 1000
    mu: float = 0.005  # MATLAB's initial mu
    mu_dec: float = 0.1
    mu_inc: float = 10.0
    mu_max: float = 1e10
    seed: int = 0


class MLP:
    """n_in - hidden (tanh) - n_out (linear); parameters in one flat vector."""

    def __init__(self, n_in: int, hidden: int, n_out: int):
        self.shapes = [(hidden, n_in), (hidden,), (n_out, hidden), (n_out,)]
        self.n_params = sum(int(np.prod(s)) for s in self.shapes)
        self.n_in, self.hidden, self.n_out = n_in, hidden, n_out

    def unpack(self, w: np.ndarray):
        out, i = [], 0
        for s in self.shapes:
            n = int(np.prod(s))
            out.append(w[i : i + n].reshape(s))
            i += n
        return out

    def init(self, rng: np.random.Generator) -> np.ndarray:
        W1 = rng.uniform(-1, 1, (self.hidden, self.n_in)) * np.sqrt(3.0 / self.n_in)
        W2 = rng.uniform(-1, 1, (self.n_out, self.hidden)) * np.sqrt(3.0 / self.hidden)
        return np.concatenate([W1.ravel(), np.zeros(self.hidden), W2.ravel(), np.zeros(self.n_out)])

    def forward(self, w: np.ndarray, X: np.ndarray) -> np.ndarray:
        W1, b1, W2, b2 = self.unpack(w)
        return np.tanh(X @ W1.T + b1) @ W2.T + b2

    def jacobian(self, w: np.ndarray, X: np.ndarray) -> np.ndarray:
        """d outputs / d w, shape (N * n_out, n_params), rows ordered sample-major."""
        W1, b1, W2, _ = self.unpack(w)
        hid = np.tanh(X @ W1.T + b1)  # (N, H)
        dh = 1.0 - hid**2
        N = len(X)
        J = np.zeros((N, self.n_out, self.n_params))
        for o in range(self.n_out):
            back = dh * W2[o]  # (N, H): d out_o / d pre-activation
            J[:, o, : self.hidden * self.n_in] = (back[:, :, None] * X[:, None, :]).reshape(N, -1)
            k = self.hidden * self.n_in
            J[:, o, k : k + self.hidden] = back
            k += self.hidden
            J[:, o, k + o * self.hidden : k + (o + 1) * self.hidden] = hid
            J[:, o, k + self.n_out * self.hidden + o] = 1.0
        return J.reshape(N * self.n_out, -1)


@dataclass
class TrainResult:
    weights: np.ndarray
    gamma: float  # effective number of parameters
    alpha: float
    beta: float
    epochs: int
    mse: float  # on scaled targets
    history: list = field(default_factory=list)


def trainbr(net: MLP, X: np.ndarray, Y: np.ndarray, config: TrainConfig = TrainConfig()) -> TrainResult:
    """Bayesian-regularised Levenberg-Marquardt on scaled data X (N, n_in), Y (N, n_out)."""
    rng = np.random.default_rng(config.seed)
    w = net.init(rng)
    n_w, n_data = net.n_params, Y.size
    alpha, beta, mu = 0.0, 1.0, config.mu
    gamma = float(n_w)
    history = []

    def objective(w_):
        e = (net.forward(w_, X) - Y).ravel()
        return e, float(e @ e), float(w_ @ w_)

    e, E_D, E_W = objective(w)
    epochs = 0
    for _ in range(config.epochs):
        epochs += 1
        J = net.jacobian(w, X)
        JtJ, Jte = J.T @ J, J.T @ e
        F = beta * E_D + alpha * E_W
        while True:
            step = np.linalg.solve(beta * JtJ + (alpha + mu) * np.eye(n_w), -(beta * Jte + alpha * w))
            e_new, E_D_new, E_W_new = objective(w + step)
            if beta * E_D_new + alpha * E_W_new < F:
                w, e, E_D, E_W = w + step, e_new, E_D_new, E_W_new
                mu = max(mu * config.mu_dec, 1e-20)
                break
            mu *= config.mu_inc
            if mu > config.mu_max:
                break
        if mu > config.mu_max:
            break
        H = 2 * beta * JtJ + 2 * alpha * np.eye(n_w)  # Gauss-Newton Hessian of F at the new point (approx.)
        gamma = float(n_w - 2 * alpha * np.trace(np.linalg.inv(H + 1e-12 * np.eye(n_w)))) if alpha > 0 else float(n_w)
        alpha = gamma / (2 * E_W) if E_W > 0 else alpha
        beta = (n_data - gamma) / (2 * E_D) if E_D > 0 else beta
        history.append((E_D / n_data, gamma))
        if E_D / n_data < 1e-12:
            break
    return TrainResult(w, gamma, alpha, beta, epochs, E_D / n_data, history)


# a fit whose scaled training error stays above this has collapsed: with few samples the evidence updates can
# drive alpha up until every weight is zero (a constant map, gamma ~ 0); healthy fits reach ~3e-6 with 200
# postures and ~1e-4 with 10
COLLAPSED_MSE = 0.01
RESTARTS = 8


def _fitted(X: np.ndarray, Y: np.ndarray, config: TrainConfig) -> TrainResult:
    """trainbr from config.seed, and from the next seeds while the fit has collapsed (the best kept);
    CpgdrawError if every start collapses."""
    from dataclasses import replace

    best = None
    for k in range(RESTARTS):
        result = trainbr(MLP(2, config.hidden, 2), X, Y, replace(config, seed=config.seed + k))
        if best is None or result.mse < best.mse:
            best = result
        if best.mse < COLLAPSED_MSE:
            return best
    raise CpgdrawError(
        f"the calibration fit collapsed from {RESTARTS} starts (scaled error {best.mse:.3g}, "
        f"{best.gamma:.1f} effective parameters of {len(best.weights)}): take more postures"
    )


def _minmax(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = a.min(axis=0), a.max(axis=0)
    return lo, np.where(hi > lo, hi - lo, 1.0)


@dataclass
class Calibration:
    """Sheet position (mm) -> start joints (LShoulderRoll, LElbowRoll) in rad."""

    weights: np.ndarray
    hidden: int
    x_range: tuple[np.ndarray, np.ndarray]  # (min, span) of the inputs
    y_range: tuple[np.ndarray, np.ndarray]
    meta: dict = field(default_factory=dict)

    @classmethod
    def fit(
        cls,
        positions_mm: np.ndarray,
        joints_rad: np.ndarray,
        config: TrainConfig = TrainConfig(),
        meta: dict | None = None,
    ) -> tuple[Calibration, TrainResult]:
        positions_mm, joints_rad = np.asarray(positions_mm, float), np.asarray(joints_rad, float)
        if len(positions_mm) < 10 or positions_mm.shape != joints_rad.shape or positions_mm.shape[1] != 2:
            raise CpgdrawError(f"need >= 10 (position, joints) pairs of shape (n, 2), got {positions_mm.shape}")
        xr, yr = _minmax(positions_mm), _minmax(joints_rad)
        X = 2 * (positions_mm - xr[0]) / xr[1] - 1
        Y = 2 * (joints_rad - yr[0]) / yr[1] - 1
        result = _fitted(X, Y, config)
        info = {
            "gamma": result.gamma,
            "n_params": MLP(2, config.hidden, 2).n_params,
            "epochs": result.epochs,
            "train_mse_scaled": result.mse,
            "samples": len(X),
        }
        return cls(result.weights, config.hidden, xr, yr, {**(meta or {}), **info}), result

    def joints_for(self, start_mm, extrapolate: bool = False) -> np.ndarray:
        """(q_sr, q_er) in rad for a sheet point (2,) or points (n, 2) in mm. Outside the calibrated region
        (+5%) only with extrapolate=True (a rough guess, e.g. to tell whether a point is in reach)."""
        p = np.asarray(start_mm, dtype=float)
        if p.shape[-1] != 2 or not np.all(np.isfinite(p)):
            raise CpgdrawError(f"start_mm must be finite (x, y) in mm, got {start_mm!r}")
        lo, span = self.x_range
        outside = np.any(p < lo - 0.05 * span) or np.any(p > lo + 1.05 * span)
        if outside and not extrapolate:
            pts = p.reshape(-1, 2)
            bad = pts[np.any((pts < lo - 0.05 * span) | (pts > lo + 1.05 * span), axis=1)]
            raise CpgdrawError(
                f"{len(bad)} of {len(pts)} points (e.g. {np.round(bad[0], 1).tolist()} mm) are outside the calibrated "
                f"region [{lo[0]:.0f}, {lo[0] + span[0]:.0f}] x [{lo[1]:.0f}, {lo[1] + span[1]:.0f}] mm"
            )
        X = 2 * (p.reshape(-1, 2) - lo) / span - 1
        Y = MLP(2, self.hidden, 2).forward(self.weights, X)
        q = (Y + 1) / 2 * self.y_range[1] + self.y_range[0]
        return q.reshape(p.shape)

    def to_dict(self) -> dict:
        return {
            "format": FORMAT,
            "version": VERSION,
            "hidden": self.hidden,
            "weights": self.weights.tolist(),
            "x_min": self.x_range[0].tolist(),
            "x_span": self.x_range[1].tolist(),
            "y_min": self.y_range[0].tolist(),
            "y_span": self.y_range[1].tolist(),
            "meta": self.meta,
        }

    def save(self, path) -> None:
        write_json(path, self.to_dict())

    @classmethod
    def load(cls, path) -> Calibration:
        d = load_format(path, FORMAT, (VERSION,), "cpgdraw calibrate --out DIR")
        try:
            arr = lambda k: np.array(d[k], dtype=float)  # noqa: E731
            cal = cls(
                arr("weights"),
                int(d["hidden"]),
                (arr("x_min"), arr("x_span")),
                (arr("y_min"), arr("y_span")),
                dict(d.get("meta", {})),
            )
        except (KeyError, TypeError, ValueError) as e:
            raise CpgdrawError(f"corrupt calibration file {path}: {e}") from None
        if cal.weights.size != MLP(2, cal.hidden, 2).n_params or not np.all(np.isfinite(cal.weights)):
            raise CpgdrawError(f"corrupt calibration file {path}: weights do not fit a 2-{cal.hidden}-2 network")
        return cal

    @classmethod
    def load_default(cls) -> Calibration:
        return cls.load(ASSETS_DIR / DEFAULT_CALIBRATION)
