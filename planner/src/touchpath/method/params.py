"""Method parameters (paper Table 1) and the optimiser settings, as one validated value.

Names follow the paper: ``alpha`` = (alpha_1..alpha_4) of (7); ``beta_p, gamma_p, sigma_p``
shape g1^p; ``a_v, b_v`` h^v; ``a_psi, b_psi`` h^psi (17); ``a_p, b_p`` h^p (18);
``w1_p, w1_o`` weigh (10); ``w_p, w_o`` form W (21); ``d_r, d_g, e_th`` the insertion
test (4.5); ``n_q`` the number of evaluation poses. Lengths in m, angles in rad.

Settings not in Table 1: the optimiser's initial simplex steps (``step_position_m``,
``step_orientation_rad``; docs/method.md section 3 explains why not MATLAB's default), the
paper's Nelder-Mead budget and tolerances (5.1), and the baseline's ``sigma_hat`` (5.2).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from touchpath.method.errors import PlannerError

__all__ = ["AUTO", "PRESETS", "MethodParams", "preset", "preset_names"]

SimplexKind = Literal["per_kind", "matlab"]
OptimizerKind = Literal["jit", "scipy", "lean"]


@dataclass(frozen=True)
class MethodParams:
    """All parameters of one correction; immutable, validated on construction."""

    alpha: tuple[float, float, float, float]
    beta_p: float
    gamma_p: float
    sigma_p: float
    a_v: float
    b_v: float
    a_psi: float
    b_psi: float
    a_p: float
    b_p: float
    w1_p: float
    w1_o: float
    w_p: float
    w_o: float
    d_r: float
    d_g: float
    e_th: float = 0.5
    n_q: int = 101
    # Optimiser (paper 5.1): maxfev = maxfev_per_dof * D, TolFun = fatol, TolX = xatol.
    maxfev_per_dof: int = 2000
    fatol: float = 1e-4
    xatol: float = 1e-4
    simplex: SimplexKind = "per_kind"
    # "jit": SciPy's Nelder-Mead compiled with the compiled objective
    # (touchpath.method.optimizer_jit.JitNelderMead); "scipy": scipy.optimize.minimize(method=
    # "Nelder-Mead") on the NumPy kernel; "lean": the same algorithm step for step in Python
    # (touchpath.method.optimizer.LeanNelderMead). All three take the same steps.
    optimizer: OptimizerKind = "jit"
    step_position_m: float = 0.05
    step_orientation_rad: float = 0.3
    # Baseline (5.2): width of the joint-space Gaussian (29).
    sigma_hat: float = 0.1
    insertion: bool = True
    # Ours (docs/method.md section 11): a contact whose moment's lever arm |n| / |f| is below
    # this (m) gives no orientation term. 0 keeps every moment, as the paper does.
    min_lever_m: float = 0.0
    # Ours (section 17): the proposed method's step is shortened so that no control point
    # turns by more than the turn h^psi asks for (touchpath.method.turn_step). False: the
    # paper's full step.
    limit_turn_step: bool = True
    # Ours (section 18): the proposed method's optimiser also starts from the path turned
    # about the newest contact's moment and keeps the lower minimum
    # (touchpath.method.moment_start). False: the paper's single start.
    moment_start: bool = True

    def __post_init__(self) -> None:
        alpha = tuple(float(a) for a in self.alpha)
        if len(alpha) != 4:
            raise PlannerError(f"alpha needs 4 weights (alpha_1..alpha_4), got {len(alpha)}")
        object.__setattr__(self, "alpha", alpha)
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float | int) and not isinstance(v, bool) and not math.isfinite(v):
                raise PlannerError(f"{f.name} must be finite, got {v}")
        if any(a < 0 for a in alpha):
            raise PlannerError(f"alpha weights must be >= 0, got {alpha}")
        positive = ["gamma_p", "sigma_p", "a_v", "a_psi", "a_p", "d_r", "d_g"]
        positive += ["step_position_m", "step_orientation_rad", "sigma_hat", "fatol", "xatol"]
        for name in positive:
            if not getattr(self, name) > 0:
                raise PlannerError(f"{name} must be > 0, got {getattr(self, name)}")
        for name in ["beta_p", "b_p", "w1_p", "w1_o", "w_p", "w_o", "b_psi", "b_v", "min_lever_m"]:
            if getattr(self, name) < 0:
                raise PlannerError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not 0.0 <= self.e_th <= 1.0:
            raise PlannerError(f"e_th must be in [0, 1] (E of (27) is), got {self.e_th}")
        if int(self.n_q) != self.n_q or self.n_q < 2:
            raise PlannerError(f"n_q must be an integer >= 2, got {self.n_q}")
        if int(self.maxfev_per_dof) != self.maxfev_per_dof or self.maxfev_per_dof < 1:
            raise PlannerError(f"maxfev_per_dof must be an integer >= 1, got {self.maxfev_per_dof}")
        if self.simplex not in ("per_kind", "matlab"):
            raise PlannerError(f"simplex must be 'per_kind' or 'matlab', got {self.simplex!r}")
        if self.optimizer not in ("jit", "scipy", "lean"):
            raise PlannerError(
                f"optimizer must be 'jit', 'scipy' or 'lean', got {self.optimizer!r}"
            )

    def replace(self, **changes: Any) -> MethodParams:
        """A copy with some fields changed (validated again); unknown names are an error."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise PlannerError(f"unknown parameter(s) {unknown}; valid: {sorted(names)}")
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping of every field."""
        d = dataclasses.asdict(self)
        d["alpha"] = list(self.alpha)
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> MethodParams:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise PlannerError(f"unknown parameter(s) {unknown}; valid: {sorted(names)}")
        d = dict(data)
        if "alpha" in d:
            d["alpha"] = tuple(d["alpha"])
        return cls(**d)


_COMMON: dict[str, Any] = dict(
    beta_p=0.1, gamma_p=0.1, a_v=5.0, b_v=math.pi / 12, a_psi=20.0, b_psi=0.1,
    a_p=10.0, w1_p=1.0, d_g=0.01, e_th=0.5, n_q=101,
)  # fmt: skip

#: Table 1 (a), (b), (c), named after the scenes.
PRESETS: dict[str, MethodParams] = {
    "part_box_unloading": MethodParams(
        alpha=(1, 1, 2, 2), sigma_p=0.5, b_p=0.1, w1_o=0.0, w_p=1.0, w_o=1.0, d_r=0.3,
        **_COMMON,
    ),
    "yarn_cone_removal": MethodParams(
        alpha=(1, 30, 30, 10), sigma_p=0.05, b_p=0.08, w1_o=1.0, w_p=30.0, w_o=0.5, d_r=0.05,
        **_COMMON,
    ),
    "part_extraction": MethodParams(
        alpha=(1, 10, 10, 5), sigma_p=0.05, b_p=0.08, w1_o=1.0, w_p=20.0, w_o=0.1, d_r=0.1,
        **_COMMON,
    ),
}  # fmt: skip


AUTO = "auto"
"""The preset for any other task: widths from the held object's size
(touchpath.method.auto_params)."""


def preset_names() -> list[str]:
    """Names of the presets: Table 1's three and ``auto``."""
    return sorted([*PRESETS, AUTO])


def preset(name: str, **overrides: Any) -> MethodParams:
    """Preset ``name`` with optional field overrides (``auto`` at the default object size;
    a job derives it from the task's held object, touchpath.planner.job.task_params)."""
    if name == AUTO:
        from touchpath.method.auto_params import auto_params

        return auto_params(None, **overrides)
    try:
        base = PRESETS[name]
    except KeyError:
        raise PlannerError(f"unknown preset {name!r}; valid: {preset_names()}") from None
    return base.replace(**overrides) if overrides else base
