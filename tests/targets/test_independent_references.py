"""Published test values of another library, run against the generated modules.

The values are WPILib's own unit tests (wpimath, edu.wpi.first.math.kinematics:
DifferentialDriveKinematicsTest, MecanumDriveKinematicsTest, SwerveDriveKinematicsTest), with
their tolerances. WPILib uses the conventions of framework.md: x forward, y left, omega
counter-clockwise, mecanum wheels FL, FR, RL, RR with rollers in the X pattern, swerve module
angle 0 = forward. Positions there are (+-12, +-12) (inches; the kinematics are unit-free).
"""

import math

import numpy as np
import pytest

MECANUM = {"L": 12.0, "W": 12.0}
SWERVE = {"L": 12.0, "W": 12.0}


@pytest.mark.parametrize(("twist", "wheels"), [
    ((5, 0, 0), (5.0, 5.0, 5.0, 5.0)),
    ((0, 4, 0), (-4.0, 4.0, 4.0, -4.0)),
    ((0, 0, 2 * math.pi), (-150.79645, 150.79645, -150.79645, 150.79645)),
    ((2, 3, 1), (-25.0, 29.0, -19.0, 23.0)),
])
def test_wpilib_mecanum_inverse(numpy_of, twist, wheels):
    u = numpy_of("mecanum").ik_local(np.array(twist, float), MECANUM)
    assert np.allclose(u, wheels, atol=0.1)


@pytest.mark.parametrize(("wheels", "twist"), [
    ((3.536, 3.536, 3.536, 3.536), (3.536, 0, 0)),
    ((-2.828427, 2.828427, 2.828427, -2.828427), (0, 2.8284, 0)),
    ((-150.79645, 150.79645, -150.79645, 150.79645), (0, 0, 2 * math.pi)),
    ((-17.677670, 20.51, -13.44, 16.26), (1.413, 2.122, 0.707)),
    ((0, 16.971, -16.971, 33.941), (8.48525, -8.48525, 0.707)),
    ((2.12, 21.92, -12.02, 36.06), (12.02, -7.07, 0.707)),
])
def test_wpilib_mecanum_forward(numpy_of, wheels, twist):
    xi = numpy_of("mecanum").fk_local(np.array(wheels, float), MECANUM)
    assert np.allclose(xi, twist, atol=0.1)


@pytest.mark.parametrize(("twist", "wheels"), [
    ((0, 0, 0), (0.0, 0.0)),
    ((3, 0, 0), (3.0, 3.0)),
    ((0, 0, math.pi), (-0.381 * math.pi, 0.381 * math.pi)),
])
def test_wpilib_differential_inverse(numpy_of, twist, wheels):
    u = numpy_of("diffdrive").ik_local(np.array(twist, float), {"L": 0.762})
    assert np.allclose(u, wheels, rtol=0, atol=1e-9)


@pytest.mark.parametrize(("wheels", "twist"), [
    ((0, 0), (0, 0, 0)),
    ((3, 3), (3.0, 0.0, 0.0)),
    ((0.381 * math.pi, -0.381 * math.pi), (0.0, 0.0, -math.pi)),
])
def test_wpilib_differential_forward(numpy_of, wheels, twist):
    xi = numpy_of("diffdrive").fk_local(np.array(wheels, float), {"L": 0.762})
    assert np.allclose(xi, twist, rtol=0, atol=1e-9)


def _module_vectors(u):
    """Swerve inputs (4 speeds, 4 angles) -> module velocity vectors, which do not depend on
    the (speed, angle) vs (-speed, angle + pi) ambiguity."""
    speeds, angles = u[:4], u[4:]
    return np.stack([speeds * np.cos(angles), speeds * np.sin(angles)], axis=-1)


def _states(pairs):
    speeds = np.array([s for s, _ in pairs], float)
    angles = np.radians([a for _, a in pairs])
    return np.concatenate([speeds, angles])


@pytest.mark.parametrize(("twist", "states", "tolerance"), [
    ((5, 0, 0), [(5.0, 0.0)] * 4, 1e-9),
    ((0, 5, 0), [(5.0, 90.0)] * 4, 1e-9),
    ((0, 0, 2 * math.pi), [(106.63, 135.0), (106.63, 45.0), (106.63, -135.0),
                           (106.63, -45.0)], 0.1),
])
def test_wpilib_swerve_inverse(numpy_of, twist, states, tolerance):
    u = numpy_of("swerve4").ik_local(np.array(twist, float), SWERVE)
    assert np.allclose(_module_vectors(u), _module_vectors(_states(states)), atol=tolerance)


@pytest.mark.parametrize(("states", "twist"), [
    ([(5.0, 90.0)] * 4, (0.0, 5.0, 0.0)),
    ([(106.629, 135), (106.629, 45), (106.629, -135), (106.629, -45)], (0, 0, 2 * math.pi)),
    ([(0.0, 0.0), (150.796, 0.0), (150.796, -90), (213.258, -45)],
     (75.398, -75.398, 2 * math.pi)),
    ([(23.43, -140.19), (23.43, -39.81), (54.08, -109.44), (54.08, -70.56)], (0.0, -33.0, 1.5)),
])
def test_wpilib_swerve_forward(numpy_of, states, twist):
    xi = numpy_of("swerve4").fk_local(_states(states), SWERVE)
    assert np.allclose(xi, twist, atol=0.1)
