"""A Jueying-class 12-DoF quadruped built from Table I of the paper.

No public URDF of the original Jueying exists, so the model is generated here from the
published specification. Geometry and masses (all SI units; base frame x forward, y left, z up):

* trunk: box 0.85 x 0.30 x 0.30 m, 30.4 kg (the rest of the 42 kg total is in the legs);
* per leg (2.9 kg): a hip-roll housing (0.10 m cube, 1.2 kg), an upper leg (capsule, radius
  0.035 m, 0.33 m between the hip-pitch and knee axes, 1.2 kg), a lower leg (capsule, radius
  0.02 m, 0.34 m from the knee axis to the foot centre, 0.4 kg) and a sphere foot (radius
  0.025 m, 0.1 kg) on a fixed joint, so contacts can be read per foot;
* hip-roll axes at x = +-0.30 m, y = +-0.10 m on the trunk's mid-plane; the hip-pitch axis
  0.10 m further out (legs swing in the planes y = +-0.20 m, clear of the trunk sides);
* hip roll turns about +x, hip pitch and knee about -y, so the Table II offsets (hip pitch about
  -0.79 rad, knee about +1.64 rad) put the knee behind the hip and the foot under it.

Inertias are those of the primitive shapes (uniform density); collision shapes equal the
visual ones. Joint ranges, peak torques (N m) and peak velocities (rad/s) are those of Table I.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

LEG_NAMES: tuple[str, ...] = ("FL", "FR", "RL", "RR")
JOINT_KINDS: tuple[str, ...] = ("hip_roll", "hip_pitch", "knee")

TRUNK_SIZE = (0.85, 0.30, 0.30)  # [m] length x width x height
TRUNK_MASS = 30.4  # [kg]
HIP_X, HIP_Y = 0.30, 0.10  # [m] hip-roll axis position in the trunk frame
HIP_PITCH_Y_OFFSET = 0.10  # [m] lateral offset from the hip-roll to the hip-pitch axis
HIP_HOUSING = (0.10, 1.2)  # [m] cube edge, [kg]
UPPER_LEG = (0.33, 0.035, 1.2)  # [m] length, [m] radius, [kg]
LOWER_LEG = (0.34, 0.020, 0.4)  # [m] length, [m] radius, [kg]
FOOT = (0.025, 0.1)  # [m] radius, [kg]

#: Joint ranges of Table I, per joint kind [rad].
JOINT_RANGE = {
    "hip_roll": (-0.523, 0.523),
    "hip_pitch": (-2.792, 0.349),
    "knee": (0.698, 2.792),
}
PEAK_TORQUE = {"hip_roll": 75.0, "hip_pitch": 75.0, "knee": 130.0}  # [N m]
PEAK_VELOCITY = 19.0  # [rad/s], all joints


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in the actuated-joint order (FL, FR, RL, RR) x (roll, pitch, knee)."""

    lower: np.ndarray  # [rad], shape (12,)
    upper: np.ndarray  # [rad], shape (12,)
    torque: np.ndarray  # [N m], shape (12,)
    velocity: np.ndarray  # [rad/s], shape (12,)

    def to_joint_angles(self, normalised: np.ndarray) -> np.ndarray:
        """Map a normalised target in [-1, 1] (the tanh output of the policy) to joint angles."""
        return self.lower + 0.5 * (np.asarray(normalised) + 1.0) * (self.upper - self.lower)


def joint_limits() -> JointLimits:
    kinds = [k for _ in LEG_NAMES for k in JOINT_KINDS]
    return JointLimits(
        lower=np.array([JOINT_RANGE[k][0] for k in kinds]),
        upper=np.array([JOINT_RANGE[k][1] for k in kinds]),
        torque=np.array([PEAK_TORQUE[k] for k in kinds]),
        velocity=np.full(len(kinds), PEAK_VELOCITY),
    )


#: CPG offset o of Table II per leg (hip roll, hip pitch, knee), in pre-tanh units.
CPG_OFFSET_PER_LEG = (0.0, 0.28, -0.1)


def nominal_joint_angles() -> np.ndarray:
    """Standing posture [rad]: the Table II offsets through tanh and the joint-limit rescaling."""
    offsets = np.tile(CPG_OFFSET_PER_LEG, len(LEG_NAMES))
    return joint_limits().to_joint_angles(np.tanh(offsets))


def foot_height_below_hip(hip_pitch: float, knee: float) -> float:
    """Vertical distance [m] from the hip-pitch axis down to the foot's lowest point.

    Both pitch axes point along -y, so a joint angle q turns the leg by -q about +y.
    """
    upper_len, lower_len = UPPER_LEG[0], LOWER_LEG[0]
    thigh = -hip_pitch
    shank = thigh - knee
    return upper_len * math.cos(thigh) + lower_len * math.cos(shank) + FOOT[0]


def nominal_base_height() -> float:
    """Trunk-centre height [m] above flat ground in the nominal standing posture."""
    q = nominal_joint_angles()
    return foot_height_below_hip(q[1], q[2])


def _inertia_xml(mass: float, ixx: float, iyy: float, izz: float, z: float = 0.0) -> str:
    return (
        f'<inertial><origin xyz="0 0 {z:.4f}"/><mass value="{mass:.4f}"/>'
        f'<inertia ixx="{ixx:.6f}" ixy="0" ixz="0" iyy="{iyy:.6f}" iyz="0" izz="{izz:.6f}"/>'
        "</inertial>"
    )


def _box_link(name: str, size: tuple[float, float, float], mass: float) -> str:
    x, y, z = size
    inertia = _inertia_xml(
        mass, mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12
    )
    geometry = f'<geometry><box size="{x} {y} {z}"/></geometry>'
    return (
        f'<link name="{name}">{inertia}<visual>{geometry}</visual>'
        f"<collision>{geometry}</collision></link>"
    )


def _capsule_link(name: str, length: float, radius: float, mass: float) -> str:
    """A capsule hanging along -z from the joint axis, ending `length` below it."""
    cylinder = max(length - 2 * radius, 1e-3)
    ixx = mass * (3 * radius**2 + length**2) / 12
    inertia = _inertia_xml(mass, ixx, ixx, mass * radius**2 / 2, z=-length / 2)
    geometry = f'<geometry><capsule radius="{radius}" length="{cylinder:.4f}"/></geometry>'
    origin = f'<origin xyz="0 0 {-length / 2:.4f}"/>'
    return (
        f'<link name="{name}">{inertia}<visual>{origin}{geometry}</visual>'
        f"<collision>{origin}{geometry}</collision></link>"
    )


def _sphere_link(name: str, radius: float, mass: float) -> str:
    i = 2 * mass * radius**2 / 5
    geometry = f'<geometry><sphere radius="{radius}"/></geometry>'
    return (
        f'<link name="{name}">{_inertia_xml(mass, i, i, i)}<visual>{geometry}</visual>'
        f"<collision>{geometry}</collision></link>"
    )


def _revolute(name: str, parent: str, child: str, xyz: tuple, axis: tuple, kind: str) -> str:
    lo, hi = JOINT_RANGE[kind]
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}"/><axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>'
        f'<limit lower="{lo}" upper="{hi}" effort="{PEAK_TORQUE[kind]}" '
        f'velocity="{PEAK_VELOCITY}"/></joint>'
    )


def build_urdf() -> str:
    """The quadruped as URDF text (link order: per leg hip, upper, lower, foot)."""
    parts = ['<?xml version="1.0"?>', '<robot name="jueying_class">']
    parts.append(_box_link("trunk", TRUNK_SIZE, TRUNK_MASS))
    for leg in LEG_NAMES:
        sx = 1.0 if leg[0] == "F" else -1.0
        sy = 1.0 if leg[1] == "L" else -1.0
        hip, upper, lower, foot = (f"{leg}_{p}" for p in ("hip", "upper", "lower", "foot"))
        parts.append(_box_link(hip, (HIP_HOUSING[0],) * 3, HIP_HOUSING[1]))
        parts.append(_capsule_link(upper, *UPPER_LEG))
        parts.append(_capsule_link(lower, *LOWER_LEG))
        parts.append(_sphere_link(foot, *FOOT))
        parts.append(
            _revolute(f"{leg}_hip_roll", "trunk", hip, (sx * HIP_X, sy * HIP_Y, 0), (1, 0, 0),
                      "hip_roll")
        )
        parts.append(
            _revolute(f"{leg}_hip_pitch", hip, upper, (0, sy * HIP_PITCH_Y_OFFSET, 0),
                      (0, -1, 0), "hip_pitch")
        )
        parts.append(
            _revolute(f"{leg}_knee", upper, lower, (0, 0, -UPPER_LEG[0]), (0, -1, 0), "knee")
        )
        parts.append(
            f'<joint name="{leg}_foot_fixed" type="fixed"><parent link="{lower}"/>'
            f'<child link="{foot}"/><origin xyz="0 0 {-LOWER_LEG[0]}"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)


def write_urdf(directory: Path) -> Path:
    """Write the URDF into `directory` (idempotent) and return its path."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / "jueying_class.urdf"
    text = build_urdf()
    if not path.exists() or path.read_text() != text:
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return path
