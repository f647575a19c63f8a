"""Segment dimensions and masses for a height, mass and sex, from de Leva (1996).

The table ships with the package (``core/data/de_leva_1996.csv``, copied from the project's reference data).
Limb lengths, masses and centre-of-mass positions are de Leva's. Two things the table does not give are
taken from Winter (2009, "Biomechanics and Motor Control of Human Movement", fig. 4.1): the ankle joint
height (0.039 H) and the hip and shoulder joint widths. The head and trunk share what remains of the
stature above the hip joints in de Leva's proportions, so the standing character is exactly H tall.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import cache
from pathlib import Path

DATA_DIR = Path(__file__).with_name("data")
# The walker's strength (its torque limits and servo stiffness, character.torque_limits / servo_gains) grows with its
# mass up to this, and stops growing there.
STRENGTH_MASS_KG = 90.0


@cache
def _table() -> dict[str, dict[str, float]]:
    rows: dict[str, dict[str, float]] = {}
    with open(DATA_DIR / "de_leva_1996.csv", newline="", encoding="utf-8") as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    for r in csv.DictReader(lines):
        rows[r["segment"]] = {k: float(v) for k, v in r.items() if k not in ("segment", "endpoints")}
    return rows


@dataclass(frozen=True)
class Segment:
    length: float  # m, joint to joint (or end to end)
    mass: float  # kg
    com: float  # centre of mass as a fraction of length from the proximal / cranial end
    radius: float  # m, of the drawn and colliding shape


@dataclass(frozen=True)
class Body:
    """All dimensions in metres, masses in kilograms, for one person."""

    height: float
    mass: float
    sex: str
    head: Segment
    trunk: Segment
    upper_arm: Segment
    forearm: Segment  # forearm and hand together (no wrist joint); length to the wrist
    hand_length: float
    thigh: Segment
    shank: Segment  # knee joint centre to ankle joint centre
    foot_length: float
    foot_width: float
    foot_height: float  # thickness of the sole box
    foot_mass: float
    foot_com_from_heel: float  # fraction of foot length
    ankle_height: float  # ankle joint centre above the ground when standing
    heel_behind_ankle: float  # horizontal distance from heel to ankle joint centre
    hip_half_width: float  # lateral distance of each hip joint centre from the midline
    shoulder_half_width: float
    shoulder_below_neck: float  # shoulder joint centre below the trunk's top (C7)

    @property
    def toe_ahead_of_ankle(self) -> float:
        """Horizontal distance from the ankle joint centre to the toe edge of the sole."""
        return self.foot_length - self.heel_behind_ankle

    @property
    def hip_height(self) -> float:
        return self.ankle_height + self.shank.length + self.thigh.length

    @property
    def leg_length(self) -> float:
        """Hip joint centre to the ground, standing (the L of Froude numbers and step-length norms)."""
        return self.hip_height


def body_dimensions(height_m: float, mass_kg: float, sex: str) -> Body:
    t = _table()
    s = "male" if sex == "male" else "female"
    H, M = height_m, mass_kg

    def pct(seg: str) -> float:
        return t[seg][f"mass_pct_{s}"]

    # Whole-body masses add to 100 % (female rounding to 99.99 %); normalise so the total is exactly M.
    parts = {
        "head": pct("head"),
        "trunk": pct("trunk"),
        "upper_arm": pct("upper_arm"),
        "forearm": pct("forearm") + pct("hand"),
        "thigh": pct("thigh"),
        "shank": pct("shank"),
        "foot": pct("foot"),
    }
    total = (
        parts["head"]
        + parts["trunk"]
        + 2 * sum(parts[k] for k in ("upper_arm", "forearm", "thigh", "shank", "foot"))
    )
    m = {k: M * v / total for k, v in parts.items()}

    def L(seg: str) -> float:
        return H * t[seg][f"len_frac_{s}"]

    def com(seg: str) -> float:
        return t[seg][f"com_pct_{s}"] / 100.0

    ankle_h = 0.039 * H
    thigh_l, shank_l = L("thigh"), L("shank_ajc")
    hip_h = ankle_h + shank_l + thigh_l
    # head + trunk fill the rest of the stature in de Leva's proportions
    above = H - hip_h
    k = above / (L("head") + L("trunk"))
    head_l, trunk_l = L("head") * k, L("trunk") * k
    # forearm+hand centre of mass (from the elbow) by the parallel-axis sum of the two parts
    fa_l, hand_l = L("forearm"), L("hand")
    fa_com = (pct("forearm") * com("forearm") * fa_l + pct("hand") * (fa_l + com("hand") * hand_l)) / (
        (pct("forearm") + pct("hand")) * fa_l
    )
    foot_l = L("foot")
    girth = (M / 70.0 / (H / 1.75) ** 2) ** 0.5  # sqrt of the BMI over the default walker's (22.9)
    r_scale = H / 1.75 * girth  # radii grow with girth
    return Body(
        height=H,
        mass=M,
        sex=s,
        head=Segment(head_l, m["head"], com("head"), 0.085 * r_scale),
        trunk=Segment(trunk_l, m["trunk"], com("trunk"), 0.125 * r_scale),
        upper_arm=Segment(L("upper_arm"), m["upper_arm"], com("upper_arm"), 0.042 * r_scale),
        forearm=Segment(fa_l, m["forearm"], fa_com, 0.034 * r_scale),
        hand_length=hand_l,
        thigh=Segment(thigh_l, m["thigh"], com("thigh"), 0.07 * r_scale),
        shank=Segment(shank_l, m["shank"], com("shank_ajc"), 0.048 * r_scale),
        foot_length=foot_l,
        foot_width=0.38 * foot_l,
        foot_height=0.6 * ankle_h,
        foot_mass=m["foot"],
        foot_com_from_heel=com("foot"),
        ankle_height=ankle_h,
        heel_behind_ankle=0.23 * foot_l,
        hip_half_width=0.05 * H,
        # the shoulders broaden with girth as the trunk does, so that the arms hang clear of it
        shoulder_half_width=0.1 * H * max(1.0, girth),
        shoulder_below_neck=0.03 * H,
    )
