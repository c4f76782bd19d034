"""Rhythm-generator cell presets of the MLMP-CPG (Rowat & Selverston 1997; paper section 2).

The four patterns differ only in the cell's conductances, its injected-current factor and its membrane
time constant. Values are the authors' published MLMP-CPG parameters (see docs/design.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from cpgdraw.assets.errors import CpgdrawError


@dataclass(frozen=True)
class RGPattern:
    """Parameters of one Rowat-Selverston rhythm-generator cell (eqs 1-5).

    sigma_f: fast (calcium) conductance in eq 4; sets the N shape of the I-V curve.
    sigma_s: slow (potassium) conductance in eq 5.
    current_factor: multiplies the injected current i_inj.
    tau_m: membrane time constant in seconds; tau_s = 20 tau_m (eq 3).
    """

    name: str
    sigma_f: float
    sigma_s: float
    current_factor: float
    tau_m: float

    @property
    def tau_s(self) -> float:
        return 20.0 * self.tau_m


PATTERNS: dict[str, RGPattern] = {
    # Bistable: a current pulse switches V to a new level that holds after the pulse (used for lines).
    "plateau": RGPattern("plateau", sigma_f=5.0, sigma_s=0.1, current_factor=1.0, tau_m=0.1),
    # Monostable: V follows the pulse and returns to rest afterwards.
    "quiescent": RGPattern("quiescent", sigma_f=0.5, sigma_s=0.5, current_factor=5.0, tau_m=0.1),
    # Stable focus: damped oscillation after the pulse.
    "almost-oscillation": RGPattern("almost-oscillation", sigma_f=0.9, sigma_s=5.0, current_factor=1.0, tau_m=0.1),
    # Unstable focus inside a limit cycle: keeps oscillating.
    "oscillation": RGPattern("oscillation", sigma_f=10.0, sigma_s=10.0, current_factor=1.0, tau_m=0.1),
}


def get_pattern(pattern: str | RGPattern) -> RGPattern:
    """Look a preset up by name; ValueError lists the valid names."""
    if isinstance(pattern, RGPattern):
        return pattern
    try:
        return PATTERNS[pattern]
    except (KeyError, TypeError):
        raise CpgdrawError(f"unknown RG pattern {pattern!r}; valid: {', '.join(PATTERNS)}") from None
