"""Recovery after a detected line break (issue 13): the control system switches to the reduced
mooring model, the detected line removed.

What switches, the moment a detector names a line (``lines_broken_mask``):

- the observer's linear mooring model ``G_mo`` (thesis eq. 2.36b) becomes the reduced spread's
  linearisation at rest (the intact one is the same construction, thesis eq. 2.22-2.23), so
  its bias stops carrying the lost stiffness;
- the PID's proportional gain is re-tuned to keep its designed closed-loop periods:
  ``K_p = M w_n^2 - G_mo`` (the tuning rule of :func:`posmoor.control.pid.pid_gains_from_periods`)
  grows by the stiffness the mooring lost;
- the model-based line-break detector follows the observer's new ``G_mo`` (its residual stays
  the environmental load) and no longer counts the line;
- setpoint chasing and the backstepping law (and the reliability indices they compute) drop
  the line: the block writes ``line_active_detected`` (1 intact, 0 detected broken), which
  they read instead of the plant's true ``line_active``;
- the supervisor gets ``lines_broken`` from the detector (a rule on it moves to dp-assist in
  the built-in scenarios).

Without this block (no ``detection.recovery``) setpoint chasing and the backstepping law read
the plant's ``line_active``: the simulated truth, i.e. the knowledge of a scheduled break from
the moment it happens (the thesis' line-break studies).

A ``recovery`` event names the line and what switched. The switch is opt-in
(``detection.recovery``), so runs without it are unchanged.
"""

from __future__ import annotations

import numpy as np

from posmoor.signals import Bus, Port, Signal


class RecoveryBlock:
    """Switch the observer, the controller and the residual detector to the reduced mooring.

    Reads ``lines_broken_mask`` (n,). Writes ``line_active_detected`` (n,) [-] (1 intact,
    0 removed after its detection) for setpoint chasing and the backstepping law, and changes
    the model matrices of the blocks it was attached to (:meth:`attach`). ``STATE`` holds the
    lines already removed; a resumed run re-installs them as soon as its state is restored
    (:meth:`restored`, called by the engine).

    Parameters
    ----------
    system : MooringSystem
        The intact spread.
    G_mo : (6, 6) array
        The intact linear mooring stiffness the observer and the controller were built
        with. [N/m, N m/rad]
    sample_time : float
        [s]
    """

    name = "recovery"
    STATE = ("applied",)

    def __init__(self, system, G_mo, sample_time: float):
        self.system = system
        self.G0 = np.array(G_mo, dtype=float)
        self.n = system.n_lines
        self.sample_time = float(sample_time)
        self.inputs = {"lines_broken_mask": Port((self.n,), "1")}
        self.outputs = {
            "line_active_detected": Signal(
                (self.n,), ("line",), "1", "1 intact, 0 broken as detected (control's mask)"
            )
        }
        self.targets: list = []

    def attach(self, blocks) -> None:
        """Find the blocks that hold a mooring model: observers (``set_mooring_stiffness``),
        the controller (``retune_mooring``, directly or inside the hybrid controller) and
        the residual detector."""
        self.observers = [b for b in blocks if hasattr(b, "set_mooring_stiffness")]
        self.controllers = []
        for b in blocks:
            inner = getattr(b, "inner", b)
            if hasattr(inner, "retune_mooring"):
                self.controllers.append(inner)
        self.detectors = [b for b in blocks if hasattr(b, "set_model_lines")]

    def reset(self, t0: float, bus: Bus) -> None:
        self.applied = np.zeros(self.n)
        self._installed = np.zeros(self.n, dtype=bool)
        self._G = self.G0.copy()
        self.events: list[tuple[float, str]] = []
        bus["line_active_detected"] = np.ones(self.n)

    def reduced_stiffness(self, broken) -> np.ndarray:
        """Linear stiffness at rest of the spread without the given lines (bool mask)."""
        idx = np.flatnonzero(broken)
        if idx.size == 0:
            return self.G0.copy()
        return np.asarray(self.system.with_broken(*idx).linearised().G_mo, dtype=float)

    def _install(self, want, fresh: bool) -> list[str]:
        """Give the attached blocks the spread without the lines in ``want``; the observer's
        bias moves with its model (:func:`shift_bias`) only for lines found now."""
        G_new = self.reduced_stiffness(want)
        done = []
        for obs in getattr(self, "observers", []):
            obs.set_mooring_stiffness(G_new)
            if fresh:
                shift_bias(obs, self._G, G_new)
            done.append(f"observer {obs.name} mooring model")
        for ctl in getattr(self, "controllers", []):
            kp = ctl.retune_mooring(self._G, G_new)
            done.append(
                "PID K_p -> [" + ", ".join(f"{k:.3g}" for k in np.diag(kp)) + "] (same periods)"
            )
        for det in getattr(self, "detectors", []):
            det.set_model_lines(~want, G_new)
            done.append(f"{det.name} model")
        self._G = G_new
        return done

    def restored(self) -> None:
        """After ``run --resume`` restored ``applied``: install the reduced models at once,
        before any block steps (the models are not block state). No bias shift (the
        observer's restored state holds it) and no event (the checkpoint's events do)."""
        want = self.applied > 0.5
        if want.any():
            self._install(want, fresh=False)
            self._installed = want.copy()

    def update(self, t: float, bus: Bus) -> None:
        m = bus["lines_broken_mask"]
        if m.sum() == 0.0 and not self._installed.any() and not self.applied.any():
            return  # the usual case: nothing broken, nothing to install
        mask = m > 0.5
        # lines found broken at this update (a resumed run installed its own in restored())
        fresh = bool(np.any(mask & (self.applied < 0.5)))
        self.applied[mask] = 1.0
        want = self.applied > 0.5
        if np.array_equal(want, self._installed):
            return
        bus["line_active_detected"] = np.where(want, 0.0, 1.0)
        done = self._install(want, fresh)
        new = np.flatnonzero(want & ~self._installed)
        self._installed = want.copy()
        lines = ", ".join(f"line {i + 1}" for i in new)
        text = (
            f"recovery {self.name}: reduced mooring without {lines}: " + "; ".join(done)
            if done
            else f"recovery {self.name}: {lines} removed (no block holds a mooring model)"
        )
        bus.events.append((float(t), text))
        self.events.append((float(t), text))


def shift_bias(obs, G_old, G_new) -> None:
    """Bumpless switch of an observer's mooring model: its bias moves by ``(G_new - G_old)
    eta_hat``, so the load it models, ``b - G_mo eta`` (earth-fixed, thesis eq. 2.36b), is
    the same just before and after. That bias is where the old model's would have converged
    under the new one; without the shift the observer starts the new model with a load step
    of the lost stiffness times the offset (MN at a 15-20 m excursion), which a saturating
    dp-assist loop can turn into a lasting surge cycle (docs/supervision.md)."""
    from posmoor.navigation.model import S_B, S_ETA

    x = getattr(obs, "x", None)
    if x is None:
        return
    eta = np.array(x[S_ETA], dtype=float)
    x[S_B] += (np.asarray(G_new, dtype=float) - np.asarray(G_old, dtype=float)) @ eta


def recovery_block(det, plant, sample_time: float) -> RecoveryBlock:
    """The block of ``detection.recovery: true`` (needs a mooring layout and a detector)."""
    if plant.mooring_system is None or plant.mooring is None:
        raise ValueError(
            "detection.recovery = true needs a mooring layout (mooring.layout): it switches "
            "to the spread without the detected line"
        )
    if det.line_break_tension is None and det.line_break_residual is None:
        raise ValueError(
            "detection.recovery = true needs a line-break detector: set "
            "detection.line_break_residual (no load cells) or detection.line_break_tension "
            "(with sensors.tension)"
        )
    return RecoveryBlock(plant.mooring_system, plant.mooring.G_mo, sample_time)
