"""What each environment version fixes about the simulation: solver, timestep, limits, posture.

Gymnasium's rule is that a change of environment behaviour is a new version: results and
datasets of ``BaxterImitate/<Task>-v0`` stay reproducible because everything that v1
changed is looked up here by version, not edited in place. :class:`Dynamics` is that
record; :data:`DYNAMICS` holds one per version and :func:`dynamics` returns it.

Version 0 (``Pour-v0``, ``Place-v0``): MuJoCo's Newton solver with elliptic friction cones
(``impratio`` 10), 100 iterations, a 2 ms step, 50 substeps per 10 Hz control step; the
position servos are sent the action's joint targets as they are (a far target is reached
as fast as the torque limits allow, up to 5 times Baxter's published joint speeds); the
acting arm's start posture is whichever inverse-kinematics solution the solver lands on
(either of the two wrist branches).

Version 1 (``Pour-v1``, ``Place-v1``): Baxter's published joint speed limits are enforced
(:attr:`Dynamics.speed_limited`): the servo set-point slews toward the action's target at
no more than :data:`baxter_imitate.world.robot.VELOCITY_LIMITS` (the way Baxter's joint position
mode moves at a speed ratio); the start posture takes one wrist branch
(:attr:`Dynamics.canonical_wrist`); and the physics is cheaper: a 5 ms step (20 substeps
a control step) with MuJoCo's constraint islands and midphase off (see :data:`DYNAMICS`
for what each change bought).
"""

from __future__ import annotations

import dataclasses

import mujoco

CONTROL_HZ = 10  # policy actions per second, every version


@dataclasses.dataclass(frozen=True)
class Dynamics:
    """The simulation settings of one environment version.

    Attributes:
        version: the environment version (the ``-v<N>`` of the ids).
        timestep: physics step (s).
        cone: friction cone, ``"elliptic"`` or ``"pyramidal"``.
        impratio: frictional-to-normal impedance ratio (MuJoCo ``opt.impratio``).
        iterations: constraint solver iterations.
        ls_iterations: line-search iterations of the solver.
        tolerance: solver tolerance (MuJoCo ``opt.tolerance``).
        disabled: MuJoCo features switched off (names of ``mjtDisableBit`` without the
            ``mjDSBL_`` prefix, lower case).
        speed_limited: whether the servo set-points slew toward the action at no more than
            Baxter's published joint velocity limits.
        canonical_wrist: whether the start posture is put on the wrist branch with
            ``w1 >= 0`` (the neutral pose's), rather than whichever the IK finds.

    """

    version: int
    timestep: float = 0.002
    cone: str = "elliptic"
    impratio: float = 10.0
    iterations: int = 100
    ls_iterations: int = 50
    tolerance: float = 1e-8
    disabled: tuple[str, ...] = ()
    speed_limited: bool = False
    canonical_wrist: bool = False

    def __post_init__(self) -> None:
        if self.cone not in ("elliptic", "pyramidal"):
            raise ValueError(f"cone must be 'elliptic' or 'pyramidal', got {self.cone!r}")
        steps = 1.0 / (CONTROL_HZ * self.timestep)
        if abs(steps - round(steps)) > 1e-9:
            raise ValueError(
                f"timestep {self.timestep} s does not divide the {1 / CONTROL_HZ} s control period"
            )

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(1.0 / (CONTROL_HZ * self.timestep)))

    def apply(self, option) -> None:
        """Write these settings into a model's or a spec's ``option`` (``MjOption``)."""
        option.timestep = self.timestep
        option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        option.cone = (
            mujoco.mjtCone.mjCONE_ELLIPTIC
            if self.cone == "elliptic"
            else mujoco.mjtCone.mjCONE_PYRAMIDAL
        )
        option.impratio = self.impratio
        option.iterations = self.iterations
        option.ls_iterations = self.ls_iterations
        option.tolerance = self.tolerance
        for name in self.disabled:
            option.disableflags |= int(getattr(mujoco.mjtDisableBit, f"mjDSBL_{name.upper()}"))


DYNAMICS = {
    0: Dynamics(version=0),
    # v1's solver settings, measured on 24 pouring episodes (the expert, side by side with
    # v0's, one core): a 5 ms step (20 substeps; 4 ms would not split a control step into
    # the dataset's two 20 Hz frames) bought 2.51x the physics steps/s; turning off
    # constraint islands and the midphase (no gain for one arm, a cup and ~20 beads)
    # another 1.16x, 2.91x in all; the expert poured 24/24, every bead landing, as on v0
    # (beads sink up to 6 mm into surfaces, against 1 mm). Pyramidal cones (0.93x, beads
    # slipped out of the tilted cup), CG (0.81x) and 20 solver iterations (the grip
    # slipped: 4/20 pours) were measured and rejected.
    1: Dynamics(
        version=1,
        timestep=0.005,
        disabled=("island", "midphase"),
        speed_limited=True,
        canonical_wrist=True,
    ),
}
LATEST_VERSION = max(DYNAMICS)


def dynamics(version: int | Dynamics | None = None) -> Dynamics:
    """The :class:`Dynamics` of an environment version (``None``: the newest).

    Raises:
        ValueError: for a version that does not exist, listing those that do.

    """
    if isinstance(version, Dynamics):
        return version
    if version is None:
        return DYNAMICS[LATEST_VERSION]
    try:
        return DYNAMICS[int(version)]
    except (KeyError, TypeError, ValueError):
        raise ValueError(
            f"no environment version {version!r}; the versions are {sorted(DYNAMICS)}"
        ) from None
